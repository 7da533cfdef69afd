// Atomic file replacement for stages that persist state (templates, mappings, clips).
//
// write_file_atomically() writes to a temporary file in the same directory, flushes it to disk,
// renames it over the target and flushes the directory, so a reader (or a restart after a crash
// or power loss) sees either the old content or the new one, never a mix. Thread-safe for
// distinct paths; callers serialise writes to one path.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace marionette::sdk {

// A file could not be written, flushed, renamed or removed. what() names the whole path (for the
// log); public_message() only the file's name and the system's reason, which is what a REST
// client may be told (a path tells a web page about the user's machine).
class storage_error : public std::runtime_error {
 public:
  storage_error(const std::string& operation, const std::filesystem::path& file, int error_number)
      : std::runtime_error(operation + " " + file.string() + ": " + std::strerror(error_number)),
        public_(file.filename().string() + ": " + std::strerror(error_number)) {}
  const std::string& public_message() const noexcept { return public_; }

 private:
  std::string public_;
};

namespace detail {
inline void fsync_path(const std::filesystem::path& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) throw storage_error("open", path, errno);
  const int rc = ::fsync(fd);
  const int saved = errno;
  ::close(fd);
  if (rc != 0) throw storage_error("fsync", path, saved);
}
}  // namespace detail

// Replaces `path` with `content` atomically; throws storage_error naming the file on failure
// (the old content is then untouched).
inline void write_file_atomically(const std::filesystem::path& path, std::string_view content) {
  static std::atomic<unsigned> counter{0};
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : ".";
  std::error_code made;
  std::filesystem::create_directories(dir, made);
  if (made) throw storage_error("create the folder of", path, made.value());
  // .<name>.tmp.<pid>.<n>, appended piece by piece: gcc 12 warns falsely (-Wrestrict) about
  // "." + std::string once inlined here.
  std::string name = ".";
  name += path.filename().string();
  name += ".tmp.";
  name += std::to_string(::getpid());
  name += '.';
  name += std::to_string(counter.fetch_add(1));
  const std::filesystem::path tmp = dir / name;
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw storage_error("create", tmp, errno);
  const char* data = content.data();
  size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, data, left);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int saved = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw storage_error("write", tmp, saved);
    }
    data += n;
    left -= static_cast<size_t>(n);
  }
  // The descriptor is closed whether or not the flush worked (a failed fsync leaked it before).
  const int synced = ::fsync(fd) == 0 ? 0 : errno;
  const int closed = ::close(fd) == 0 ? 0 : errno;
  if (synced != 0 || closed != 0) {
    ::unlink(tmp.c_str());
    throw storage_error("flush", tmp, synced != 0 ? synced : closed);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int saved = errno;
    ::unlink(tmp.c_str());
    throw storage_error("rename to", path, saved);
  }
  detail::fsync_path(dir, O_RDONLY | O_DIRECTORY);
}

// Removes `path` (if present) and flushes the directory so the removal survives a crash.
inline void remove_file_durably(const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::remove(path, ec);
  if (ec) throw storage_error("remove", path, ec.value());
  detail::fsync_path(path.has_parent_path() ? path.parent_path() : ".", O_RDONLY | O_DIRECTORY);
}

// Removes the temporary files that write_file_atomically() left in `dir` when its process died
// between creating and renaming one (kill -9, power loss). Only files of processes that are no
// longer running are removed, so a live writer sharing the folder is never disturbed. Returns
// how many were removed; a folder that does not exist has none.
inline std::size_t remove_stale_temporaries(const std::filesystem::path& dir) {
  std::size_t removed = 0;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    // ".<target>.tmp.<pid>.<counter>"
    const auto tmp = name.rfind(".tmp.");
    if (name.empty() || name[0] != '.' || tmp == std::string::npos || tmp == 0) continue;
    char* end = nullptr;
    const long pid = std::strtol(name.c_str() + tmp + 5, &end, 10);
    if (pid <= 0 || end == nullptr || *end != '.') continue;
    if (pid == ::getpid() || ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    std::error_code remove_error;
    if (std::filesystem::remove(entry.path(), remove_error)) ++removed;
  }
  return removed;
}

}  // namespace marionette::sdk
