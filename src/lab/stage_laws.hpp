#pragma once
// Stage laws: what each stage type asks of an axisymmetric boundary (an axial direction and
// a lateral one, as in the triaxial cell) at a moment of the stage, given the boundary
// stresses measured now. Plain functions over plain data: tested without a specimen.
// The paper's protocol and its CSD path are in docs/physics.md §4.3.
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

// Targets for the next step at `stage_time` s into the stage.
AxisymmetricDrive stage_drive(const StageSpec& stage, const StageReferences& references, double axial_stress,
                              double lateral_stress, double stage_time);

// True when the law has nothing left to ask (the CSD ramp has brought the confining target to
// zero): the stage must stop.
bool stage_law_exhausted(const StageSpec& stage, const StageReferences& references, double stage_time);

}  // namespace grainlab
