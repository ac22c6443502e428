#pragma once
// The machine a run ran on: the CPU's name, family and model as /proc/cpuinfo gives them, and
// its logical cores. Every run's manifest.json carries it (its "host" object), so that a time in
// a report can always name the CPU it was measured on.
#include <string>

namespace grainlab {

struct HostInfo {
  std::string cpu = "unknown";  // "model name" (x86), or "CPU implementer/part" (ARM)
  int cpu_family = -1, cpu_model = -1;  // x86 only; -1 elsewhere
  unsigned cores = 0;                   // logical cores (std::thread::hardware_concurrency)
};

HostInfo host_info();

// "AMD EPYC (family 25, model 1), 2 cores".
std::string host_text(const HostInfo& host);

}  // namespace grainlab
