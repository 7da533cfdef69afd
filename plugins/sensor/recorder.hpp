// Tees raw samples to a csv file that the replay stage (or `marionette simulate --replay`) plays
// back sample for sample.
#pragma once

#include <marionette/plugin.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <string>

namespace marionette::sensor {

// A csv recorder. start(path) opens (truncates) the file and writes the header; write() appends
// one sample; stop() flushes and closes. Thread-safe: every function may be called from any
// thread (the I/O threads write, the control thread starts and stops).
class recorder {
 public:
  recorder() = default;
  ~recorder();
  recorder(const recorder&) = delete;
  recorder& operator=(const recorder&) = delete;

  // Throws std::runtime_error naming the file when it cannot be created. A recording already
  // in progress is stopped first.
  void start(const std::filesystem::path& path);
  // Flushes and closes; returns the number of samples written. No-op when not recording.
  uint64_t stop();

  void write(const mar_imu_sample& sample);

  bool active() const;
  std::filesystem::path path() const;
  uint64_t samples() const;

 private:
  void close_locked();

  mutable std::mutex mutex_;
  std::FILE* file_ = nullptr;
  std::filesystem::path path_;
  std::string line_;
  uint64_t samples_ = 0;
};

}  // namespace marionette::sensor
