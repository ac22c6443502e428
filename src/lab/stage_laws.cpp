#include "lab/stage_laws.hpp"

#include <algorithm>

namespace grainlab {

const char* stage_type_name(StageType t) {
  switch (t) {
    case StageType::isotropic: return "isotropic";
    case StageType::drained: return "drained";
    case StageType::csd: return "csd";
    case StageType::undrained: return "undrained";
    case StageType::constant_p: return "constant_p";
    case StageType::cyclic: return "cyclic";
  }
  return "?";
}

StageReferences stage_references(const StageSpec& stage, double axial_stress, double lateral_stress) {
  StageReferences r;
  r.mean_stress = (axial_stress + 2 * lateral_stress) / 3;  // p' = (sigma_a + 2 sigma_r)/3
  r.confining_stress = stage.confining_stress.value_or(lateral_stress);
  r.held_q = stage.held_q.value_or(axial_stress - lateral_stress);  // q = sigma_a - sigma_r
  r.mean_target = stage.mean_stress.value_or(r.mean_stress);
  return r;
}

AxisymmetricDrive stage_drive(const StageSpec& stage, const StageReferences& ref, CycleState& cycle,
                              const BoundaryReading& now) {
  const double axial_stress = now.axial_stress, lateral_stress = now.lateral_stress, stage_time = now.stage_time;
  AxisymmetricDrive d;
  switch (stage.type) {
    case StageType::isotropic:
      d.axial = {DriveMode::stress, ref.mean_target, 0.0};
      d.lateral = {DriveMode::stress, ref.mean_target, 0.0};
      break;
    case StageType::drained:
      d.axial = {DriveMode::strain_rate, 0.0, stage.axial_strain_rate};
      d.lateral = {DriveMode::stress, ref.confining_stress, 0.0};
      break;
    case StageType::undrained:
      d.axial = {DriveMode::strain_rate, 0.0, stage.axial_strain_rate};
      d.lateral = {DriveMode::constant_volume, 0.0, 0.0};
      break;
    case StageType::constant_p:
      // sigma_r = (3 p' - sigma_a)/2 keeps p' at its target while the axial strain is imposed.
      d.axial = {DriveMode::strain_rate, 0.0, stage.axial_strain_rate};
      d.lateral = {DriveMode::stress, std::max(0.5 * (3 * ref.mean_target - axial_stress), 0.0), 0.0};
      break;
    case StageType::csd:
      if (stage.csd_mode == CsdMode::radial_strain) {
        // Lateral boundary moved outward at a set strain rate; the axial servo holds q
        // (sigma_a = sigma_r + q), so p' falls at constant q (docs/physics.md §4.3).
        d.lateral = {DriveMode::strain_rate, 0.0, -stage.radial_expansion_rate};
        d.axial = {DriveMode::stress, lateral_stress + ref.held_q, 0.0};
      } else {
        // p' ramped down at a set rate with both directions servoed at constant q:
        // sigma_r = p' - q/3, sigma_a = p' + 2q/3.
        const double p_target = ref.mean_stress - stage.mean_stress_rate * stage_time;
        d.lateral = {DriveMode::stress, std::max(p_target - ref.held_q / 3, 0.0), 0.0};
        d.axial = {DriveMode::stress, std::max(p_target + 2 * ref.held_q / 3, 0.0), 0.0};
      }
      break;
    case StageType::cyclic:
      // The axial strain rate, reversed at the cycle's limits (lab/cyclic_law.hpp); the lateral
      // boundary at the confining stress (drained) or at constant volume (undrained).
      advance_cycle(stage, cycle, now);
      d.axial = {DriveMode::strain_rate, 0.0, cycle.direction * stage.axial_strain_rate};
      d.lateral = stage.cyclic.drainage == Drainage::drained ? DirectionDrive{DriveMode::stress, ref.confining_stress, 0.0}
                                                             : DirectionDrive{DriveMode::constant_volume, 0.0, 0.0};
      break;
  }
  return d;
}

std::string stage_law_stop(const StageSpec& stage, const StageReferences& ref, const CycleState& cycle,
                           double stage_time) {
  if (stage.type == StageType::cyclic) return cyclic_stop_reason(stage, cycle);
  if (stage.type == StageType::csd && stage.csd_mode == CsdMode::mean_stress_ramp &&
      ref.mean_stress - stage.mean_stress_rate * stage_time - ref.held_q / 3 <= 0)
    return "confining stress target reached zero";
  return "";
}

}  // namespace grainlab
