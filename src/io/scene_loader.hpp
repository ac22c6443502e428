#pragma once
// Scenes: materials, explicit particles, walls, time step and outputs from a TOML file.
// Every key is documented in docs/scene-reference.md.
#include <cstdint>
#include <string>

#include "engine/simulation.hpp"
#include "engine/time_step_estimate.hpp"
#include "io/toml_reader.hpp"

namespace grainlab {

struct OutputSettings {
  std::uint64_t every = 1000;  // steps between outputs
  bool particles = true;       // per-particle state CSV
  bool contacts = true;        // per-contact state CSV
};

struct Scene {
  std::string file;
  Simulation simulation;
  std::uint64_t steps = 0;  // steps to run
  OutputSettings output;
  TimeStepEstimate time_step_estimate;
  bool allow_supercritical_time_step = false;
};

// Reads, validates and initialises a scene; throws ConfigError naming file, line, key and reason.
Scene load_scene(const std::string& file);

// Pieces shared with the lab protocols (the material reader is io/material_reader.hpp).
void read_simulation_settings(TableReader& t, Settings& s);

// The time step line of a scene: its step and the critical estimates (Rayleigh, stiffness,
// linear), as `grainlab check` and `grainlab run` print it.
std::string scene_time_step_text(const Scene& scene);

}  // namespace grainlab
