#pragma once
// What a model may hold, checked in one place for every way a model is made: a scene file, a
// state file (whose checksum proves only that its bytes are the ones written), and the Python
// API's setters. Each returns "" when the values are allowed, else the first one that is not,
// by its key and in the TOML readers' words ("local_damping must be in [0, 1) (got 5)").
#include <string>

#include "engine/simulation.hpp"

namespace grainlab {

// One setting by its key (time_step, local_damping, skin, min_skin).
std::string setting_problem(const std::string& key, double value);

// The settings: the numbers above, gravity finite, a known contact law and wall convention, a
// periodic cell with hi > lo and a finite velocity gradient.
std::string settings_problem(const Settings& settings);

// A material under `law` (the ranges of io/material_reader.cpp).
std::string material_problem(const Material& material, ContactLaw law);

// The whole model: settings, materials, every particle (finite position and velocities, radius,
// mass and inertia > 0, a material that exists) and every wall (a known type, its material, a
// unit normal, a cylinder's radius and range).
std::string model_problem(const Simulation& sim);

}  // namespace grainlab
