#include "shapekit/interrupt.hpp"

#include <atomic>
#include <chrono>

namespace shapekit {

namespace {

std::atomic<InterruptPoll> g_poll{nullptr};
// Set by the first thread whose poll said stop, so that the operation's other threads stop at
// their next interruption point without asking the host themselves.
std::atomic<bool> g_stop{false};

constexpr auto kPollInterval = std::chrono::milliseconds(50);

}  // namespace

void set_interrupt_poll(InterruptPoll poll) { g_poll.store(poll); }

void clear_interrupt() { g_stop.store(false); }

bool stop_requested() {
  thread_local std::chrono::steady_clock::time_point next_poll{};
  if (g_stop.load(std::memory_order_relaxed)) return true;
  const InterruptPoll poll = g_poll.load(std::memory_order_relaxed);
  if (!poll) return false;
  const auto now = std::chrono::steady_clock::now();
  if (now < next_poll) return false;
  next_poll = now + kPollInterval;
  if (!poll()) return false;
  g_stop.store(true);
  return true;
}

void interruption_point() {
  if (stop_requested()) throw Interrupted();
}

}  // namespace shapekit
