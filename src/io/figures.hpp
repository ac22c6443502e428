#pragma once
// `grainlab plot`: the paper's figures of runs, drawn by scripts/plot_run.py with Debian's
// python3 (matplotlib, numpy), found beside the installed binary (io/installed_files.hpp;
// GRAINLAB_PLOT_SCRIPT names another script).
#include <string>
#include <vector>

namespace grainlab {

// Draws the figures of the run directories `runs` into `out_dir` (default RUN/figures, or
// ./figures-compare for several runs); returns the script's exit code.
int plot_runs(const std::vector<std::string>& runs, const std::string& out_dir);

}  // namespace grainlab
