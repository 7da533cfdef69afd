// Validation shared by every wire format: finite values, physical range, time order, sequence
// gaps, button edges and host time. One checker per source (connection, file, port).
#pragma once

#include <marionette/plugin.h>

#include <cstdint>
#include <string_view>

namespace marionette::sensor {

// Why a line, frame or sample was dropped; each is its own "dropped" counter reason.
enum class drop_reason {
  malformed,       // not parseable in the format (bad number, wrong field count, bad JSON, bad header)
  overlong_line,   // a text line longer than the configured limit
  not_finite,      // NaN or infinity in gyro, accel, time or temperature
  out_of_range,    // a value outside the sensor's physical range (range_limits)
  time_backwards,  // t smaller than the previous sample's t of the same source
  bad_crc,         // binary frame whose CRC-16 does not match
  unknown_type,    // binary frame with a valid CRC but a type this version does not read
};

// The counter reason label, e.g. "time_backwards".
const char* to_string(drop_reason reason) noexcept;

// Physical range of the sensor; a sample with any axis beyond it is dropped. Defaults are the
// widest ranges of common MEMS parts (MPU-9250, ICM-20948): +-2000 dps, +-16 g, +-4900 uT.
struct range_limits {
  double gyro_dps = 2000.0;  // |gx|,|gy|,|gz| <= gyro_dps (degrees per second)
  double accel_g = 16.0;     // |ax|,|ay|,|az| <= accel_g (standard gravities, 9.80665 m/s^2)
  double mag_ut = 4900.0;    // |mx|,|my|,|mz| <= mag_ut (microtesla)
};

inline constexpr double standard_gravity = 9.80665;  // m/s^2 per g
inline constexpr double deg_to_rad = 0.017453292519943295;

// A sample as a parser read it, before validation: which optional fields the wire carried.
struct raw_sample {
  mar_imu_sample imu{};   // values in SI units; mag/temperature NaN when absent
  bool has_time = false;  // the wire carried t
  bool has_seq = false;   // the wire carried a sequence number
};

// Receives what a parser produces. Implemented by the stages (emit + counters) and by tests.
class sample_receiver {
 public:
  virtual ~sample_receiver() = default;
  virtual void on_sample(const mar_imu_sample& sample) = 0;
  virtual void on_drop(drop_reason reason) = 0;
  // missing = how many sequence numbers were skipped (>= 1).
  virtual void on_sequence_gap(uint64_t missing) = 0;
  // Bytes skipped by a binary decoder while looking for the next frame.
  virtual void on_garbage(uint64_t bytes) { (void)bytes; }
  // The source's clock was taken up again at an earlier time (sample_checker::resync_run).
  virtual void on_resync() {}
};

// Turns raw samples of one source into validated mar_imu_samples. Not thread-safe: one per source.
//
// Time must not go backwards, but one sample stamped far ahead (a glitch, or a datagram a stranger
// sent) must not stop the source for good: when `resync_run` samples in a row are earlier than the
// last accepted one yet in order among themselves (each at most `resync_step` s after the one
// before), the clock is taken up at the newest of them. Those before it were dropped as
// time_backwards; the resync is counted.
class sample_checker {
 public:
  static constexpr unsigned resync_run = 3;
  static constexpr double resync_step = 1.0;  // s

  explicit sample_checker(const range_limits& limits = {});

  // Validates raw (received at host time host_t) and passes it to out, or reports the drop.
  void check(raw_sample& raw, double host_t, sample_receiver& out);

  // Forget the previous sample (time, sequence, buttons), e.g. when a new connection begins.
  void reset();

 private:
  bool is_finite(const raw_sample& raw) const;
  bool is_in_range(const mar_imu_sample& s) const;
  bool is_in_order(double t) const;
  // A sample out of order: true when it completes a run that agrees (the clock is then resynced).
  bool completes_resync(double t);
  void track_sequence(raw_sample& raw, sample_receiver& out);
  void apply_button_edges(mar_imu_sample& s);

  double gyro_max_;   // rad/s
  double accel_max_;  // m/s^2
  double mag_max_;    // uT
  bool has_previous_ = false;
  double last_t_ = 0.0;
  uint64_t last_seq_ = 0;
  uint64_t running_seq_ = 0;
  uint32_t last_buttons_ = 0;
  unsigned run_ = 0;    // out-of-order samples in a row that agree with each other
  double run_t_ = 0.0;  // the time of the last of them
};

}  // namespace marionette::sensor
