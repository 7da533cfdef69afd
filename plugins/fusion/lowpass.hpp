// Second-order Butterworth low-pass filter for vectors of N channels, configured by a cut-off in
// Hz or a time constant in seconds and the sample period, so that the same setting means the same
// filter at any sample rate (bilinear transform with the cut-off prewarped). One filter per signal;
// not thread-safe (owned by one fusion stage).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>

namespace marionette::fusion {

struct lowpass_coefficients {
  double b0 = 1.0, b1 = 0.0, b2 = 0.0, a1 = 0.0, a2 = 0.0;
  bool pass_through = true;  // cut-off at or above the Nyquist frequency (or disabled)
};

// Butterworth coefficients for cut-off `cutoff_hz` at sample period `ts` (s). A cut-off <= 0 or at
// or above 0.5/ts gives a pass-through filter.
lowpass_coefficients butterworth_coefficients(double cutoff_hz, double ts);

// The cut-off (Hz) of the second-order Butterworth filter whose step response has time constant
// tau (s): f_c = sqrt(2) / (2 pi tau).
double cutoff_from_time_constant(double tau);

template <std::size_t N>
class lowpass_filter {
 public:
  using value = std::array<double, N>;

  // Sets the coefficients; the state is kept (a change of rate does not restart the filter).
  // warmup_samples > 0: the first samples are averaged and the filter then starts from that mean
  // in steady state (so one noisy first sample does not dominate a slow filter).
  void configure(const lowpass_coefficients& c, std::size_t warmup_samples = 0) {
    c_ = c;
    warmup_target_ = warmup_samples;
  }
  void reset() {
    primed_ = false;
    warmup_count_ = 0;
    sum_ = {};
  }
  bool primed() const { return primed_; }

  value step(const value& x) {
    if (c_.pass_through) return x;
    if (!primed_) {
      if (warmup_count_ + 1 < warmup_target_) {
        ++warmup_count_;
        for (std::size_t i = 0; i < N; ++i) sum_[i] += x[i];
        value mean;
        for (std::size_t i = 0; i < N; ++i) mean[i] = sum_[i] / static_cast<double>(warmup_count_);
        return mean;
      }
      value start = x;
      if (warmup_count_ > 0)
        for (std::size_t i = 0; i < N; ++i)
          start[i] = (sum_[i] + x[i]) / static_cast<double>(warmup_count_ + 1);
      prime(start);
      return start;
    }
    value y;
    for (std::size_t i = 0; i < N; ++i) {
      y[i] = c_.b0 * x[i] + s0_[i];
      s0_[i] = c_.b1 * x[i] - c_.a1 * y[i] + s1_[i];
      s1_[i] = c_.b2 * x[i] - c_.a2 * y[i];
    }
    return y;
  }

 private:
  // Steady state with output x0 for a constant input x0.
  void prime(const value& x0) {
    for (std::size_t i = 0; i < N; ++i) {
      s1_[i] = (c_.b2 - c_.a2) * x0[i];
      s0_[i] = (1.0 - c_.b0) * x0[i];
    }
    primed_ = true;
  }

  lowpass_coefficients c_;
  value s0_{}, s1_{}, sum_{};
  bool primed_ = false;
  std::size_t warmup_target_ = 0, warmup_count_ = 0;
};

// Tracks the sample period from sample times and says when filter coefficients need to be
// recomputed: the period estimate is a slow average of the measured dt, so timestamp jitter does
// not make every sample recompute coefficients. Not thread-safe.
class sample_period_tracker {
 public:
  // Intervals shorter than this (faster than 10 kHz) are a clock fault, not a sample rate: trusting
  // one would turn the filters' time constants into sample counts of 1e27.
  static constexpr double min_period = 1e-4;

  explicit sample_period_tracker(double tolerance = 0.02) : tolerance_(tolerance) {}
  // Feeds one measured dt (s); returns true when the estimate moved by more than the tolerance
  // since the coefficients were last computed (and then marks them current).
  bool update(double dt) {
    if (!(dt >= min_period) || !std::isfinite(dt)) return false;
    if (period_ <= 0.0) {
      period_ = dt;
    } else {
      // A long gap (lost samples) must not drag the estimate of the regular period; many in a
      // row are a new, slower rate.
      if (dt > 4.0 * period_) {
        if (++long_in_a_row_ < 10) return false;
        period_ = dt;
        count_ = 0;
      }
      long_in_a_row_ = 0;
      period_ += 0.01 * (dt - period_);
      if (count_ < 100) period_ = (period_ * count_ + dt) / (count_ + 1);
    }
    ++count_;
    if (applied_ <= 0.0 || std::abs(period_ - applied_) > tolerance_ * applied_) {
      applied_ = period_;
      return true;
    }
    return false;
  }
  double period() const { return applied_; }
  void reset() {
    period_ = applied_ = 0.0;
    count_ = 0;
    long_in_a_row_ = 0;
  }

 private:
  double tolerance_;
  double period_ = 0.0, applied_ = 0.0;
  long count_ = 0;
  int long_in_a_row_ = 0;
};

}  // namespace marionette::fusion
