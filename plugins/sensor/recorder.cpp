#include "sensor/recorder.hpp"

#include "sensor/sample_writer.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <unistd.h>

namespace marionette::sensor {

recorder::~recorder() { stop(); }

void recorder::start(const std::filesystem::path& path) {
  std::lock_guard lock(mutex_);
  close_locked();
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr)
    throw std::runtime_error("cannot create recording " + path.string() + ": " + std::strerror(errno));
  std::fputs(csv_record_header(), file);
  file_ = file;
  path_ = path;
  samples_ = 0;
}

uint64_t recorder::stop() {
  std::lock_guard lock(mutex_);
  const uint64_t n = samples_;
  close_locked();
  return n;
}

void recorder::write(const mar_imu_sample& sample) {
  std::lock_guard lock(mutex_);
  if (file_ == nullptr) return;
  line_.clear();
  append_csv_line(sample, line_);
  std::fwrite(line_.data(), 1, line_.size(), file_);
  ++samples_;
}

bool recorder::active() const {
  std::lock_guard lock(mutex_);
  return file_ != nullptr;
}

std::filesystem::path recorder::path() const {
  std::lock_guard lock(mutex_);
  return path_;
}

uint64_t recorder::samples() const {
  std::lock_guard lock(mutex_);
  return samples_;
}

void recorder::close_locked() {
  if (file_ == nullptr) return;
  std::fflush(file_);
  ::fsync(fileno(file_));
  std::fclose(file_);
  file_ = nullptr;
}

}  // namespace marionette::sensor
