// The calibration procedures end to end on the distorted synthetic sensor: gyro offset from
// `still`, accelerometer from `six-pose`, magnetometer from `tumble`, their JSON merged into the
// fusion params; then fusion_engine runs a slow level 360 degree `turn` with the default and with
// the fitted calibration, and the heading is compared with the truth all the way round.
#include <gtest/gtest.h>

#include <cstdio>

#include "accel_calibration.hpp"
#include "broad_metric.hpp"
#include "distorted_sensor.hpp"
#include "fusion_engine.hpp"
#include "fusion_params.hpp"
#include "gyro_bias_calibration.hpp"
#include "mag_calibration.hpp"

namespace mf = marionette::fusion;
using namespace marionette::fusion::testing;

namespace {

// params.calibration from the three procedures.
nlohmann::json fitted_calibration(uint32_t seed) {
  const auto sensor = distorted_sensor(seed);
  nlohmann::json calibration = nlohmann::json::object();
  mf::gyro_bias_calibration gyro;
  for (const auto& s : record("still", sensor)) gyro.add(s);
  mf::accel_calibration accel;
  for (const auto& s : record("six-pose", distorted_sensor(seed + 1))) accel.add(s);
  mf::mag_calibration mag;
  for (const auto& s : record("tumble", distorted_sensor(seed + 2))) mag.add(s);
  mag.finish();
  for (const nlohmann::json& part :
       {gyro.result().to_json(), accel.result().to_json(), mag.result().to_json()}) {
    EXPECT_TRUE(part["ok"].get<bool>()) << part.dump();
    if (part.contains("calibration")) calibration.update(part["calibration"]);
  }
  return calibration;
}

// The largest heading error (deg) over the turn after `settle` seconds.
double worst_heading_error(const nlohmann::json& params, uint32_t seed, double settle) {
  const marionette::sensor::calibration_trajectory turn("turn");
  mf::fusion_engine engine(mf::parse_fusion_params(params));
  double worst = 0.0;
  for (const mar_imu_sample& s : record("turn", distorted_sensor(seed))) {
    mar_motion_sample out;
    engine.process(s, out);
    if (s.t < settle) continue;
    const mf::orientation_error e = mf::broad_error(engine.orientation(), to_quat(turn.at(s.t).q));
    worst = std::max(worst, e.heading * mf::rad_to_deg);
  }
  return worst;
}

}  // namespace

// Heading error over the 32 s turn after 1 s of settling (the filter's start-up: its first
// heading is the mean of the first readings). The default fusion (magnetic disturbance rejection
// on) takes its heading from the first 9 s of readings and then from the gyro; with rejection off
// the field corrects the heading all the way round. Either way, uncalibrated, the hard iron puts
// the heading tens of degrees off; calibrated it stays within 2 degrees.
TEST(FusionCalibratedHeading, TurnHeadingWithinTwoDegreesOnlyAfterCalibration) {
  const nlohmann::json calibration = fitted_calibration(61);
  const double settle = 1.0;
  for (const bool rejection : {true, false}) {
    nlohmann::json params = {{"mag_rejection", {{"enabled", rejection}}}};
    const double raw = worst_heading_error(params, 64, settle);
    params["calibration"] = calibration;
    const double fitted = worst_heading_error(params, 64, settle);
    std::printf(
        "[ figures  ] heading over the turn, mag rejection %s: max error %.2f deg uncalibrated, %.2f deg "
        "calibrated\n",
        rejection ? "on" : "off", raw, fitted);
    EXPECT_LT(fitted, 2.0) << "rejection " << rejection;
    EXPECT_GT(raw, 10.0) << "rejection " << rejection;
  }
}
