#include "io/figures.hpp"

#include <cstdio>

#include "io/child_process.hpp"
#include "io/installed_files.hpp"

namespace grainlab {

int plot_runs(const std::vector<std::string>& runs, const std::string& out_dir) {
  std::vector<std::string> args{"/usr/bin/python3", installed_script("GRAINLAB_PLOT_SCRIPT", "plot_run.py")};
  if (!out_dir.empty()) args.insert(args.end(), {"-o", out_dir});
  args.push_back("--");  // run directories are never taken for options
  args.insert(args.end(), runs.begin(), runs.end());
  std::fflush(stdout);
  return run_foreground(args);
}

}  // namespace grainlab
