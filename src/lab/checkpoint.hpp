#pragma once
// Checkpoints of a lab run: the model's state file (io/state_file.hpp) with a run block in its
// extra part (the wing's state, the stage to continue with and its runtime, finished stages,
// the second-order-work window start, the series size). Every field is written on its own,
// with a version: the bytes depend on the values only, never on a compiler's struct layout.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/binary_io.hpp"
#include "lab/stage_state.hpp"
#include "measure/second_order_work.hpp"

namespace grainlab {

// Version 3: the run id and the protocol's hash and text first (version 2, without them, is
// still read).
// Version 4: the run id and the wall-clock seconds moved to the run record beside the file.
// Version 5: the stage runtime carries the cyclic law's state (lab/cyclic_law.hpp) and its
// series rows for the onset criteria (lab/instability.hpp) instead of the window counts.
constexpr std::uint32_t kRunBlockVersion = 5;

// The run record beside a checkpoint (step-N.state -> step-N.run.json): what is no function
// of the run's inputs, the run id and the wall-clock seconds, kept out of the state file so
// that two identical runs write identical checkpoints. Written before its state file.
std::string run_record_path(const std::string& checkpoint_file);
void write_run_record(const std::string& checkpoint_file, const nlohmann::json& record);
std::optional<nlohmann::json> read_run_record(const std::string& checkpoint_file);

// Removes every `key` of a JSON document (in objects at any depth) and returns them in a
// document of the same shape; put_back_key restores them.
nlohmann::json take_key(nlohmann::json& document, const std::string& key);
void put_back_key(nlohmann::json& document, const nlohmann::json& taken);

void write_stage_state(BinaryWriter& out, const StageState& state);
StageState read_stage_state(BinaryReader& in);

void write_work_snapshot(BinaryWriter& out, const WorkSnapshot& snapshot);
WorkSnapshot read_work_snapshot(BinaryReader& in);

// The checkpoint files of a run directory, newest first (names sort by step), and the name
// of the one taken at `step`.
std::vector<std::string> checkpoints_newest_first(const std::string& run_directory);
std::string checkpoint_path(const std::string& run_directory, std::uint64_t step);
// Removes all but the newest `kept`.
void prune_checkpoints(const std::string& run_directory, int kept);

// The preparation's checkpoint, written after each compaction trial: the grown cloud (its model
// state) with the trials so far, and the state the best trial so far ended in.
std::string preparation_checkpoint_path(const std::string& run_directory);
std::string preparation_trial_path(const std::string& run_directory, std::size_t trial);
// The preparation's progress checkpoint inside its growth or inside a compaction trial.
std::string preparation_progress_path(const std::string& run_directory);
// Removes the preparation's checkpoint files but those in `keep`.
void remove_preparation_checkpoints(const std::string& run_directory, const std::vector<std::string>& keep = {});

}  // namespace grainlab
