#pragma once
// Tiny protocol runs for the command-line tests: a 400-sphere specimen prepared once per test
// process (about a second), and short stage lists that start from it.
#include <unistd.h>

#include <filesystem>
#include <string>

#include "support/files.hpp"
#include "support/process.hpp"
#include "support/tiny_specimen.hpp"

namespace grainlab::test {

inline const std::string kGrainlab = GRAINLAB_BINARY;

// The consolidated state of the tiny specimen (prepared on the first call, in a temp_folder of
// this process: tests may run in parallel processes).
inline const std::string& tiny_consolidated_state() {
  struct Prepared {
    std::string folder, state;
    Prepared() : folder(temp_folder("grainlab-tiny-specimen")) {
      write_file(folder, "prep.toml", kTinySpecimen);
      shell(kGrainlab + " run " + folder + "/prep.toml -o " + folder + "/prep > " + folder + "/prep.log 2>&1");
      state = folder + "/prep/consolidated.state";
    }
  };
  static const Prepared prepared;
  return prepared.state;
}

// `grainlab ARGS` through the shell, its output into a log in `folder`, killed after
// `limit_seconds` (a guard far above what the command takes): the exit code, and the output in
// `log_text`.
inline int run_grainlab_logged(const std::string& folder, const std::string& args, std::string& log_text,
                               int limit_seconds) {
  const std::string log = folder + "/last-" + std::to_string(::getpid()) + ".log";
  const int code = shell("timeout -s KILL " + std::to_string(limit_seconds) + " " + kGrainlab + " " + args + " > " + log +
                         " 2>&1");
  log_text = read_file(log);
  return code;
}

// `grainlab run FOLDER/NAME.toml -o FOLDER/NAME OPTIONS`, its output into FOLDER/NAME.log: the exit code.
inline int run_named_protocol(const std::string& folder, const std::string& name, const std::string& options = "") {
  return shell(kGrainlab + " run " + folder + "/" + name + ".toml -o " + folder + "/" + name + options + " > " + folder +
               "/" + name + ".log 2>&1");
}

// A protocol from the tiny specimen's state: one drained stage of `steps` steps, then `extra`.
inline std::string tiny_protocol(int steps = 600, const std::string& extra = "") {
  return "[start]\nstate = \"" + tiny_consolidated_state() + "\"\n" +
         "[[stages]]\nname = \"shear\"\ntype = \"drained\"\naxial_strain_rate = 5.0\n[stages.stop]\nmax_steps = " +
         std::to_string(steps) + "\n" + extra;
}

}  // namespace grainlab::test
