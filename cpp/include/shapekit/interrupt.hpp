#pragma once
// Cancellation and progress of long C++ calls. Loops that may run for seconds call interruption_point(); it asks the
// host (the Python bindings install a poll that runs Python's signal handlers) at most every 50 ms per thread and
// throws Interrupted when the host wants the call to stop. Interrupted unwinds like any exception, so the call returns
// nothing and whatever it was building is freed. Without a poll installed (C++ use), nothing ever stops.
#include <atomic>
#include <cstddef>
#include <memory>
#include <stdexcept>

namespace shapekit {

// The host asked the running operation to stop (Ctrl-C in Python: KeyboardInterrupt).
struct Interrupted : std::runtime_error {
  Interrupted() : std::runtime_error("interrupted") {}
};

// Returns true when the running operation should stop. Called from any thread the operation
// runs on (TBB workers included), at most every 50 ms on each.
using InterruptPoll = bool (*)();

// Installs the poll (nullptr: none); thread-safe.
void set_interrupt_poll(InterruptPoll poll);

// Whether a stop was requested (asking the host when 50 ms have passed on this thread); for
// loops inside libraries that take an interrupter and return early (OpenVDB's tools).
bool stop_requested();

// Throws Interrupted when a stop was requested. Costs a clock read (~20 ns): call it once per
// iteration of a loop whose body costs a microsecond or more, every ~1000 iterations of cheaper ones.
void interruption_point();

// Forgets a stop request seen by some thread, so that the next call starts afresh; the bindings
// call it when they turn Interrupted into a Python exception.
void clear_interrupt();

// ---------------------------------------------------------------------------------------- progress
// A long operation reports the fraction of its work done (report_progress, ProgressCounter) at or
// near its interruption points; the host opens a ProgressScope on the calling thread around the
// call and reads the fraction from its poll, which also may cancel the operation (Progress::cancel:
// its next interruption point on the calling thread throws Interrupted). Without a scope, reports
// cost a thread-local read and go nowhere.

// The state of one progressing call, shared by its threads and the host.
class Progress {
 public:
  // The fraction done, in [0, 1], never decreasing.
  double fraction() const { return fraction_.load(std::memory_order_relaxed); }
  // Raises the fraction to `f` (clamped to [0, 1]); a lower value is ignored.
  void advance(double f);
  // Stops this call (not others) at its next interruption point on the thread that opened the scope
  // or on threads it handed the scope to (run_interruptibly).
  void cancel() { cancelled_.store(true, std::memory_order_relaxed); }
  bool cancelled() const { return cancelled_.load(std::memory_order_relaxed); }

 private:
  std::atomic<double> fraction_{0.0};
  std::atomic<bool> cancelled_{false};
};

// Where a thread's reports go: a Progress and the part [begin, end] of it that the current stage fills.
struct ProgressContext {
  std::shared_ptr<Progress> progress;
  double begin = 0.0, end = 1.0;
};

// The calling thread's context (an empty progress outside any scope).
const ProgressContext& progress_context();
// Installs `context` on this thread (the worker threads of run_interruptibly); returns the previous one.
ProgressContext exchange_progress_context(ProgressContext context);

// Opens a scope on this thread for the host: the operations run inside report into progress(),
// in the stage set by stage(). Scopes nest; closing one restores the enclosing one.
class ProgressScope {
 public:
  ProgressScope();
  ~ProgressScope();
  ProgressScope(const ProgressScope&) = delete;
  ProgressScope& operator=(const ProgressScope&) = delete;
  const std::shared_ptr<Progress>& progress() const { return progress_; }
  // The part [begin, end] of the fraction that the next operations fill (host-side stages: a
  // Python function calling the core twice); raises the fraction to `begin`.
  void stage(double begin, double end);

 private:
  std::shared_ptr<Progress> progress_;
  ProgressContext previous_;
};

// `fraction` (in [0, 1]) of the current stage done, on the thread that opened the scope.
void report_progress(double fraction);
inline void report_progress(std::size_t done, std::size_t total) {
  report_progress(total ? static_cast<double>(done) / static_cast<double>(total) : 1.0);
}

// A part of an operation: reports made while it lives fill [begin, end] of the enclosing stage (0.3, 0.9:
// the solve of a Poisson reconstruction); its end is reported when it closes.
class ProgressStage {
 public:
  ProgressStage(double begin, double end);
  ~ProgressStage();
  ProgressStage(const ProgressStage&) = delete;
  ProgressStage& operator=(const ProgressStage&) = delete;

 private:
  ProgressContext previous_;
};

// Items of a stage counted from any thread (TBB workers included) into the stage current where the
// counter was made: `add` costs an atomic add, and updates the fraction every `total / 256` items.
class ProgressCounter {
 public:
  explicit ProgressCounter(std::size_t total);
  void add(std::size_t n = 1);

 private:
  ProgressContext context_;
  std::size_t total_, step_;
  std::atomic<std::size_t> done_{0};
};

}  // namespace shapekit
