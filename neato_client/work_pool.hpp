// A few worker threads running blocking jobs; jobs with the same key run one at a time and in
// order (one robot, one connection), jobs with different keys run in parallel.
#pragma once

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "base/caught.hpp"
#include "base/executor.hpp"
#include "base/result.hpp"

namespace roboclean::neato {

class WorkPool {
 public:
  explicit WorkPool(size_t threads);
  ~WorkPool();
  WorkPool(const WorkPool&) = delete;
  WorkPool& operator=(const WorkPool&) = delete;

  void submit(const std::string& key, std::function<void()> job);

  // A backend's blocking call: @p work runs on strand @p key behind an exception barrier (a
  // throw is logged as @p component's, counted, and answered as an Errc::Protocol error naming
  // @p who), and @p done gets the result on @p executor, unless @p alive has gone false by then.
  template <class T>
  void call(const std::string& key, Executor& executor, std::shared_ptr<std::atomic<bool>> alive,
            const char* component, std::string who, std::function<T()> work,
            std::function<void(T)> done) {
    submit(key, [&executor, alive = std::move(alive), component, who = std::move(who),
                 work = std::move(work), done = std::move(done)]() mutable {
      T result = [&]() -> T {
        try {
          return work();
        } catch (const std::exception& e) {
          spdlog::error("{}: {}: the call failed with an exception: {}", component, who, e.what());
          count_caught(component);
          return T(fail(Errc::Protocol, fmt::format("{}: internal error: {}", who, e.what())));
        } catch (...) {
          spdlog::error("{}: {}: the call failed with an exception", component, who);
          count_caught(component);
          return T(fail(Errc::Protocol, who + ": internal error"));
        }
      }();
      if (!alive->load()) return;
      executor.post([alive, done = std::move(done), r = std::move(result)]() mutable {
        if (alive->load()) done(std::move(r));
      });
    });
  }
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
