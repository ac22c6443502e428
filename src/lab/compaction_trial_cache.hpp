#pragma once
// A cache of compaction trials shared by preparations (docs/runs.md, "The compaction-trial
// cache"). A trial's end state depends only on the grown cloud it starts from, the protocol's
// keys other than those of the friction search, and the compaction friction: two specimens of a
// study that differ only in their target e0 (the same seed, grading, p'0) start their search with
// the same frictionless and test-friction trials. The cache keeps each trial's end state under a
// key of all three, so the second specimen takes them from the first instead of computing them
// again, bit for bit the same (the engine is deterministic; results do not depend on the thread
// count). Content-addressed files, written atomically: preparations running side by side may
// share one directory; a file whose key text differs from the one asked for is never used.
#include <optional>
#include <string>

#include "engine/simulation.hpp"
#include "lab/friction_search.hpp"

namespace grainlab {

class CompactionTrialCache {
 public:
  // `directory` "": no cache (every call misses, nothing is stored). `protocol_text`: the run's
  // protocol.toml; `grown`: the model the trials start from; `lab_state`: the wing's state bytes.
  CompactionTrialCache(std::string directory, const std::string& protocol_text, const Simulation& grown,
                       const std::vector<char>& lab_state);
  bool enabled() const { return !directory_.empty(); }
  // The trial at `friction` if a preparation with the same key computed it: its record and end state.
  std::optional<PreparationTrial> find(double friction, Simulation& end_state) const;
  void store(const PreparationTrial& trial, const Simulation& end_state) const;

 private:
  std::string path_of(double friction) const;
  std::string directory_, key_text_;
  std::uint64_t key_ = 0;
};

// The protocol's text without what does not change a compaction trial: the friction search's own
// keys (specimen.target_void_ratio, void_ratio_definition, void_ratio_tolerance, max_trials,
// densest_if_unreachable),
// the thread count and the output's progress and checkpoint intervals; comments and layout
// dropped (toml++'s canonical form).
std::string trial_relevant_protocol(const std::string& protocol_text);

}  // namespace grainlab
