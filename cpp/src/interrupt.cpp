#include "shapekit/interrupt.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <utility>

namespace shapekit {

namespace {

std::atomic<InterruptPoll> g_poll{nullptr};
// Set by the first thread whose poll said stop, so that the operation's other threads stop at
// their next interruption point without asking the host themselves.
std::atomic<bool> g_stop{false};

constexpr auto kPollInterval = std::chrono::milliseconds(50);

thread_local ProgressContext t_context;

bool cancelled_here() { return t_context.progress && t_context.progress->cancelled(); }

}  // namespace

void set_interrupt_poll(InterruptPoll poll) { g_poll.store(poll); }

void clear_interrupt() { g_stop.store(false); }

bool stop_requested() {
  thread_local std::chrono::steady_clock::time_point next_poll{};
  if (g_stop.load(std::memory_order_relaxed) || cancelled_here()) return true;
  const InterruptPoll poll = g_poll.load(std::memory_order_relaxed);
  if (!poll) return false;
  const auto now = std::chrono::steady_clock::now();
  if (now < next_poll) return false;
  next_poll = now + kPollInterval;
  if (!poll()) return cancelled_here();  // the poll may have cancelled this call alone
  g_stop.store(true);
  return true;
}

void interruption_point() {
  if (stop_requested()) throw Interrupted();
}

void Progress::advance(double f) {
  f = std::clamp(f, 0.0, 1.0);  // NaN stays out: clamp keeps it, the comparison below refuses it
  double seen = fraction_.load(std::memory_order_relaxed);
  while (f > seen && !fraction_.compare_exchange_weak(seen, f, std::memory_order_relaxed)) {
  }
}

const ProgressContext& progress_context() { return t_context; }

ProgressContext exchange_progress_context(ProgressContext context) {
  return std::exchange(t_context, std::move(context));
}

ProgressScope::ProgressScope()
    : progress_(std::make_shared<Progress>()), previous_(exchange_progress_context({progress_, 0.0, 1.0})) {}

ProgressScope::~ProgressScope() { exchange_progress_context(std::move(previous_)); }

void ProgressScope::stage(double begin, double end) {
  if (t_context.progress != progress_) return;  // not the innermost scope of this thread
  t_context.begin = std::clamp(begin, 0.0, 1.0);
  t_context.end = std::clamp(end, t_context.begin, 1.0);
  progress_->advance(t_context.begin);
}

void report_progress(double fraction) {
  if (!t_context.progress) return;
  t_context.progress->advance(t_context.begin + std::clamp(fraction, 0.0, 1.0) * (t_context.end - t_context.begin));
}

ProgressStage::ProgressStage(double begin, double end) : previous_(t_context) {
  if (!t_context.progress) return;
  const double width = previous_.end - previous_.begin, b = std::clamp(begin, 0.0, 1.0);
  t_context.begin = previous_.begin + b * width;
  t_context.end = previous_.begin + std::clamp(end, b, 1.0) * width;
  t_context.progress->advance(t_context.begin);
}

ProgressStage::~ProgressStage() {
  if (t_context.progress) t_context.progress->advance(t_context.end);
  t_context = std::move(previous_);
}

ProgressCounter::ProgressCounter(std::size_t total)
    : context_(t_context), total_(total), step_(std::max<std::size_t>(1, total / 256)) {}

void ProgressCounter::add(std::size_t n) {
  if (!context_.progress || total_ == 0) return;
  const std::size_t before = done_.fetch_add(n, std::memory_order_relaxed);
  if ((before + n) / step_ == before / step_) return;
  const double f = static_cast<double>(std::min(before + n, total_)) / static_cast<double>(total_);
  context_.progress->advance(context_.begin + f * (context_.end - context_.begin));
}

}  // namespace shapekit
