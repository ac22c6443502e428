#pragma once
// Ctrl-C / SIGTERM: the handler only records the signal; every long loop (stages, the
// preparation's placement and growth, scene runs, bench) polls it between steps, finishes the
// step, flushes its outputs and stops cleanly by throwing Interrupted.
#include <atomic>
#include <csignal>
#include <string>

namespace grainlab {

inline std::atomic<int>& interrupt_signal() {
  static std::atomic<int> signal{0};
  return signal;
}

inline void install_interrupt_handlers() {
  auto handler = [](int s) { interrupt_signal().store(s); };
  std::signal(SIGINT, handler);
  std::signal(SIGTERM, handler);
}

// Thrown when a run stopped on a signal after finishing its step, flushing its outputs and
// writing its checkpoint (protocol stages) or manifest (scenes); `grainlab` exits with code 3.
struct Interrupted {
  int signal;
  std::string checkpoint;  // "" when there is nothing to resume from
  std::string during;      // what was stopped, e.g. "while growing the particle cloud"
};

}  // namespace grainlab
