#pragma once
// The files grainlab ships beside its binary: the scripts `grainlab plot` and `grainlab study`
// run, the examples, the docs and the benchmark packing. An installed grainlab (cmake --install,
// the Debian package, pip) finds them in PREFIX/share/grainlab, relative to its own files: the
// binary PREFIX/bin/grainlab, or the Python module under PREFIX/lib/python3.X/.../grainlab/
// (dladdr), never in the source tree it was built from; code run from its build tree finds them
// in that source tree.
#include <string>

namespace grainlab {

// PREFIX/share/grainlab above this code's file when it is there, else the source tree for code
// that lives in its build tree, else "" (an installation without its shared files).
std::string shared_files_directory();

// A script of scripts/: the environment variable `variable` when set, else the shared files'
// copy. Throws std::runtime_error naming where it looked when there is none.
std::string installed_script(const char* variable, const char* name);

// A shipped file by its path in the source tree (e.g. "bench/packing-33480.txt"): `path` itself
// when it exists (relative to the current directory), else the shared files' copy, else `path`.
std::string shipped_file(const std::string& path);

}  // namespace grainlab
