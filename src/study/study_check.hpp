#pragma once
// `grainlab check` of any input: a study file (a [study] table) is read as `grainlab study` reads
// it, every job's protocol validated; a protocol or scene goes to the lab's check
// (lab/run/input_check.hpp). The CLI and the Python module call this one function.
#include <string>

namespace grainlab {

bool is_study_file(const std::string& file);

// What check says of a study: its jobs, each with its kind and specimen; throws ConfigError with
// file, key and reason where `grainlab study` would refuse it.
std::string check_study(const std::string& file);

// check_study for a study file, check_input for a protocol or scene.
std::string check_any_input(const std::string& file);

}  // namespace grainlab
