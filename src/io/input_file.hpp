#pragma once
// Why a path cannot be read as an input file ("" if it can): it must exist and be a regular
// file (or a link to one). A FIFO would block the reader until someone writes into it, and a
// device such as /dev/zero never ends; both are refused before they are opened.
#include <string>
#include <sys/stat.h>

namespace grainlab {

inline std::string input_file_problem(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return "no such file";
  if (S_ISDIR(st.st_mode)) return "is a directory, not an input file";
  if (S_ISFIFO(st.st_mode)) return "is a FIFO (named pipe), not a regular file: give a file";
  if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode)) return "is a device, not a regular file: give a file";
  if (!S_ISREG(st.st_mode)) return "is not a regular file: give a file";
  return "";
}

}  // namespace grainlab
