#pragma once
// Stage laws: what each stage type asks of an axisymmetric boundary (an axial direction and
// a lateral one, as in the triaxial cell) at a moment of the stage, given the boundary
// measured now (lab/boundary_reading.hpp). Plain functions over plain data: tested without a specimen.
// The paper's protocol and its CSD path are in docs/physics.md §4.3.
#include <string>

#include "lab/boundary_reading.hpp"
#include "lab/cyclic_law.hpp"
#include "lab/stage.hpp"

namespace grainlab {

enum class DriveMode { stress, strain_rate, constant_volume };

struct DirectionDrive {
  DriveMode mode = DriveMode::stress;
  double target_stress = 0.0;  // Pa, compression positive (stress mode)
  double strain_rate = 0.0;    // 1/s, compression positive (strain-rate mode)
};

struct AxisymmetricDrive {
  DirectionDrive axial, lateral;
};

// What a stage takes from the state at its start (or from its keys) and keeps.
struct StageReferences {
  double mean_stress = 0.0;        // Pa, p' at the start (CSD ramp origin)
  double confining_stress = 0.0;   // Pa, drained sigma_3
  double held_q = 0.0;             // Pa, CSD
  double mean_target = 0.0;        // Pa, isotropic and constant-p' target
};

// The references of a stage that starts with boundary stresses (axial, lateral), Pa.
StageReferences stage_references(const StageSpec& stage, double axial_stress, double lateral_stress);

// Targets for the next step, from the boundary now (`now`). The law's own state, `cycle`, is
// advanced by the cyclic stage (lab/cyclic_law.hpp) and untouched by every other.
AxisymmetricDrive stage_drive(const StageSpec& stage, const StageReferences& references, CycleState& cycle,
                              const BoundaryReading& now);

// The stop the law itself decides, or "": the CSD ramp has brought the confining target to zero;
// a cyclic stage has done its cycles or liquefied (cyclic_stop_reason).
std::string stage_law_stop(const StageSpec& stage, const StageReferences& references, const CycleState& cycle,
                           double stage_time);

}  // namespace grainlab
