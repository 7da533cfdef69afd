// The paper's quaternion complementary filter (section 3.2, equations 1 to 10): gyro integration
// corrected by a PI controller on the cross-product error between measured and estimated gravity
// and magnetic field, with the magnetic distortion compensation of equations 5 and 6. Its earth
// frame has x toward magnetic north and z up (north-west-up); orientation_enu() gives ENU.
// Not thread-safe: one instance per stage.
#pragma once

#include "quaternion.hpp"

namespace marionette::fusion {

// How the first sample sets the initial orientation.
enum class paper_init {
  // The construction of the published reference run of these equations (BROAD's example code):
  // the matrix whose columns are the (south, east, up) axes in sensor coordinates, taken as the
  // filter's quaternion. It is not the true orientation; the filter converges from it during the
  // first rest, and the reference's figures include that transient (the integral term keeps a
  // trace of it for minutes at small K_i).
  reference,
  // The orientation that explains the first sample (north-west-up).
  aligned,
};

struct paper_settings {
  double kp = 0.5;  // K_p, proportional gain, rad/s per unit of error (paper: 0.5 suits most cases)
  double ki = 0.0;  // K_i, integral gain (paper: 0 with calibrated data)
  paper_init init = paper_init::reference;
};

class paper_filter {
 public:
  explicit paper_filter(const paper_settings& settings = {}) : settings_(settings) {}

  // One step. gyro rad/s, accel any unit (normalised), mag any unit or nullptr when absent; dt in
  // s from the sample times. The first sample with a usable accelerometer (and magnetometer, when
  // given) initialises the orientation instead of integrating.
  void update(const vec3& gyro, const vec3& accel, const vec3* mag, double dt);

  bool initialised() const { return initialised_; }
  // ^b_e q in the paper's north-west-up earth frame.
  const quat& orientation_nwu() const { return q_; }
  // The same orientation in the east-north-up frame (a 90 degree turn about the vertical).
  quat orientation_enu() const;
  // J_t of equation 10 (the integral of the error); K_i J_t acts as the gyro bias estimate.
  const vec3& integral() const { return j_; }
  const paper_settings& settings() const { return settings_; }
  void reset();

  // The steps, public so that tests can check each equation by hand.
  // Equations 5 and 6: the measured field in the earth frame, with its horizontal part folded
  // onto x (the reference direction b of the field).
  static vec3 reference_field(const quat& q, const vec3& m);
  // Equation 7: the direction of gravity in the body frame predicted by q.
  static vec3 estimated_gravity(const quat& q);
  // Equation 8: the direction of the field b in the body frame predicted by q.
  static vec3 estimated_field(const quat& q, const vec3& b);
  // Equation 9: E = a x g + m x w.
  static vec3 error(const vec3& a, const vec3& g, const vec3* m, const vec3& w);
  // Equations 1 to 3: q_t = q_{t-1} + 1/2 q_{t-1} ⊗ [0 ω] Δt, then normalised.
  static quat integrate(const quat& q, const vec3& omega, double dt);
  // The orientation (north-west-up) that explains one accelerometer and magnetometer sample.
  static quat from_measurement(const vec3& accel, const vec3* mag);
  // The reference run's initial quaternion (see paper_init::reference); aligned without a field.
  static quat reference_initial(const vec3& accel, const vec3* mag);

 private:
  paper_settings settings_;
  quat q_{};
  vec3 j_{};
  bool initialised_ = false;
};

}  // namespace marionette::fusion
