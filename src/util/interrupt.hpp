#pragma once
// Ctrl-C / SIGTERM: the handler only records the signal; long loops poll it between steps,
// write a checkpoint and stop cleanly.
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

// Thrown when a run stopped on a signal after writing its checkpoint.
struct Interrupted {
  int signal;
  std::string checkpoint;
};

}  // namespace grainlab
