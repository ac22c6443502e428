#pragma once
// `grainlab check FILE`: an input validated without running it, with what a run of it would
// do. The same library call serves the command and Python (grainlab.check). Every refusal is
// the one `grainlab run` would make (ConfigError, exit 2): the same readers, the same size
// limits (check_specimen_size, refuse_small_diameter_ratio, refuse_small_cell) and the same
// loading of a [start] state with its protocol keys applied.
#include <string>

namespace grainlab {

// A protocol (it has [specimen], [start] or [[stages]]) or else a scene.
bool is_protocol_file(const std::string& file);

// The report of `grainlab check FILE` (several lines), or ConfigError.
std::string check_input(const std::string& file);

// What a run refuses of a protocol file before it reads any state: its keys, and a specimen's
// size and its D/d_max or cell size (ConfigError). For protocols written before their start
// state exists (a study's tests).
void validate_protocol_file(const std::string& file);

// A specimen the preparation would refuse, refused before anything is drawn or written: its
// size (check_specimen_size), then, from the sizes it draws, its D/d_max or its cell's edge.
struct ProtocolSpec;
void refuse_unpreparable_specimen(const ProtocolSpec& spec);

}  // namespace grainlab
