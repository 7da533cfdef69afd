#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>

#include "fusion_eval.hpp"

namespace mf = marionette::fusion;
using nlohmann::json;

namespace {

const std::string broad_dir = std::string(MARIONETTE_SHARED_DIR) + "/data/broad";

struct expected_trial {
  const char* name;
  double robust;     // total RMSE recorded for the robust mode (defaults), degrees
  double paper;      // recorded for the paper mode at kp 0.74, ki 0.0012
  double published;  // the published reference run of equations 1 to 10 at those gains
  double vqf;        // VQF on the same trial
};

const expected_trial trials[] = {
    {"02_undisturbed_slow_rotation_B", 1.367, 2.966, 2.97, 1.38},
    {"15_undisturbed_fast_translation_A", 2.242, 9.200, 9.20, 2.31},
    {"21_undisturbed_fast_combined", 4.057, 12.444, 12.44, 4.08},
    {"24_disturbed_tapping_A", 1.551, 2.146, 2.15, 1.55},
    {"30_disturbed_stationary_magnet_C", 2.921, 10.934, 10.93, 2.57},
    {"33_disturbed_attached_magnet_2cm", 3.316, 10.962, 10.96, 3.75},
};

std::string temp_csv(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::path(MARIONETTE_BINARY_DIR) / "test-data";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

int eval(const mf::fusion_eval_options& o, std::string& out, std::string& err) {
  std::ostringstream o_out, o_err;
  const int rc = mf::run_fusion_eval(o, o_out, o_err);
  out = o_out.str();
  err = o_err.str();
  return rc;
}

}  // namespace

// Both modes on the six shared BROAD trials (each file parsed once).
TEST(FusionEvalRegression, SixBroadTrialsBothModes) {
  const mf::fusion_settings robust = mf::parse_fusion_params(json::object());
  const mf::fusion_settings paper =
      mf::parse_fusion_params({{"mode", "paper"}, {"kp", 0.74}, {"ki", 0.0012}});
  double robust_sum = 0.0;
  for (const auto& t : trials) {
    SCOPED_TRACE(t.name);
    const mf::broad_recording rec = mf::read_broad_csv(broad_dir + "/" + t.name + ".csv");
    const auto r = mf::evaluate_recording(rec, robust);
    const auto p = mf::evaluate_recording(rec, paper);
    EXPECT_GT(r.rmse.count(), rec.rows.size() / 3);
    EXPECT_NEAR(r.rmse.total_deg(), t.robust, 0.05);
    EXPECT_NEAR(p.rmse.total_deg(), t.paper, 0.05);
    EXPECT_NEAR(p.rmse.total_deg(), t.published, 0.1);
    EXPECT_LE(r.rmse.total_deg(), t.vqf + 0.5);
    robust_sum += r.rmse.total_deg();
  }
  EXPECT_LE(robust_sum / std::size(trials), 2.61);
}

TEST(FusionEval, CsvJsonHasExactlyTheContractKeys) {
  std::string out, err;
  mf::fusion_eval_options o;
  o.csv = broad_dir + "/24_disturbed_tapping_A.csv";
  o.json = true;
  ASSERT_EQ(eval(o, out, err), 0) << err;
  const json j = json::parse(out);
  std::vector<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.push_back(k);
  EXPECT_EQ(keys, (std::vector<std::string>{"rmse_heading_deg", "rmse_inclination_deg", "rmse_total_deg",
                                            "samples", "samples_per_second"}));
  EXPECT_EQ(j["samples"], 57746);
  EXPECT_NEAR(j["rmse_total_deg"].get<double>(), 1.551, 0.05);
  EXPECT_GT(j["samples_per_second"].get<double>(), 0.0);
}

TEST(FusionEval, TextOutputAndParams) {
  std::string out, err;
  mf::fusion_eval_options o;
  o.csv = broad_dir + "/02_undisturbed_slow_rotation_B.csv";
  o.filter = "paper";
  o.params_json = R"({"kp": 0.74, "ki": 0.0012})";
  ASSERT_EQ(eval(o, out, err), 0) << err;
  EXPECT_NE(out.find("rmse total:           2.966 deg"), std::string::npos) << out;
  EXPECT_NE(out.find("rmse heading:"), std::string::npos);
  EXPECT_NE(out.find("samples per second:"), std::string::npos);
}

TEST(FusionEval, BadInputExitsWith2AndSaysWhy) {
  std::string out, err;
  mf::fusion_eval_options o;
  o.csv = "/nonexistent/trial.csv";
  EXPECT_EQ(eval(o, out, err), 2);
  EXPECT_EQ(err, "fusion-eval: /nonexistent/trial.csv: cannot open file\n");

  o.csv = temp_csv("no_gyro.csv",
                   "t,acc_x,acc_y,acc_z,quat_w,quat_x,quat_y,quat_z,movement\n0,0,0,9.8,1,0,0,0,1\n");
  EXPECT_EQ(eval(o, out, err), 2);
  EXPECT_EQ(err, "fusion-eval: " + o.csv + ": missing column gyr_x\n");

  o.csv = temp_csv("bad_value.csv",
                   "t,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,quat_w,quat_x,quat_y,quat_z,movement\n"
                   "0,0,0,0,0,0,9.8,1,0,0,0,1\n0.01,0,zero,0,0,0,9.8,1,0,0,0,1\n");
  EXPECT_EQ(eval(o, out, err), 2);
  EXPECT_EQ(err, "fusion-eval: " + o.csv + ":3: bad value in column gyr_y: 'zero'\n");

  o.csv = broad_dir + "/24_disturbed_tapping_A.csv";
  o.params_json = "{kp: 1}";
  EXPECT_EQ(eval(o, out, err), 2);
  EXPECT_EQ(err.rfind("fusion-eval: bad params JSON: ", 0), 0u) << err;

  o.params_json = R"({"tau_mag_s": -1})";
  EXPECT_EQ(eval(o, out, err), 2);
  EXPECT_EQ(err, "fusion-eval: bad params: tau_mag_s: must be >= 0.0\n");

  o.params_json = "{}";
  o.filter = "kalman";
  EXPECT_EQ(eval(o, out, err), 2);
  EXPECT_EQ(err, "fusion-eval: unknown filter 'kalman' (robust or paper)\n");

  mf::fusion_eval_options none;
  EXPECT_EQ(eval(none, out, err), 2);
  EXPECT_EQ(err, "fusion-eval: give exactly one of --csv FILE or --all DIR\n");
}

TEST(FusionEval, MagnetometerColumnsAreOptional) {
  // Without mag columns the robust filter still runs (heading from the gyro alone).
  std::string text = "t,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,quat_w,quat_x,quat_y,quat_z,movement\n";
  for (int i = 0; i < 200; ++i)
    text += std::to_string(i * 0.01) + ",0,0,0,0,0,9.81,1,0,0,0," + (i > 100 ? "1" : "0") + "\n";
  std::string out, err;
  mf::fusion_eval_options o;
  o.csv = temp_csv("no_mag.csv", text);
  o.json = true;
  ASSERT_EQ(eval(o, out, err), 0) << err;
  const json j = json::parse(out);
  EXPECT_EQ(j["samples"], 200);
  EXPECT_LT(j["rmse_total_deg"].get<double>(), 0.01);
}
