// The recognizer.dtw stage: motion samples in, gesture events out, templates over REST and on
// disk. Runs on the pipeline thread only (messages and REST handlers), so it takes no locks.
#pragma once

#include <marionette/sdk.hpp>

#include <filesystem>
#include <optional>

#include "live_recognizer.hpp"
#include "settings.hpp"
#include "template_store.hpp"

namespace marionette::recognizer {

class recognizer_stage final : public sdk::stage {
 public:
  static constexpr sdk::stage_info info{
      "recognizer.dtw",
      MAR_KIND_RECOGNIZER,
      "1.0.0",
      "segments hand motion and recognizes gestures by multidimensional DTW with a null class",
      recognizer_params_schema,
      MAR_MASK(MAR_MSG_MOTION),
      MAR_MASK(MAR_MSG_GESTURE)};

  recognizer_stage(sdk::host_ref host, const nlohmann::json& params);

  mar_status process(const mar_message& m) override;
  void stop() override;
  const void* extension(std::string_view id) const override;

  // For tests and the state extension.
  const std::vector<gesture_class>& classes() const { return classes_; }
  std::size_t feature_dims() const { return dims_; }

 private:
  void emit(const gesture_report& r);
  // Template adaptation: the recognized gesture joins its class as a recent example.
  void adopt(const gesture_report& r);
  // A new example id ("e12"; "a12" for an adapted one) that class c does not hold yet.
  std::string fresh_example_id(const gesture_class& c, char prefix);
  void save();
  // Copies the store file aside (its name ends in .unreadable-<UTC time>) before it is rewritten
  // without the entries that did not read.
  void keep_unreadable_store();
  // Makes `next` the classes and queues the store's whole new text on the stage's writer: the
  // request that made the change is answered once it is durable, and a write that fails puts the
  // classes back as the disk has them.
  void commit(std::vector<gesture_class> next);
  // The same for a change to one class, which is there: only that class is kept to put back, so
  // an edit does not copy every class.
  void commit_class(gesture_class updated);
  void classes_changed();  // the live recognizer and the gauge follow classes_
  gesture_example example_from_body(const nlohmann::json& body, const std::string& path,
                                    std::size_t index) const;
  gesture_class& find_class(const std::string& name);
  // Throw a 422 naming the limit (settings_.limits) that `classes` with `adding` more examples of
  // class `name`, an example of `samples` samples, or a request of `examples` would pass.
  void check_room(const std::vector<gesture_class>& classes, const std::string& name,
                  std::size_t adding) const;
  void check_length(std::size_t samples, const std::string& path) const;
  void check_request(std::size_t examples) const;
  // Adds one example of the user's to class `name` (made if absent), retrains it and commits.
  void add_example(const std::string& name, gesture_example e);
  // Adds a copy of e (which has its id) to c and retrains c: any thread, on a class no other thread
  // uses. A 409 when c has an example with that id.
  void add_to(gesture_class& c, gesture_example& e) const;
  // POST /api/templates with one class, on the pipeline thread.
  sdk::http_response add_class(const nlohmann::json& body);
  // POST /api/templates with {"classes", "replace"}: read, checked and trained on the worker
  // thread; returns what merges the classes on the pipeline thread.
  std::function<sdk::http_response()> prepare_import(const nlohmann::json& body);
  void add_routes();
  static size_t describe_state(const mar_stage* stage, char* buffer, size_t size);

  recognizer_settings settings_;
  std::size_t dims_ = 0;
  template_file file_;  // the store in the data dir (none without one)
  std::vector<gesture_class> classes_;
  std::unique_ptr<live_recognizer> live_;
  // Live capture of an example.
  struct recording {
    std::string template_name;
    bool manual = false;  // REST-delimited: frames from start to stop; else the next gesture
    std::vector<motion_frame> frames;
  };
  std::optional<recording> recording_;
  std::optional<std::string> abandoned_;  // why the last recording ended without an example
  std::vector<std::string> unreadable_;   // store entries that did not read at start
  std::size_t next_example_ = 1;
  mar_state_extension state_ext_{};
};

const mar_plugin_entry* recognizer_plugin_entry();

}  // namespace marionette::recognizer
