// Runs a function on an executor's thread and waits for its result: how the HTTP threads of the
// simulated servers reach the simulator, which lives on its executor.
#pragma once

#include <future>
#include <memory>
#include <utility>

#include "base/executor.hpp"

namespace roboclean::sim {

template <class F>
auto run_on(Executor& executor, F&& fn) -> decltype(fn()) {
  auto task = std::make_shared<std::packaged_task<decltype(fn())()>>(std::forward<F>(fn));
  auto future = task->get_future();
  executor.post([task] { (*task)(); });
  return future.get();
}

}  // namespace roboclean::sim
