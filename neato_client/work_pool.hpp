// A few worker threads running blocking jobs; jobs with the same key run one at a time and in
// order (one robot, one connection), jobs with different keys run in parallel.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace roboclean::neato {

class WorkPool {
 public:
  explicit WorkPool(size_t threads);
  ~WorkPool();
  WorkPool(const WorkPool&) = delete;
  WorkPool& operator=(const WorkPool&) = delete;

  void submit(const std::string& key, std::function<void()> job);
  // Jobs waiting (not running), over all keys.
  size_t queued() const;
  // Lets running jobs finish, drops queued ones, joins the threads.
  void stop();

 private:
  struct Strand {
    std::deque<std::function<void()>> jobs;
    bool active = false;  // in ready_ or running
  };
  void run();

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::map<std::string, Strand> strands_;
  std::deque<std::string> ready_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace roboclean::neato
