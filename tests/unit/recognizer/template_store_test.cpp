#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "template_store.hpp"

using namespace marionette::recognizer;

namespace {

gesture_example example(const std::string& id, double level, std::size_t rows = 4) {
  gesture_example e;
  e.id = id;
  e.sample.features = series(2);
  for (std::size_t i = 0; i < rows; ++i) {
    const std::vector<double> row{level, level + static_cast<double>(i) / 3.0};
    e.sample.features.push_back(row, 0.01 * static_cast<double>(i));
  }
  e.sample.duration = 0.01 * static_cast<double>(rows - 1);
  e.sample.offset = {0.0, 0.0};
  e.sample.scale = {1.0, 1.0};
  return e;
}

gesture_class with_examples(const std::string& name, std::vector<gesture_example> examples) {
  gesture_class c;
  c.name = name;
  c.examples = std::move(examples);
  c.templates = {0};
  c.threshold = 0.5;
  c.threshold_rule = "mean";
  c.training_distances = {0.25, 0.125};
  return c;
}

std::string read(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

TEST(TemplateFile, TextIsTheStoreAsJson) {
  std::vector<gesture_class> classes{with_examples("circle", {example("e1", 1.0), example("e2", 2.0)}),
                                     with_examples("shake", {example("e3", -1.0, 7)})};
  template_file file({}, 2);
  EXPECT_EQ(nlohmann::json::parse(file.text(classes)), store_to_json(classes, 2));
  EXPECT_EQ(nlohmann::json::parse(file.text({})), store_to_json({}, 2));
}

TEST(TemplateFile, AnEditWritesTheNewExampleBesideTheKeptText) {
  std::vector<gesture_class> classes{with_examples("circle", {example("e1", 1.0)})};
  template_file file;
  (void)file.text(classes);
  // An example's text is made once: changing one in place is not seen ...
  classes[0].examples[0].sample.features.values[0] = 9.0;
  EXPECT_EQ(nlohmann::json::parse(file.text(classes))["classes"][0]["examples"][0]["features"][0][0], 1.0);
  // ... a new example is, with the class's new summary ...
  classes[0].examples.push_back(example("e2", 2.0));
  classes[0].templates = {1};
  classes[0].threshold = 0.75;
  auto j = nlohmann::json::parse(file.text(classes));
  ASSERT_EQ(j["classes"][0]["examples"].size(), 2u);
  EXPECT_EQ(j["classes"][0]["examples"][1]["features"][0][0], 2.0);
  EXPECT_EQ(j["classes"][0]["templates"], nlohmann::json::array({"e2"}));
  EXPECT_EQ(j["classes"][0]["threshold"], 0.75);
  // ... and examples replaced under the same ids are, once the class is forgotten.
  classes[0].examples = {example("e1", 5.0), example("e2", 6.0)};
  file.forget("circle");
  EXPECT_EQ(nlohmann::json::parse(file.text(classes)), store_to_json(classes, 0));
}

TEST(TemplateFile, ARemovedClassOrExampleIsNotKept) {
  std::vector<gesture_class> classes{with_examples("circle", {example("e1", 1.0), example("e2", 2.0)}),
                                     with_examples("shake", {example("e1", 3.0)})};
  template_file file;
  (void)file.text(classes);
  classes.erase(classes.begin());
  classes[0].examples[0].sample.features.values[0] = 4.0;  // (kept text: not seen)
  EXPECT_EQ(nlohmann::json::parse(file.text(classes))["classes"].size(), 1u);
  // The text of a class deleted and then made again is not the old one's.
  classes.push_back(with_examples("circle", {example("e2", 7.0)}));
  const auto j = nlohmann::json::parse(file.text(classes));
  EXPECT_EQ(j["classes"][1]["examples"][0]["features"][0][0], 7.0);
}

TEST(TemplateFile, SaveReplacesTheFileWithTheText) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("marionette-template-file-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  template_file file(dir / "templates.json", 2);
  std::vector<gesture_class> classes{with_examples("circle", {example("e1", 1.0)})};
  file.save(classes);
  EXPECT_EQ(nlohmann::json::parse(read(dir / "templates.json")), store_to_json(classes, 2));
  classes.push_back(with_examples("shake", {example("e2", 2.0)}));
  file.save(classes);
  EXPECT_EQ(load_store(dir / "templates.json", 2).size(), 2u);
  // nothing but the file is left in the directory (the temporary is renamed over it)
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()),
            1);
  template_file none;
  none.save(classes);  // no path: nothing written, nothing thrown
  std::filesystem::remove_all(dir);
}

// An example that template adaptation added says so, through the store and back; others carry
// no such field, so stores without adaptation keep their text.
TEST(TemplateStore, AnAdaptedExampleIsMarkedAndReadBack) {
  gesture_example seen = example("a7", 1.5);
  seen.adapted = true;
  const auto marked = example_to_json(seen);
  EXPECT_EQ(marked.at("adapted"), true);
  EXPECT_TRUE(example_from_json(marked, "examples[0]", 2).adapted);
  const auto plain = example_to_json(example("e1", 1.0));
  EXPECT_FALSE(plain.contains("adapted"));
  EXPECT_FALSE(example_from_json(plain, "examples[0]", 2).adapted);
  auto bad = marked;
  bad["adapted"] = "yes";
  try {
    (void)example_from_json(bad, "examples[0]", 2);
    ADD_FAILURE() << "a non-boolean adapted was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("examples[0].adapted"), std::string::npos) << e.what();
  }
}
