#pragma once
// Library calls that run for seconds with no point to stop at, made interruptible from outside
// (see interrupt.hpp).
#include <chrono>
#include <exception>
#include <future>
#include <memory>
#include <thread>
#include <type_traits>

#include "shapekit/interrupt.hpp"

namespace shapekit {

// f() on a thread of its own while the calling thread polls for a stop: for library calls that
// run for seconds with no point to stop at. Returns what f returns (or rethrows what it threw).
// On a stop, Interrupted is thrown at once and f runs on to its end in the background, so f must
// own or share everything it touches. f reports progress into the caller's scope (interrupt.hpp).
template <class F>
auto run_interruptibly(F f) -> decltype(f()) {
  using Result = decltype(f());
  auto done = std::make_shared<std::promise<Result>>();
  std::future<Result> finished = done->get_future();
  std::thread([f = std::move(f), done, context = progress_context()]() mutable {
    exchange_progress_context(std::move(context));
    try {
      if constexpr (std::is_void_v<Result>) {
        f();
        done->set_value();
      } else {
        done->set_value(f());
      }
    } catch (...) {
      done->set_exception(std::current_exception());
    }
  }).detach();
  while (finished.wait_for(std::chrono::milliseconds(5)) != std::future_status::ready) interruption_point();
  return finished.get();
}

}  // namespace shapekit
