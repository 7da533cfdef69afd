// Durable writes off the owner's thread, for stages that persist state (templates, mappings,
// clips) and for the host's own files.
//
// The owner (a stage, on the pipeline thread) changes its state, serialises the whole new file and
// hands it to write(); a writer thread of its own makes it durable (write_file_atomically: temp
// file, fsync, rename, directory fsync) while the owner goes on with the next sample. write()
// gives back a ticket that says when the change is on disk; a REST reply waits for the tickets of
// the writes its handler queued (sdk.hpp does that with mar_host.defer_response), so an edit is
// acknowledged only once it is durable. The rules:
//   - Jobs are written in the order they were queued.
//   - A burst coalesces: a write of a file whose previous job still waits (is last in the queue,
//     not started) replaces that job's content, and every ticket of both is finished by the one
//     write of the newest content, which includes every change.
//   - A failed write leaves memory as the disk: each job carries the owner's `revert` (put the
//     state back as it was before this change), and on failure the reverts of the job and of every
//     later write of the same file (made on top of the failed state, so refused too) run newest
//     first on the owner's thread, through `post`, before their tickets finish with the failure.
//   - drain() (a stage's stop and destroy) waits for every job and revert and stops the thread.
//
// Without a post function (a host older than ABI 1.4) a write_behind writes inline: write() does
// the whole write on the caller's thread and, when it fails, reverts and throws storage_error, as
// the stores did before.
//
// Thread-safety: write() and remove() on the owner's thread (or under the owner's lock), one at a
// time; wait_here() on the owner's thread; drain() on any thread but the owner's (the reverts it
// may wait for run there); tickets from any thread.
#pragma once

#include <marionette/atomic_file.hpp>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <exception>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace marionette::sdk {

// Why a queued change is not on disk: the file and the system's reason.
struct write_failure {
  std::string message;         // the whole path and the reason, for the log (storage_error::what)
  std::string public_message;  // the file's name and the reason, for a REST client
};

class write_behind;

// The outcome of one queued change. [any-thread]
class write_ticket {
 public:
  // fn(nullptr) once the change is durable, fn(&failure) once it failed or was refused (after the
  // owner's state was reverted). At once on the caller's thread if that already happened, else on
  // the thread that finishes it (the writer's, or the owner's after a revert). Exceptions are
  // swallowed.
  void then(std::function<void(const write_failure*)> fn) {
    std::unique_lock lock(mutex_);
    if (!done_) {
      then_.push_back(std::move(fn));
      return;
    }
    lock.unlock();
    call(fn, failure_ ? &*failure_ : nullptr);
  }
  bool done() const {
    std::lock_guard lock(mutex_);
    return done_;
  }
  // For a change another writer makes durable (the host's params, host_ref::save_params_async):
  // the same as the writer's own finish. Only the first call counts.
  void settle(const write_failure* f) { finish(f); }
  // The failure once done (nullopt: durable). Blocks until done; on the owner's thread use
  // write_behind::wait_here() instead (a failure's revert has to run there).
  std::optional<write_failure> wait() const {
    std::unique_lock lock(mutex_);
    finished_.wait(lock, [&] { return done_; });
    return failure_;
  }

 private:
  friend class write_behind;
  static void call(const std::function<void(const write_failure*)>& fn, const write_failure* f) noexcept {
    try {
      if (fn) fn(f);
    } catch (...) {
    }
  }
  void finish(const write_failure* f) {
    std::vector<std::function<void(const write_failure*)>> then;
    {
      std::lock_guard lock(mutex_);
      if (done_) return;
      done_ = true;
      if (f) failure_ = *f;
      then.swap(then_);
    }
    finished_.notify_all();
    for (const auto& fn : then) call(fn, f);
  }

  mutable std::mutex mutex_;
  mutable std::condition_variable finished_;
  bool done_ = false;
  std::optional<write_failure> failure_;
  std::vector<std::function<void(const write_failure*)>> then_;
};
using write_ticket_ptr = std::shared_ptr<write_ticket>;

namespace detail {
// The tickets the REST handler running on this thread queued, so that its reply waits for them
// (set by rest_service's dispatch; nullptr outside a handler).
inline thread_local std::vector<write_ticket_ptr>* handler_tickets = nullptr;

struct handler_tickets_scope {
  explicit handler_tickets_scope(std::vector<write_ticket_ptr>* tickets) : saved(handler_tickets) {
    handler_tickets = tickets;
  }
  ~handler_tickets_scope() { handler_tickets = saved; }
  handler_tickets_scope(const handler_tickets_scope&) = delete;
  handler_tickets_scope& operator=(const handler_tickets_scope&) = delete;
  std::vector<write_ticket_ptr>* saved;
};
}  // namespace detail

class write_behind {
 public:
  // Runs a function on the owner's thread; false when it cannot (the owner's thread has stopped):
  // the function then runs on the writer's thread, nothing else touching the state any more.
  using poster = std::function<bool(std::function<void()>)>;

  // Inline: every write happens inside write(), on the caller's thread.
  write_behind() = default;
  // A writer thread of its own, started at the first write.
  explicit write_behind(poster post) : post_(std::move(post)) {}
  ~write_behind() { drain(); }
  write_behind(const write_behind&) = delete;
  write_behind& operator=(const write_behind&) = delete;

  bool writes_inline() const { return !post_; }

  // [owner-thread] Queues `content` as the whole new content of `path`. `revert` puts the owner's
  // state back as it was before this change; it runs on the owner's thread if the write fails or
  // is refused (inline: in write() itself, which then throws storage_error). The ticket is also
  // added to the replies of the REST handler that is running, if any.
  write_ticket_ptr write(std::filesystem::path path, std::string content, std::function<void()> revert = {}) {
    return queue(std::move(path), std::move(content), std::move(revert));
  }
  // [owner-thread] As write(), for the removal of `path` (remove_file_durably).
  write_ticket_ptr remove(std::filesystem::path path, std::function<void()> revert = {}) {
    return queue(std::move(path), std::nullopt, std::move(revert));
  }

  // [owner-thread] Waits until `ticket` is done, running here the reverts a failure sends to
  // this thread meanwhile; the failure, or nullopt when durable.
  std::optional<write_failure> wait_here(const write_ticket_ptr& ticket) {
    for (;;) {
      std::vector<std::shared_ptr<revert_task>> tasks;
      {
        std::unique_lock lock(mutex_);
        changed_.wait(lock, [&] { return !inbox_.empty() || ticket->done(); });
        tasks.swap(inbox_);
      }
      for (const auto& t : tasks) t->run();
      if (tasks.empty() && ticket->done()) return ticket->wait();
    }
  }

  // Waits for every queued job and the reverts of failures (running here those the owner's thread
  // has not run yet: call it once nothing else uses the owner's state, as a stage's stop), then
  // stops the writer thread. Later writes happen inline.
  void drain() {
    {
      std::lock_guard lock(mutex_);
      stopping_ = true;
    }
    changed_.notify_all();
    if (thread_.joinable()) thread_.join();  // the writer never waits for the owner
    std::unique_lock lock(mutex_);
    while (reverts_pending_ > 0) {
      changed_.wait(lock, [&] { return !inbox_.empty() || reverts_pending_ == 0; });
      std::vector<std::shared_ptr<revert_task>> tasks;
      tasks.swap(inbox_);
      lock.unlock();
      for (const auto& t : tasks) t->run();
      lock.lock();
    }
    post_ = nullptr;
  }

  // Holds the writer before its next job until resume(): the jobs queued meanwhile coalesce as a
  // slow disk would make them (for tests). [any-thread]
  void pause() {
    std::lock_guard lock(mutex_);
    paused_ = true;
  }
  void resume() {
    {
      std::lock_guard lock(mutex_);
      paused_ = false;
    }
    changed_.notify_all();
  }

  // Jobs waiting or being written (for tests and gauges).
  std::size_t pending() const {
    std::lock_guard lock(mutex_);
    return queue_.size() + (busy_ ? 1 : 0);
  }
  // Writes done since creation (a coalesced burst counts once).
  uint64_t writes() const { return writes_.load(); }

 private:
  struct job {
    std::filesystem::path path;
    std::optional<std::string> content;          // nullopt: remove the file
    std::vector<std::function<void()>> reverts;  // oldest first
    std::vector<write_ticket_ptr> tickets;
  };
  // The reverts of a failure, run once by whichever comes first: the owner's post, or the owner
  // waiting in wait_here().
  struct revert_task {
    std::atomic<bool> ran{false};
    std::function<void()> fn;
    void run() {
      if (!ran.exchange(true)) fn();
    }
  };

  write_ticket_ptr queue(std::filesystem::path path, std::optional<std::string> content,
                         std::function<void()> revert) {
    auto ticket = std::make_shared<write_ticket>();
    if (detail::handler_tickets) detail::handler_tickets->push_back(ticket);
    std::unique_lock lock(mutex_);
    if (!post_ || stopping_) {
      lock.unlock();
      try {
        apply(path, content);
      } catch (const storage_error& e) {
        if (revert) revert();
        const write_failure f{e.what(), e.public_message()};
        ticket->finish(&f);
        throw;
      }
      writes_.fetch_add(1);
      ticket->finish(nullptr);
      return ticket;
    }
    if (auto failed = failed_.find(path); failed != failed_.end()) {
      // Made on top of a change that failed and is being reverted: refused, and reverted with it.
      failed->second.reverts.push_back(std::move(revert));
      failed->second.tickets.push_back(ticket);
      return ticket;
    }
    if (!queue_.empty() && queue_.back().path == path) {
      job& last = queue_.back();  // not started: the newest content makes every change durable
      last.content = std::move(content);
      last.reverts.push_back(std::move(revert));
      last.tickets.push_back(ticket);
      return ticket;
    }
    queue_.push_back({std::move(path), std::move(content), {}, {}});
    queue_.back().reverts.push_back(std::move(revert));
    queue_.back().tickets.push_back(ticket);
    if (!thread_.joinable()) thread_ = std::thread([this] { run(); });
    lock.unlock();
    changed_.notify_all();
    return ticket;
  }

  static void apply(const std::filesystem::path& path, const std::optional<std::string>& content) {
    if (content)
      write_file_atomically(path, *content);
    else
      remove_file_durably(path);
  }

  void run() {
    std::unique_lock lock(mutex_);
    for (;;) {
      changed_.wait(lock, [&] { return (stopping_ || !queue_.empty()) && (!paused_ || stopping_); });
      if (queue_.empty()) return;  // stopping, and everything written
      job j = std::move(queue_.front());
      queue_.pop_front();
      busy_ = true;
      lock.unlock();
      std::optional<write_failure> failure;
      try {
        apply(j.path, j.content);
        writes_.fetch_add(1);
      } catch (const storage_error& e) {
        failure = write_failure{e.what(), e.public_message()};
      } catch (const std::exception& e) {
        failure = write_failure{e.what(), j.path.filename().string() + ": " + e.what()};
      }
      if (!failure) {
        for (const auto& t : j.tickets) t->finish(nullptr);
        lock.lock();
        busy_ = false;
        changed_.notify_all();
        continue;
      }
      lock.lock();
      busy_ = false;
      fail(std::move(j), *failure, lock);
    }
  }

  // Refuses the later jobs of the failed job's file, and reverts them all on the owner's thread.
  // Called with the lock held; returns with it held.
  void fail(job j, const write_failure& failure, std::unique_lock<std::mutex>& lock) {
    const std::filesystem::path path = j.path;
    job& refused = failed_[path];
    refused = std::move(j);
    for (auto it = queue_.begin(); it != queue_.end();) {
      if (it->path != path) {
        ++it;
        continue;
      }
      for (auto& r : it->reverts) refused.reverts.push_back(std::move(r));
      for (auto& t : it->tickets) refused.tickets.push_back(std::move(t));
      it = queue_.erase(it);
    }
    ++reverts_pending_;
    auto task = std::make_shared<revert_task>();
    task->fn = [this, path, failure] {
      job failed;
      {
        std::lock_guard guard(mutex_);
        failed = std::move(failed_[path]);
        failed_.erase(path);
      }
      // Newest first: the state ends as it was before the first failed change, as on disk.
      for (auto r = failed.reverts.rbegin(); r != failed.reverts.rend(); ++r) try {
          if (*r) (*r)();
        } catch (...) {
        }
      for (const auto& t : failed.tickets) t->finish(&failure);
      {
        std::lock_guard guard(mutex_);
        --reverts_pending_;
        std::erase_if(inbox_, [](const std::shared_ptr<revert_task>& t) { return t->ran.load(); });
      }
      changed_.notify_all();
    };
    inbox_.push_back(task);
    poster post = post_;
    lock.unlock();
    changed_.notify_all();
    bool posted = false;
    try {
      posted = post && post([task] { task->run(); });
    } catch (...) {
    }
    if (!posted) task->run();
    lock.lock();
  }

  poster post_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<job> queue_;
  std::map<std::filesystem::path, job> failed_;  // files whose failed jobs wait for their revert
  std::vector<std::shared_ptr<revert_task>> inbox_;
  std::size_t reverts_pending_ = 0;
  bool busy_ = false;
  bool paused_ = false;
  bool stopping_ = false;
  std::thread thread_;
  std::atomic<uint64_t> writes_{0};
};

// A writer that writes inline, for a store that was given none (a core library used on its own).
inline write_behind& inline_writer() {
  static write_behind writer;
  return writer;
}

}  // namespace marionette::sdk
