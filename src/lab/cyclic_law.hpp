#pragma once
// The cyclic stage's law (docs/physics.md §4.5): the specimen is loaded at a constant axial
// strain rate whose sign is reversed when q reaches q_max or q_min (stress-controlled) or when
// the stage axial strain reaches +-amplitude (strain-controlled), the lateral boundary held at
// the confining stress (drained) or at constant volume (undrained). Loading by strain-rate
// reversal, rather than by a servo on a sinusoidal q(t), is what DEM studies of cyclic
// liquefaction do (e.g. Sitharam & Vinod 2009, YADE's cyclic triaxial scripts): the loading stays
// quasi-static, and a specimen that can no longer carry q_max strains on until a liquefaction
// criterion stops it, instead of the servo running away.
//
// A cycle starts at the stage start and ends when, after an upper and a lower reversal, the
// controlled quantity (q, or the axial strain) is back at the centre of its range on the way up.
// Each cycle gives one record: extremes, the loop's area, p' at its end; from them the excess
// pore pressure ratio, the secant modulus and the damping ratio (ASTM D3999; Kokusho 1980).
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lab/boundary_reading.hpp"
#include "lab/stage.hpp"

namespace grainlab {

// One cycle (or the part of one at which the stage stopped).
struct CycleRecord {
  std::uint64_t cycle = 0;        // 1, 2, ...
  bool complete = true;           // false: the stage stopped inside this cycle
  std::uint64_t start_step = 0, end_step = 0;
  double end_time = 0.0;          // s
  double q_max = 0.0, q_min = 0.0;              // Pa, reached in the cycle
  double strain_max = 0.0, strain_min = 0.0;    // stage axial strain reached in the cycle
  double loop_area = 0.0;         // Pa: the integral of q d(eps_a) over the cycle (energy per volume)
  double mean_stress_end = 0.0;   // Pa, p' at the end
  double volumetric_strain_end = 0.0;  // stage eps_v at the end (compression +)

  double double_amplitude_strain() const { return strain_max - strain_min; }
  // E_sec = (q_max - q_min) / (eps_max - eps_min), Pa (ASTM D3999 "equivalent Young's modulus").
  double secant_modulus() const;
  // D = A_loop / (4 pi W) with W = 1/2 q_sa eps_sa, q_sa and eps_sa the single amplitudes
  // (ASTM D3999; Kokusho 1980): D = |A_loop| / (pi/2 (q_max - q_min)(eps_max - eps_min)).
  double damping_ratio() const;
};

// The law's state: saved in checkpoints with the stage (lab/checkpoint.cpp).
struct CycleState {
  int direction = 1;                   // +1 axial compression (loading), -1 unloading
  std::uint64_t reversals = 0;         // in the stage
  std::uint64_t reversals_at_cycle_start = 0;
  bool started = false;                // a first reading was taken
  BoundaryReading last;                // the previous step's reading
  CycleRecord current;                 // the cycle in progress (extremes and area so far)
  std::vector<CycleRecord> done;       // the stage's completed cycles
};

// Reads the boundary before a step: integrates the loop, reverses the loading at the limits and
// closes a cycle back at the centre. Then the axial strain rate for that step is
// direction * stage.axial_strain_rate.
void advance_cycle(const StageSpec& stage, CycleState& cycle, const BoundaryReading& now);

// The stop of a cyclic stage decided by its cycles, or "": the number of cycles done, or
// liquefaction by the double amplitude of axial strain reached in the cycle in progress.
std::string cyclic_stop_reason(const StageSpec& stage, const CycleState& cycle);

// The cycle in progress as a record (complete = false), for the stage's end.
CycleRecord partial_cycle(const CycleState& cycle);

// The per-cycle table (the stage summaries' "cycles" and cycles.csv), each column declared once
// (lab/cyclic_law.cpp). `reference_mean_stress`: p' at the stage start, p'0 of
// r_u = 1 - p'/p'0 (an excess pore pressure ratio in undrained stages only; NaN when drained).
nlohmann::json cycle_json(const std::string& stage, const CycleRecord& r, double reference_mean_stress,
                          bool undrained);
// cycles.csv: the header and one line per row of cycle_json.
std::string cycle_table_csv(const std::vector<nlohmann::json>& rows);

}  // namespace grainlab
