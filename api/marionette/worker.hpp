// A thread of a stage's own for work that must not hold the pipeline thread, such as reading and
// preparing a large REST request (sdk::rest_service::add_prepared). Jobs run one at a time, in
// the order they came. Thread-safety: run() from any thread; drain() from the thread that owns
// the stage.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>

namespace marionette::sdk {

class worker_thread {
 public:
  worker_thread() = default;
  ~worker_thread() { drain(); }
  worker_thread(const worker_thread&) = delete;
  worker_thread& operator=(const worker_thread&) = delete;

  // Queues a job; the thread starts with the first one. Exceptions a job throws are swallowed:
  // a job answers for itself.
  void run(std::function<void()> job) {
    {
      std::lock_guard lock(mutex_);
      jobs_.push_back(std::move(job));
      if (!thread_.joinable()) {
        stopping_ = false;
        thread_ = std::thread([this] { loop(); });
      }
    }
    ready_.notify_one();
  }
  // Runs every job queued, then ends the thread (a later run() starts it again).
  void drain() {
    {
      std::lock_guard lock(mutex_);
      stopping_ = true;
    }
    ready_.notify_one();
    if (thread_.joinable()) thread_.join();
  }

 private:
  void loop() {
    for (;;) {
      std::function<void()> job;
      {
        std::unique_lock lock(mutex_);
        ready_.wait(lock, [this] { return stopping_ || !jobs_.empty(); });
        if (jobs_.empty()) return;
        job = std::move(jobs_.front());
        jobs_.pop_front();
      }
      try {
        job();
      } catch (...) {
      }
    }
  }

  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::function<void()>> jobs_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace marionette::sdk
