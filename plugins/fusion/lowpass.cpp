#include "lowpass.hpp"

namespace marionette::fusion {

lowpass_coefficients butterworth_coefficients(double cutoff_hz, double ts) {
  lowpass_coefficients c;
  if (!(cutoff_hz > 0.0) || !(ts > 0.0) || cutoff_hz * ts >= 0.5) return c;
  constexpr double pi = 3.14159265358979323846;
  constexpr double sqrt2 = 1.41421356237309504880;
  const double k = std::tan(pi * cutoff_hz * ts);  // prewarped analogue cut-off
  const double d = k * k + sqrt2 * k + 1.0;
  c.b0 = k * k / d;
  c.b1 = 2.0 * c.b0;
  c.b2 = c.b0;
  c.a1 = 2.0 * (k * k - 1.0) / d;
  c.a2 = (1.0 - sqrt2 * k + k * k) / d;
  c.pass_through = false;
  return c;
}

double cutoff_from_time_constant(double tau) {
  constexpr double pi = 3.14159265358979323846;
  return tau > 0.0 ? 1.41421356237309504880 / (2.0 * pi * tau) : 0.0;
}

}  // namespace marionette::fusion
