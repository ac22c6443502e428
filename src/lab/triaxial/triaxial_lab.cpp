#include "lab/triaxial/triaxial_lab.hpp"

#include <filesystem>
#include <fmt/format.h>

#include "lab/triaxial/preparation.hpp"

namespace grainlab {

TriaxialTest::TriaxialTest(ProtocolSpec spec, std::string output_directory)
    : spec_(std::make_unique<ProtocolSpec>(std::move(spec))),
      dir_(std::move(output_directory)),
      wing_(std::make_unique<TriaxialWing>(*spec_)),
      runner_(std::make_unique<StageRunner>(*wing_, spec_->run, dir_, spec_->file)) {}

TriaxialTest::~TriaxialTest() = default;
TriaxialTest::TriaxialTest(TriaxialTest&&) noexcept = default;

void TriaxialTest::load_start_state(const std::string& path) {
  runner_->load_model_state(path);
  wing_->sim.settings.threads = spec_->run.threads;
}

int TriaxialTest::run() {
  const auto start = Clock::now();
  runner_->quiet = quiet;
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create output directory {}: {}", dir_, ec.message()));
  // The protocol travels with its outputs: `grainlab resume` reads it from there.
  if (std::filesystem::absolute(spec_->file) != std::filesystem::absolute(dir_ + "/protocol.toml"))
    std::filesystem::copy_file(spec_->file, dir_ + "/protocol.toml", std::filesystem::copy_options::overwrite_existing, ec);
  if (spec_->specimen) {
    SpecimenPreparation preparation(*spec_, *wing_, *runner_, quiet);
    try {
      runner_->set_preparation_report(preparation.run());
    } catch (...) {
      trials_ = preparation.trials;  // what the search tried before it gave up
      throw;
    }
    trials_ = preparation.trials;
    runner_->save_model_state(dir_ + "/consolidated.state");
  } else {
    load_start_state(spec_->start_state);
    runner_->set_start_state(spec_->start_state);
  }
  runner_->write_manifest(std::chrono::duration<double>(Clock::now() - start).count());  // rewritten at the end
  runner_->start_recording();
  return runner_->run_stages(spec_->stages, spec_->stage_control(), 0, nullptr, start);
}

int TriaxialTest::resume(const std::string& directory, bool quiet) {
  const auto start = Clock::now();
  const std::string protocol = directory + "/protocol.toml";
  if (!std::filesystem::exists(protocol))
    throw std::runtime_error(fmt::format("{}: no protocol.toml — not a grainlab protocol run directory", directory));
  TriaxialTest test(load_protocol(protocol), directory);
  test.quiet = quiet;
  StageRunner& runner = *test.runner_;
  runner.quiet = quiet;
  if (!test.spec_->specimen) runner.set_start_state(test.spec_->start_state);
  std::optional<StageState> runtime;
  const std::size_t next_stage = runner.resume_from_checkpoint(runtime);
  test.wing_->sim.settings.threads = test.spec_->run.threads;
  return runner.run_stages(test.spec_->stages, test.spec_->stage_control(), next_stage, runtime ? &*runtime : nullptr,
                           start);
}

}  // namespace grainlab
