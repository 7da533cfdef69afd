// sdk::write_behind against the real file system: a writer thread, an owner thread with its own
// queue (as the pipeline thread is), and failures caused for real (a folder where the file goes).
#include <marionette/write_behind.hpp>

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
using marionette::sdk::write_behind;
using marionette::sdk::write_failure;
using marionette::sdk::write_ticket_ptr;

std::string read_all(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("marionette-write-behind-" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// A thread that runs what is posted to it, in order: the owner of the state, as the pipeline
// thread is a stage's.
class owner_thread {
 public:
  owner_thread() : thread_([this] { run(); }) {}
  ~owner_thread() { stop(); }
  bool post(std::function<void()> fn) {
    {
      std::lock_guard lock(mutex_);
      if (stopping_) return false;
      jobs_.push_back(std::move(fn));
    }
    ready_.notify_one();
    return true;
  }
  // Runs fn on the owner thread and waits for it.
  void run_here(const std::function<void()>& fn) {
    std::promise<void> done;
    post([&] {
      fn();
      done.set_value();
    });
    done.get_future().wait();
  }
  void stop() {
    {
      std::lock_guard lock(mutex_);
      stopping_ = true;
    }
    ready_.notify_one();
    if (thread_.joinable()) thread_.join();
  }
  std::thread::id id() const { return thread_.get_id(); }
  write_behind::poster poster() {
    return [this](std::function<void()> fn) { return post(std::move(fn)); };
  }

 private:
  void run() {
    std::unique_lock lock(mutex_);
    for (;;) {
      ready_.wait(lock, [&] { return stopping_ || !jobs_.empty(); });
      if (jobs_.empty()) return;
      auto fn = std::move(jobs_.front());
      jobs_.pop_front();
      lock.unlock();
      fn();
      lock.lock();
    }
  }
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::function<void()>> jobs_;
  bool stopping_ = false;
  std::thread thread_;
};

// Waits (bounded) for the ticket's outcome, which it records.
std::optional<write_failure> outcome(const write_ticket_ptr& t) {
  for (int i = 0; i < 500 && !t->done(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_TRUE(t->done());
  return t->done() ? t->wait() : std::nullopt;
}

TEST(WriteBehind, JobsAreWrittenInTheOrderTheyWereQueued) {
  const fs::path dir = fresh_dir("order");
  owner_thread owner;
  write_behind writer(owner.poster());
  std::mutex m;
  std::vector<std::string> finished;
  std::vector<write_ticket_ptr> tickets;
  writer.pause();
  owner.run_here([&] {
    for (const char* name : {"c.json", "a.json", "b.json", "a.json"})
      tickets.push_back(writer.write(dir / name, name));
  });
  for (size_t i = 0; i < tickets.size(); ++i)
    tickets[i]->then([&, i](const write_failure* f) {
      std::lock_guard lock(m);
      finished.push_back(std::to_string(i) + (f ? " failed" : ""));
    });
  writer.resume();
  for (const auto& t : tickets) EXPECT_FALSE(outcome(t));
  // a.json twice, but not one after the other: both are written, in order.
  EXPECT_EQ(finished, (std::vector<std::string>{"0", "1", "2", "3"}));
  EXPECT_EQ(writer.writes(), 4u);
  EXPECT_EQ(read_all(dir / "a.json"), "a.json");
  EXPECT_EQ(read_all(dir / "c.json"), "c.json");
}

TEST(WriteBehind, ABurstOfOneFileIsWrittenOnceWithTheNewestContentAndAnswersEveryChange) {
  const fs::path dir = fresh_dir("burst");
  owner_thread owner;
  write_behind writer(owner.poster());
  std::vector<write_ticket_ptr> tickets;
  writer.pause();
  owner.run_here([&] {
    for (int i = 1; i <= 20; ++i) tickets.push_back(writer.write(dir / "store.json", std::to_string(i)));
  });
  EXPECT_EQ(writer.pending(), 1u);
  for (const auto& t : tickets) EXPECT_FALSE(t->done()) << "answered before anything was written";
  writer.resume();
  for (const auto& t : tickets) EXPECT_FALSE(outcome(t));
  EXPECT_EQ(writer.writes(), 1u);
  EXPECT_EQ(read_all(dir / "store.json"), "20");
}

TEST(WriteBehind, AFailedWriteRevertsOnTheOwnerThreadAndRefusesTheWritesQueuedOnTopOfIt) {
  const fs::path dir = fresh_dir("failure");
  fs::create_directories(dir / "store.json" / "in-the-way");  // a folder where the file goes
  owner_thread owner;
  write_behind writer(owner.poster());
  // The owner's state: a list of edits; each change's revert takes its own edit back.
  std::vector<std::string> state{"kept"};
  std::vector<std::string> reverted;
  std::vector<std::thread::id> revert_threads;
  write_ticket_ptr first, other, second;
  writer.pause();
  const auto edit = [&](const std::string& name, const fs::path& file) {
    state.push_back(name);
    return writer.write(file, name, [&, name] {
      reverted.push_back(name);
      revert_threads.push_back(std::this_thread::get_id());
      std::erase(state, name);
    });
  };
  owner.run_here([&] {
    first = edit("first", dir / "store.json");
    other = edit("other", dir / "other.json");  // another file: not concerned
    second = edit("second", dir / "store.json");
  });
  writer.resume();
  const auto f1 = outcome(first);
  const auto f2 = outcome(second);
  ASSERT_TRUE(f1);
  ASSERT_TRUE(f2);
  EXPECT_FALSE(outcome(other));
  EXPECT_EQ(f1->public_message, "store.json: Is a directory");
  EXPECT_EQ(f2->public_message, "store.json: Is a directory");
  EXPECT_NE(f1->message.find((dir / "store.json").string()), std::string::npos) << f1->message;
  // Newest first, on the owner's thread; memory is as the disk again.
  std::vector<std::string> now;
  owner.run_here([&] { now = state; });
  EXPECT_EQ(reverted, (std::vector<std::string>{"second", "first"}));
  for (const auto& id : revert_threads) EXPECT_EQ(id, owner.id());
  EXPECT_EQ(now, (std::vector<std::string>{"kept", "other"}));
  EXPECT_EQ(read_all(dir / "other.json"), "other");
  // The file is writable again: the next change is written, not refused.
  fs::remove_all(dir / "store.json");
  write_ticket_ptr again;
  owner.run_here([&] { again = writer.write(dir / "store.json", "again"); });
  EXPECT_FALSE(outcome(again));
  EXPECT_EQ(read_all(dir / "store.json"), "again");
}

TEST(WriteBehind, DrainWritesEverythingQueuedAndStopsTheThread) {
  const fs::path dir = fresh_dir("drain");
  owner_thread owner;
  write_behind writer(owner.poster());
  std::vector<write_ticket_ptr> tickets;
  writer.pause();
  owner.run_here([&] {
    for (int i = 0; i < 10; ++i)
      tickets.push_back(writer.write(dir / ("f" + std::to_string(i % 3) + ".json"), std::to_string(i)));
  });
  writer.drain();  // also while paused: a stop writes what was queued
  for (const auto& t : tickets) {
    EXPECT_TRUE(t->done());
    EXPECT_FALSE(t->wait());
  }
  EXPECT_EQ(writer.pending(), 0u);
  EXPECT_EQ(read_all(dir / "f0.json"), "9");
  EXPECT_EQ(read_all(dir / "f1.json"), "7");
  EXPECT_EQ(read_all(dir / "f2.json"), "8");
  EXPECT_TRUE(writer.writes_inline());  // no thread left: a later write is done in write() itself
}

TEST(WriteBehind, DrainRunsTheRevertsTheOwnerThreadCanNoLongerRun) {
  const fs::path dir = fresh_dir("drain-failure");
  fs::create_directories(dir / "store.json" / "in-the-way");
  owner_thread owner;
  write_behind writer(owner.poster());
  bool reverted = false;
  write_ticket_ptr t;
  writer.pause();
  owner.run_here([&] { t = writer.write(dir / "store.json", "x", [&] { reverted = true; }); });
  owner.stop();  // the owner's thread is gone, as a stopped pipeline's
  writer.drain();
  EXPECT_TRUE(reverted);
  ASSERT_TRUE(t->done());
  EXPECT_TRUE(t->wait());
}

TEST(WriteBehind, WaitHereRunsTheRevertOnTheWaitingOwnerThread) {
  const fs::path dir = fresh_dir("wait-here");
  fs::create_directories(dir / "store.json" / "in-the-way");
  owner_thread owner;
  write_behind writer(owner.poster());
  std::thread::id reverted_on;
  std::optional<write_failure> failure;
  // The owner waits for its own write: the revert cannot wait for the owner's queue.
  owner.run_here([&] {
    auto t = writer.write(dir / "store.json", "x", [&] { reverted_on = std::this_thread::get_id(); });
    failure = writer.wait_here(t);
  });
  ASSERT_TRUE(failure);
  EXPECT_EQ(reverted_on, owner.id());
}

TEST(WriteBehind, InlineWritesRevertAndThrowWhenTheyFail) {
  const fs::path dir = fresh_dir("inline");
  fs::create_directories(dir / "store.json" / "in-the-way");
  write_behind writer;
  bool reverted = false;
  EXPECT_THROW(writer.write(dir / "store.json", "x", [&] { reverted = true; }),
               marionette::sdk::storage_error);
  EXPECT_TRUE(reverted);
  auto t = writer.write(dir / "other.json", "y");
  EXPECT_TRUE(t->done());
  EXPECT_EQ(read_all(dir / "other.json"), "y");
}

TEST(WriteBehind, ARemovalIsQueuedAsAWriteIs) {
  const fs::path dir = fresh_dir("remove");
  owner_thread owner;
  write_behind writer(owner.poster());
  write_ticket_ptr written, removed;
  owner.run_here([&] {
    written = writer.write(dir / "clip.bvh", "HIERARCHY");
    removed = writer.remove(dir / "clip.bvh");
  });
  EXPECT_FALSE(outcome(written));
  EXPECT_FALSE(outcome(removed));
  EXPECT_FALSE(fs::exists(dir / "clip.bvh"));
}

}  // namespace
