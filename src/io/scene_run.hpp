#pragma once
// `grainlab run SCENE.toml -o DIR`: an explicit scene (docs/scene-reference.md) stepped to its
// end, its outputs written on schedule, its health checked at each output, stopped cleanly by
// SIGINT/SIGTERM (outputs flushed, manifest written; Interrupted). A scene run is not resumable.
#include <string>

namespace grainlab {

// Runs the scene in `file` into `out_dir` (created, locked; an earlier run's files removed first
// with `overwrite`); returns 0.
int run_scene_file(const std::string& file, const std::string& out_dir, bool overwrite);

}  // namespace grainlab
