// Deliberately broken modules for the registry's tests; which one is chosen by BROKEN_KIND.
#include <marionette/plugin.h>

#include <cstring>

// Each variant uses only some of these helpers.
#pragma GCC diagnostic ignored "-Wunused-function"

namespace {
const mar_stage_descriptor bad_schema_descriptor{sizeof(mar_stage_descriptor),
                                                 "test.bad_schema",
                                                 MAR_KIND_SINK,
                                                 "1.0.0",
                                                 "a stage with a broken schema",
                                                 R"({"type":"object","properties":{"x":{"type":"float"}}})",
                                                 0,
                                                 0};
uint32_t one(const mar_stage_factory*) { return 1; }
const mar_stage_descriptor* describe(const mar_stage_factory*, uint32_t i) {
  return i == 0 ? &bad_schema_descriptor : nullptr;
}
mar_stage* create(const mar_stage_factory*, uint32_t, const mar_host*, const char*, mar_error* e) {
  e->code = MAR_ERROR;
  std::strcpy(e->message, "cannot create");
  return nullptr;
}
const mar_stage_factory factory{sizeof(mar_stage_factory), &one, &describe, &create};
const void* get_factory(const char* id) {
  return std::strcmp(id, MARIONETTE_STAGE_FACTORY_ID) == 0 ? &factory : nullptr;
}
const void* no_factory(const char*) { return nullptr; }
int init_ok(const char*) { return 1; }
int init_fails(const char*) { return 0; }
void deinit() {}
}  // namespace

#if BROKEN_KIND == 1  // newer minor ABI than the host
extern "C" MARIONETTE_EXPORT const mar_plugin_entry marionette_plugin_entry = {
    {MARIONETTE_ABI_MAJOR, MARIONETTE_ABI_MINOR + 1},
    sizeof(mar_plugin_entry),
    "newer-minor",
    "1",
    &init_ok,
    &deinit,
    &get_factory};
#elif BROKEN_KIND == 2  // other major ABI
extern "C" MARIONETTE_EXPORT const mar_plugin_entry marionette_plugin_entry = {{MARIONETTE_ABI_MAJOR + 1, 0},
                                                                               sizeof(mar_plugin_entry),
                                                                               "other-major",
                                                                               "1",
                                                                               &init_ok,
                                                                               &deinit,
                                                                               &get_factory};
#elif BROKEN_KIND == 3  // init fails
extern "C" MARIONETTE_EXPORT const mar_plugin_entry marionette_plugin_entry = {
    {MARIONETTE_ABI_MAJOR, MARIONETTE_ABI_MINOR},
    sizeof(mar_plugin_entry),
    "init-fails",
    "1",
    &init_fails,
    &deinit,
    &get_factory};
#elif BROKEN_KIND == 4  // no stage factory
extern "C" MARIONETTE_EXPORT const mar_plugin_entry marionette_plugin_entry = {
    {MARIONETTE_ABI_MAJOR, MARIONETTE_ABI_MINOR},
    sizeof(mar_plugin_entry),
    "no-factory",
    "1",
    &init_ok,
    &deinit,
    &no_factory};
#elif BROKEN_KIND == 5  // a stage whose schema is invalid
extern "C" MARIONETTE_EXPORT const mar_plugin_entry marionette_plugin_entry = {
    {MARIONETTE_ABI_MAJOR, MARIONETTE_ABI_MINOR},
    sizeof(mar_plugin_entry),
    "bad-schema",
    "1",
    &init_ok,
    &deinit,
    &get_factory};
#else                   // BROKEN_KIND 0: exports no entry at all
extern "C" MARIONETTE_EXPORT const int marionette_something_else;
const int marionette_something_else = 1;
#endif
