// The cyclic stage's law (lab/cyclic_law.hpp) on synthetic boundaries, without a specimen:
//   - an elliptic loop q = q_a sin(theta + phi), eps = eps_a sin(theta) has the area
//     pi q_a eps_a sin(phi), hence the damping ratio D = sin(phi)/2 and the secant modulus q_a/eps_a
//     (ASTM D3999's definitions on an exact ellipse); 20,000 readings per cycle: the trapezoidal
//     rule's relative error is ~(2 pi / 20,000)^2 / 12 ~ 1e-8, so the tolerance is 1e-6;
//   - a linear elastic line (phi = 0) encloses nothing: D below 1e-9 on every closed cycle;
//   - a linear elastic specimen that follows the law's own strain rate: reversals within one
//     step's increment of q_max and q_min, N cycles counted, the stop after N; a soft one stops
//     by the double amplitude of axial strain in the cycle it reached it;
//   - the reader: a cyclic stage's keys, and the refusals of keys it cannot use.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "io/toml_reader.hpp"
#include "lab/protocol.hpp"
#include "lab/stage_laws.hpp"
#include "support/files.hpp"

using namespace grainlab;

namespace {

StageSpec cyclic_stage(CyclicControl control, double upper, double lower) {
  StageSpec s;
  s.name = "cycles";
  s.type = StageType::cyclic;
  s.axial_strain_rate = 1.0;  // 1/s
  s.cyclic.control = control;
  s.cyclic.drainage = Drainage::undrained;
  if (control == CyclicControl::stress) s.cyclic.q_max = upper, s.cyclic.q_min = lower;
  else s.cyclic.axial_strain_amplitude = upper;
  return s;
}

BoundaryReading reading(double q, double strain, std::uint64_t step) {
  BoundaryReading r;
  r.lateral_stress = 100e3;
  r.axial_stress = r.lateral_stress + q;
  r.stage_axial_strain = strain;
  r.step = step;
  return r;
}

// Drives a linear elastic specimen q = E eps with the law's own strain rate for `steps` steps of
// dt; returns the law's state.
CycleState drive_elastic(const StageSpec& s, double modulus, double dt, std::uint64_t steps, std::string* stop = nullptr) {
  CycleState c;
  double strain = 0.0;
  const StageReferences refs;
  for (std::uint64_t k = 0; k < steps; ++k) {
    const AxisymmetricDrive d = stage_drive(s, refs, c, reading(modulus * strain, strain, k));
    EXPECT_EQ(d.axial.mode, DriveMode::strain_rate);
    EXPECT_EQ(d.lateral.mode, DriveMode::constant_volume);
    if (stop) {
      *stop = stage_law_stop(s, refs, c, 0.0);
      if (!stop->empty()) return c;
    }
    strain += d.axial.strain_rate * dt;
  }
  return c;
}

}  // namespace

TEST(CyclicLaw, AnEllipticLoopHasTheDampingRatioOfItsPhaseLag) {
  const double q_a = 50e3, eps_a = 1e-3;  // Pa, strain
  for (const double phi : {0.0, 0.1, 0.3, 0.6}) {
    // The law reverses at 0.999 eps_a: just inside the ellipse's extremes, so both are reached.
    const StageSpec s = cyclic_stage(CyclicControl::strain, 0.999 * eps_a, 0.0);
    CycleState c;
    const int per_cycle = 20000;
    for (int k = 0; k <= 3 * per_cycle + 10; ++k) {
      const double theta = 2 * M_PI * k / per_cycle;
      advance_cycle(s, c, reading(q_a * std::sin(theta + phi), eps_a * std::sin(theta), k));
    }
    ASSERT_EQ(c.done.size(), 3u) << "phi = " << phi;
    for (const CycleRecord& r : c.done) {
      const double expected_damping = 0.5 * std::sin(phi);
      std::printf("  phi = %.2f, cycle %llu: D = %.9f (expected %.9f), E_sec = %.6f MPa (expected %.6f)\n", phi,
                  static_cast<unsigned long long>(r.cycle), r.damping_ratio(), expected_damping,
                  r.secant_modulus() / 1e6, q_a / eps_a / 1e6);
      // The first cycle starts at theta = 0 and closes at the first reading with eps >= 0 after
      // 2 pi: sin(2 pi) rounds below zero, so it holds one reading step more, whose area is
      // ~(2 pi / 20,000) / pi = 1e-4 of the loop's. The later cycles start and end one reading
      // late alike.
      const double tolerance = r.cycle == 1 ? 2e-4 : 1e-6;
      if (phi == 0.0) {
        // The extra reading's area on the line: ~(2 pi / 20,000)^2 of the loop's scale.
        EXPECT_LT(r.damping_ratio(), r.cycle == 1 ? 1e-7 : 1e-9);
      } else {
        EXPECT_NEAR(r.damping_ratio() / expected_damping, 1.0, tolerance);
      }
      EXPECT_NEAR(r.secant_modulus() / (q_a / eps_a), 1.0, 1e-6);
      EXPECT_NEAR(r.double_amplitude_strain(), 2 * eps_a, 1e-6 * eps_a);
      EXPECT_TRUE(r.complete);
    }
    EXPECT_EQ(c.done[1].start_step, c.done[0].end_step);
  }
}

TEST(CyclicLaw, StressControlReversesAtTheLimitsAndCountsTheCycles) {
  const double modulus = 100e6, dt = 1e-7, q_max = 40e3, q_min = -30e3;  // Pa, s, Pa, Pa
  StageSpec s = cyclic_stage(CyclicControl::stress, q_max, q_min);
  s.stop.cycles = 4;
  std::string stop;
  const CycleState c = drive_elastic(s, modulus, dt, 100000000, &stop);
  EXPECT_EQ(stop, "4 cycles done");
  ASSERT_EQ(c.done.size(), 4u);
  const double step_of_q = modulus * s.axial_strain_rate * dt;  // q changes by this per step
  for (const CycleRecord& r : c.done) {
    EXPECT_GE(r.q_max, q_max);
    EXPECT_LT(r.q_max, q_max + step_of_q * 1.000001);
    EXPECT_LE(r.q_min, q_min);
    EXPECT_GT(r.q_min, q_min - step_of_q * 1.000001);
    // An elastic line encloses nothing once a cycle runs from the centre back to it; the first
    // runs from q = 0 to the centre q = 5 kPa, an open path whose area is that of q^2 / 2E.
    if (r.cycle > 1) {
      EXPECT_LT(r.damping_ratio(), 1e-9);
    }
  }
  const double first_area = (5e3 * 5e3) / (2 * modulus);  // Pa
  EXPECT_NEAR(c.done[0].loop_area / first_area, 1.0, 0.01);  // the centre is crossed within a step of q
  EXPECT_EQ(c.reversals, 8u);
  EXPECT_EQ(c.direction, 1);
}

TEST(CyclicLaw, ASoftSpecimenStopsByTheDoubleAmplitudeInTheCycleThatReachedIt) {
  // q_max / E = 3 %: from +3 % down the double amplitude passes 5 % in the first cycle.
  StageSpec s = cyclic_stage(CyclicControl::stress, 30e3, -30e3);
  s.stop.double_amplitude_strain = 0.05;
  s.stop.cycles = 10;
  std::string stop;
  const CycleState c = drive_elastic(s, 1e6, 1e-5, 100000000, &stop);
  EXPECT_EQ(stop, "liquefaction: double-amplitude axial strain 5.00 % in cycle 1");
  EXPECT_TRUE(c.done.empty());
  const CycleRecord partial = partial_cycle(c);
  EXPECT_FALSE(partial.complete);
  EXPECT_EQ(partial.cycle, 1u);
  EXPECT_NEAR(partial.double_amplitude_strain(), 0.05, 1e-5);  // one step's strain is 1e-5
}

TEST(CyclicLaw, TheCycleTableWritesEveryColumnOnceAndNullsForDrainedPorePressure) {
  CycleRecord r;
  r.cycle = 2, r.start_step = 100, r.end_step = 200, r.q_max = 30e3, r.q_min = -30e3;
  r.strain_max = 1e-3, r.strain_min = -1e-3, r.mean_stress_end = 150e3, r.loop_area = 10.0;
  const nlohmann::json undrained = cycle_json("c", r, 200e3, true), drained = cycle_json("c", r, 200e3, false);
  EXPECT_DOUBLE_EQ(undrained.at("pore_pressure_ratio").get<double>(), 0.25);  // 1 - 150/200
  EXPECT_TRUE(drained.at("pore_pressure_ratio").is_null());
  const std::string csv = cycle_table_csv({undrained, drained});
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "stage,cycle,complete,start_step,end_step,end_time_s,q_max_kPa,q_min_kPa,axial_strain_max,"
            "axial_strain_min,axial_strain_amplitude,axial_strain_double_amplitude,p_end_kPa,pore_pressure_ratio,"
            "volumetric_strain_end,secant_modulus_MPa,damping_ratio,loop_area_kJ_m3");
  EXPECT_NE(csv.find("\nc,2,1,100,200,0,30,-30,0.001,-0.001,0.001,0.002,150,0.25,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",150,nan,"), std::string::npos) << csv;
}

namespace {
std::string protocol_with(const std::string& stage) {
  return "[start]\nstate = \"x.state\"\nboundary = \"periodic\"\n[[stages]]\nname = \"c\"\ntype = \"cyclic\"\n" + stage;
}
std::string refusal(const std::string& stage) {
  const std::string dir = grainlab::test::temp_folder("grainlab-cyclic-reader");
  const std::string file = grainlab::test::write_file(dir, "p.toml", protocol_with(stage));
  try {
    load_protocol(file);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(CyclicLaw, TheReaderTakesItsKeysAndRefusesWhatACyclicStageCannotUse) {
  const std::string dir = grainlab::test::temp_folder("grainlab-cyclic-reader");
  const ProtocolSpec p = load_protocol(grainlab::test::write_file(dir, "ok.toml", protocol_with(R"(
control = "stress"
drainage = "undrained"
axial_strain_rate = 2.0
q_amplitude_kPa = 40.0
q_mean_kPa = 10.0
[stages.stop]
cycles = 30
p_below_fraction = 0.1
double_amplitude_axial_strain = 0.05
)")));
  const StageSpec& s = p.stages.at(0);
  EXPECT_EQ(s.type, StageType::cyclic);
  EXPECT_EQ(s.cyclic.q_max, 50e3);
  EXPECT_EQ(s.cyclic.q_min, -30e3);
  EXPECT_EQ(*s.stop.cycles, 30u);
  const std::string base = "control = \"stress\"\ndrainage = \"undrained\"\naxial_strain_rate = 2.0\n";
  struct Case { std::string text, words; };
  for (const Case& c : std::vector<Case>{
           {base + "q_amplitude_kPa = 40.0\nq_max_kPa = 50.0\n[stages.stop]\ncycles = 3\n", "not both"},
           {base + "q_max_kPa = 20.0\nq_min_kPa = 30.0\n[stages.stop]\ncycles = 3\n", "must be above q_min"},
           {base + "q_amplitude_kPa = 40.0\n[stages.stop]\ninstability = true\n", "changes sign at every load reversal"},
           {base + "q_amplitude_kPa = 40.0\n[stages.stop]\nq_kPa = 30.0\n", "q cycles between its limits"},
           {"control = \"strain\"\ndrainage = \"undrained\"\naxial_strain_rate = 2.0\naxial_strain_amplitude = 0.001\n"
            "[stages.stop]\ndouble_amplitude_axial_strain = 0.05\n", "imposes its double amplitude"},
           {"control = \"stress\"\ndrainage = \"drained\"\naxial_strain_rate = 2.0\nq_amplitude_kPa = 40.0\n"
            "[stages.stop]\np_below_fraction = 0.1\n", "liquefaction by p' is an undrained criterion"},
           {base + "q_amplitude_kPa = 40.0\n[stages.stop]\nmax_steps = 10\n[stages.extra]\n", "extra"},
       }) {
    const std::string why = refusal(c.text);
    std::printf("  refused: %s\n", why.c_str());
    EXPECT_NE(why.find(c.words), std::string::npos) << c.text << "\n -> " << why;
  }
  // A periodic cell has no walls: its [wall_material] is refused, not ignored.
  const std::string walls = refusal(base + "q_amplitude_kPa = 40.0\n[stages.stop]\ncycles = 3\n[wall_material]\n"
                                           "friction = 0.2\n");
  EXPECT_NE(walls.find("key 'wall_material': a periodic cell (boundary = \"periodic\") has no walls"),
            std::string::npos) << walls;
  // A key of cycles in a stage without them.
  const std::string dir2 = grainlab::test::temp_folder("grainlab-cyclic-reader");
  const std::string file = grainlab::test::write_file(
      dir2, "d.toml", "[start]\nstate = \"x.state\"\n[[stages]]\ntype = \"drained\"\naxial_strain_rate = 1.0\n"
                      "[stages.stop]\ncycles = 3\n");
  try {
    load_protocol(file);
    ADD_FAILURE() << "cycles accepted in a drained stage";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("only a cyclic stage has cycles"), std::string::npos) << e.what();
  }
}
