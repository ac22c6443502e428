// The triaxial lab in Python (docs/python.md §Lab): protocols, TriaxialTest with run(),
// run_stage() and measure(), a Python callback every N steps of a stage, resume().
//
// Ctrl-C during a lab run: for its duration grainlab's own SIGINT/SIGTERM handler is installed
// (as the CLI does), so the stage runner writes its checkpoint and throws Interrupted, which the
// module turns into KeyboardInterrupt (grainlab_module.cpp); Python's handlers are restored after.
#include <Python.h>

#include <csignal>
#include <string>

#include "lab/protocol.hpp"
#include "io/figures.hpp"
#include "lab/run/input_check.hpp"
#include "lab/run/protocol_run.hpp"
#include "lab/triaxial/triaxial_wing.hpp"
#include "python/bindings.hpp"
#include "study/study_check.hpp"
#include "util/interrupt.hpp"

namespace grainlab::python {

namespace {

// grainlab's signal handlers for the scope of a lab call; a signal that arrived but stopped
// nothing (e.g. during the last summary) is raised again for Python once its handlers are back.
class LabSignalScope {
 public:
  LabSignalScope() {
    interrupt_signal().store(0);
    struct sigaction action {};
    action.sa_handler = [](int s) { interrupt_signal().store(s); };
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &old_int_);
    sigaction(SIGTERM, &action, &old_term_);
  }
  ~LabSignalScope() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
    if (const int s = interrupt_signal().exchange(0); s != 0 && std::uncaught_exceptions() == 0) std::raise(s);
  }
  LabSignalScope(const LabSignalScope&) = delete;
  LabSignalScope& operator=(const LabSignalScope&) = delete;

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

// A Python callable as the stage observer for the scope of a call; it is called with the GIL
// held, and its truth value stops the stage. The py::object stays here (never copied without
// the GIL); the std::function only holds a pointer to it.
class CallbackScope {
 public:
  CallbackScope(TriaxialTest& test, py::object callback, std::uint64_t every) : test_(test), callback_(std::move(callback)) {
    if (callback_.is_none()) return;
    if (!PyCallable_Check(callback_.ptr())) throw py::type_error("callback must be callable (step) -> bool");
    if (every == 0) throw py::value_error("every must be > 0 steps");
    const py::object* fn = &callback_;
    test_.set_stage_observer(
        [fn](std::uint64_t step) {
          py::gil_scoped_acquire gil;
          const py::object result = (*fn)(step);
          const int truth = PyObject_IsTrue(result.ptr());
          if (truth < 0) throw py::error_already_set();
          return truth == 1;
        },
        every);
  }
  ~CallbackScope() {
    if (!callback_.is_none()) test_.set_stage_observer({}, 1000);
  }
  CallbackScope(const CallbackScope&) = delete;
  CallbackScope& operator=(const CallbackScope&) = delete;

 private:
  TriaxialTest& test_;
  py::object callback_;
};

py::array_t<double> matrix3(const Eigen::Matrix3d& s) {
  py::array_t<double> a({3, 3});
  auto out = a.mutable_unchecked<2>();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = s(r, c);
  return a;
}

// The triaxial measures (SI: Pa, m, m^3, J) and the strains since the first stage's start.
py::dict measures(const TriaxialTest& test) {
  const TriaxialWing& wing = test.wing_as<TriaxialWing>("measure");
  const TriaxialMeasures m = wing.measure();
  const LabState& lab = wing.lab;
  py::dict d;
  auto invariants = [&](const char* suffix, const StressInvariants& i) {
    d[py::str(std::string("p_") + suffix)] = i.mean;
    d[py::str(std::string("q_") + suffix)] = i.deviator;
    d[py::str(std::string("eta_") + suffix)] = i.mean != 0 ? i.deviator / i.mean : 0.0;
    d[py::str(std::string("sigma_axial_") + suffix)] = i.axial;
    d[py::str(std::string("sigma_radial_") + suffix)] = i.radial;
  };
  invariants("walls", m.walls);
  invariants("contacts", m.contacts);
  invariants("all_contacts", m.all_contacts);
  invariants("interior", m.interior);
  d["stress_contacts"] = matrix3(m.stress_contacts);
  d["stress_all_contacts"] = matrix3(m.stress_all_contacts);
  d["stress_interior"] = matrix3(m.stress_interior);
  d["axial_stress_top"] = m.axial_stress_top;
  d["axial_stress_bottom"] = m.axial_stress_bottom;
  d["height"] = m.height;
  d["radius"] = m.radius;
  d["volume"] = m.volume;
  d["solid_volume"] = m.solid_volume;
  d["void_ratio"] = m.void_ratio_chamber;
  d["void_ratio_interior"] = m.void_ratio_interior;
  d["unbalanced_force_ratio"] = m.unbalanced_force_ratio;
  d["kinetic_energy"] = m.kinetic_energy;
  d["particle_contacts"] = m.particle_contacts;
  d["wall_contacts"] = m.wall_contacts;
  d["coordination"] = m.coordination;
  if (lab.reference_height > 0 && lab.reference_radius > 0) {
    d["axial_strain"] = 1.0 - m.height / lab.reference_height;  // compression +
    d["radial_strain"] = 1.0 - m.radius / lab.reference_radius;
    d["volumetric_strain"] =
        1.0 - (m.height * m.radius * m.radius) / (lab.reference_height * lab.reference_radius * lab.reference_radius);
  }
  return d;
}

py::object state_point(const StatePoint& s) {
  if (!s.found) return py::none();
  py::dict d;
  d["time"] = s.time, d["step"] = s.step, d["p"] = s.p, d["q"] = s.q, d["eta"] = s.eta;
  d["void_ratio"] = s.void_ratio, d["coordination"] = s.coordination, d["axial_strain"] = s.axial_strain;
  return d;
}

py::dict stage_result(const StageResult& r) {
  py::dict d;
  d["name"] = r.name, d["type"] = r.type, d["stop_reason"] = r.stop_reason, d["steps"] = r.steps;
  d["wall_seconds"] = r.wall_seconds, d["simulated_seconds"] = r.simulated_seconds, d["held_q"] = r.held_q;
  d["start"] = state_point(r.start);
  d["first_negative"] = state_point(r.first_negative);
  d["sustained"] = state_point(r.sustained);
  d["instability"] = json_to_python(r.instability);  // the onset report of summary.json (lab/instability.hpp)
  d["cycles"] = json_to_python(nlohmann::json(r.cycles));  // cyclic stages: the rows of cycles.csv
  d["end"] = json_to_python(r.end);
  return d;
}

// A protocol given as a ProtocolSpec, a path or a dict (grainlab.protocol_from_dict).
ProtocolSpec protocol_of(const py::object& protocol) {
  if (py::isinstance<ProtocolSpec>(protocol)) return protocol.cast<ProtocolSpec>();
  if (py::isinstance<py::dict>(protocol))
    return py::module_::import("grainlab").attr("protocol_from_dict")(protocol).cast<ProtocolSpec>();
  return load_protocol(py::str(py::module_::import("os").attr("fspath")(protocol)));
}

// A stage given as a StageSpec, an index into the protocol's stages or a dict.
StageSpec stage_of(const TriaxialTest& test, const py::object& stage) {
  if (py::isinstance<StageSpec>(stage)) return stage.cast<StageSpec>();
  if (py::isinstance<py::int_>(stage)) {
    const auto k = stage.cast<std::size_t>();
    if (k >= test.protocol().stages.size())
      throw py::index_error("stage " + std::to_string(k) + " out of range: the protocol has " +
                            std::to_string(test.protocol().stages.size()) + " stages");
    return test.protocol().stages[k];
  }
  return py::module_::import("grainlab").attr("stage_from_dict")(stage).cast<StageSpec>();
}

}  // namespace

void bind_lab(py::module_& m) {
  py::class_<StageSpec>(m, "StageSpec", "One stage of a protocol (read-only; docs/protocol-reference.md)")
      .def_readonly("name", &StageSpec::name)
      .def_property_readonly("type", [](const StageSpec& s) { return stage_type_name(s.type); })
      .def_readonly("save_state", &StageSpec::save_state)
      .def_readonly("axial_strain_rate", &StageSpec::axial_strain_rate, "1/s")
      .def_readonly("held_q", &StageSpec::held_q, "Pa (CSD), None = q at the stage start")
      .def("__repr__", [](const StageSpec& s) { return "StageSpec('" + s.name + "', " + stage_type_name(s.type) + ")"; });

  py::class_<ProtocolSpec>(m, "ProtocolSpec", "A validated triaxial protocol (load_protocol, protocol_from_dict)")
      .def_readonly("file", &ProtocolSpec::file)
      .def_readonly("stages", &ProtocolSpec::stages)
      .def_readonly("start_state", &ProtocolSpec::start_state)
      .def_property_readonly("has_specimen", [](const ProtocolSpec& p) { return p.specimen.has_value(); })
      .def_property_readonly("output_every", [](const ProtocolSpec& p) { return p.run.output_every; })
      .def_property(
          "threads", [](const ProtocolSpec& p) { return p.run.threads; },
          [](ProtocolSpec& p, int t) {
            if (t < 0) throw py::value_error("threads must be >= 0");
            p.run.threads = t;
          });

  m.def(
      "plot",
      [](const std::vector<std::string>& runs, const std::string& output) {
        py::gil_scoped_release release;
        return plot_runs(runs, output);
      },
      py::arg("runs"), py::arg("output") = "",
      "The figures of run directories, as `grainlab plot RUNS -o OUTPUT` draws them; returns the script's exit code");
  m.def("check", &check_any_input, py::arg("path"),
        "What `grainlab check PATH` says of an input (str); raises ConfigError where `grainlab run` would refuse it");
  m.def("load_protocol", &load_protocol, py::arg("path"),
        "Reads and validates a protocol file; raises ConfigError naming file, line, key and reason");

  py::class_<TriaxialTest>(m, "TriaxialTest", "A triaxial protocol run into one output directory")
      .def(py::init([](const py::object& protocol, const py::object& output_dir, bool quiet) {
             auto test = std::make_unique<TriaxialTest>(protocol_of(protocol),
                                                        py::str(py::module_::import("os").attr("fspath")(output_dir)));
             test->quiet = quiet;
             return test;
           }),
           py::arg("protocol"), py::arg("output_dir"), py::arg("quiet") = false)
      .def_readwrite("quiet", &TriaxialTest::quiet)
      .def_property_readonly("output_dir", &TriaxialTest::output_directory)
      .def_property_readonly("protocol", &TriaxialTest::protocol)
      .def(
          "run",
          [](TriaxialTest& test, py::object callback, std::uint64_t every) {
            refuse_with_live_views(&test.sim(), "TriaxialTest.run");  // preparing or loading moves the arrays
            CallbackScope observer(test, std::move(callback), every);
            LabSignalScope signals;
            py::gil_scoped_release release;
            return test.run();
          },
          py::arg("callback") = py::none(), py::arg("every") = 1000,
          "Prepares or loads the specimen and runs every stage; callback(step) every `every` steps of a stage, "
          "True stops that stage. Returns 0")
      .def(
          "run_stage",
          [](TriaxialTest& test, const py::object& stage, std::size_t index, py::object callback, std::uint64_t every) {
            if (index == 0) throw py::value_error("index must be >= 1 (0 is specimen preparation)");
            const StageSpec spec = stage_of(test, stage);
            CallbackScope observer(test, std::move(callback), every);
            LabSignalScope signals;
            StageResult result;
            {
              py::gil_scoped_release release;
              result = test.run_stage(spec, index);
            }
            return stage_result(result);
          },
          py::arg("stage"), py::arg("index") = 1, py::arg("callback") = py::none(), py::arg("every") = 1000,
          "Runs one stage (StageSpec, index into protocol.stages, or dict) on the model as it is, without series "
          "rows or checkpoints; returns the stage result")
      .def("load_start_state",
           [](TriaxialTest& test, const std::string& path) {
             refuse_with_live_views(&test.sim(), "TriaxialTest.load_start_state");
             test.load_start_state(path);
           },
           py::arg("path"),
           "Loads a saved state (e.g. consolidated.state) into the model and the cell")
      .def("measure", &measures, "The triaxial measures now: dict, SI units (Pa, m, m^3, J)")
      .def_property_readonly("sim", &TriaxialTest::sim, py::return_value_policy::reference_internal,
                             "The model (a Simulation that keeps this test alive)")
      .def_property_readonly("stage_results", [](const TriaxialTest& test) {
        py::list l;
        for (const StageResult& r : test.stage_results()) l.append(stage_result(r));
        return l;
      });

  m.def(
      "resume",
      [](const std::string& run_dir, bool quiet) {
        LabSignalScope signals;
        py::gil_scoped_release release;
        return TriaxialTest::resume(run_dir, quiet);
      },
      py::arg("run_dir"), py::arg("quiet") = false,
      "Continues an interrupted protocol run from its newest valid checkpoint; returns 0");
}

}  // namespace grainlab::python
