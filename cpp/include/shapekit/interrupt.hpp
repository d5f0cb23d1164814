#pragma once
// Cancellation of long C++ calls. Loops that may run for seconds call interruption_point(); it asks the host (the Python bindings install a poll that runs
// Python's signal handlers) at most every 50 ms per thread and throws Interrupted when the host
// wants the call to stop. Interrupted unwinds like any exception, so the call returns nothing and
// whatever it was building is freed. Without a poll installed (C++ use), nothing ever stops.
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

}  // namespace shapekit
