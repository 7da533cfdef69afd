#include <gtest/gtest.h>

#include "complementary_stage.hpp"
#include "fusion_params.hpp"

namespace mf = marionette::fusion;
using nlohmann::json;

namespace {

std::string error_of(const json& params) {
  try {
    mf::parse_fusion_params(params);
  } catch (const mf::params_error& e) {
    return e.what();
  }
  return "";
}

// Fills the schema's defaults into an empty object the way the daemon does (one level deep).
json defaults_from_schema(const json& schema) {
  json out = json::object();
  for (const auto& [name, prop] : schema["properties"].items()) {
    if (prop.value("type", "") == "object") {
      out[name] = defaults_from_schema(prop);
    } else {
      out[name] = prop["default"];
    }
  }
  return out;
}

}  // namespace

TEST(FusionParams, DescriptorSchemaIsTheOneBuiltFromTheTable) {
  EXPECT_EQ(json::parse(mf::complementary_params_schema), json::parse(mf::fusion_params_schema()));
}

TEST(FusionParams, EveryPropertyHasADefaultAndObjectsAreClosed) {
  const json schema = json::parse(mf::fusion_params_schema());
  EXPECT_EQ(schema["additionalProperties"], false);
  for (const auto& [name, prop] : schema["properties"].items()) {
    SCOPED_TRACE(name);
    EXPECT_TRUE(prop.contains("default"));
    if (prop["type"] == "object") {
      EXPECT_EQ(prop["additionalProperties"], false);
      for (const auto& [sub, p] : prop["properties"].items()) EXPECT_TRUE(p.contains("default")) << sub;
    }
  }
}

TEST(FusionParams, SchemaDefaultsGiveTheDefaultSettings) {
  const mf::fusion_settings a = mf::parse_fusion_params(json::object());
  const mf::fusion_settings b =
      mf::parse_fusion_params(defaults_from_schema(json::parse(mf::fusion_params_schema())));
  const mf::fusion_settings c;  // the structs' own defaults
  for (const auto* s : {&a, &b}) {
    EXPECT_EQ(s->mode, mf::filter_mode::robust);
    EXPECT_EQ(s->paper.kp, c.paper.kp);
    EXPECT_EQ(s->robust.tau_accel, c.robust.tau_accel);
    EXPECT_EQ(s->robust.tau_mag, c.robust.tau_mag);
    EXPECT_DOUBLE_EQ(s->robust.bias_clip, c.robust.bias_clip);
    EXPECT_DOUBLE_EQ(s->robust.mag_dip_threshold, c.robust.mag_dip_threshold);
    EXPECT_DOUBLE_EQ(s->robust.rest_gyro_threshold, c.robust.rest_gyro_threshold);
    EXPECT_EQ(s->robust.mag_new_time, c.robust.mag_new_time);
    EXPECT_EQ(s->preprocess.calibration.mag_matrix, mf::identity3);
    EXPECT_EQ(s->gravity, c.gravity);
  }
}

TEST(FusionParams, ParsesUnitsIntoSi) {
  const auto s = mf::parse_fusion_params(json::parse(R"({"mode": "paper", "kp": 0.74, "ki": 0.0012,
      "paper_init": "aligned", "bias": {"clip_dps": 3}, "mag_rejection": {"dip_threshold_deg": 5},
      "calibration": {"mag_offset": [1, 2, 3], "mag_matrix": [[2, 0, 0], [0, 2, 0], [0, 0, 2]]},
      "lowpass": {"gyro_hz": 20}})"));
  EXPECT_EQ(s.mode, mf::filter_mode::paper);
  EXPECT_EQ(s.paper.kp, 0.74);
  EXPECT_EQ(s.paper.init, mf::paper_init::aligned);
  EXPECT_DOUBLE_EQ(s.robust.bias_clip, 3 * mf::deg_to_rad);
  EXPECT_DOUBLE_EQ(s.robust.mag_dip_threshold, 5 * mf::deg_to_rad);
  EXPECT_EQ(s.preprocess.calibration.mag_offset, (mf::vec3{1, 2, 3}));
  EXPECT_EQ(s.preprocess.calibration.mag_matrix[4], 2.0);
  EXPECT_EQ(s.preprocess.lowpass.gyro_hz, 20.0);
}

TEST(FusionParams, ErrorsNameTheField) {
  EXPECT_EQ(error_of(json::parse(R"({"kq": 1})")), "kq: unknown parameter");
  EXPECT_EQ(error_of(json::parse(R"({"bias": {"clip": 1}})")), "bias.clip: unknown parameter");
  EXPECT_EQ(error_of(json::parse(R"({"kp": -1})")), "kp: must be >= 0.0");
  EXPECT_EQ(error_of(json::parse(R"({"tau_accel_s": 0})")), "tau_accel_s: must be > 0.0");
  EXPECT_EQ(error_of(json::parse(R"({"mode": "fast"})")), "mode: must be robust or paper");
  EXPECT_EQ(error_of(json::parse(R"({"use_mag": 1})")), "use_mag: must be a boolean");
  EXPECT_EQ(error_of(json::parse(R"({"calibration": {"gyro_offset": [1, 2]}})")),
            "calibration.gyro_offset: must be an array of 3 numbers");
  EXPECT_EQ(error_of(json::parse(R"({"calibration": {"mag_matrix": [[1, 0, 0], [0, 1, 0], [1, 0, "x"]]}})")),
            "calibration.mag_matrix[2][2]: must be a number");
  EXPECT_EQ(error_of(json::parse(R"({"calibration": {"mag_matrix": [[1, 0, 0], [1, 0, 0], [0, 0, 1]]}})")),
            "calibration.mag_matrix: must be invertible");
  EXPECT_EQ(error_of(json::parse(R"({"rest": 3})")), "rest: must be an object");
  EXPECT_EQ(error_of(json::array()), "params: must be an object");
}
