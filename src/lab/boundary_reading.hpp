#pragma once
// The boundary of a specimen at one step, as the stage laws read it: what either wing measures
// cheaply every step (wall records or the cell's stress), before the step is taken.
#include <cstdint>

namespace grainlab {

struct BoundaryReading {
  double axial_stress = 0.0, lateral_stress = 0.0;  // Pa, compression positive
  double stage_axial_strain = 0.0;                  // since the stage start, compression positive
  double stage_volumetric_strain = 0.0;             // since the stage start, compression positive
  double stage_time = 0.0;                          // s since the stage start
  double time = 0.0;                                // s, the model's
  std::uint64_t step = 0;                           // the model's

  double mean_stress() const { return (axial_stress + 2 * lateral_stress) / 3; }  // p'
  double deviator_stress() const { return axial_stress - lateral_stress; }        // q
};

}  // namespace grainlab
