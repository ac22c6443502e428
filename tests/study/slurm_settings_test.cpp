// The study file's [slurm] table and Slurm's time-limit forms: what `grainlab study --slurm`
// accepts, and what it refuses before writing or submitting anything.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "study/slurm_settings.hpp"
#include "support/files.hpp"

namespace {

int shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST(SlurmSettings, ReadsEveryTimeLimitFormOfSbatch) {
  // sbatch(1) --time: minutes, minutes:seconds, hours:minutes:seconds, days-hours,
  // days-hours:minutes, days-hours:minutes:seconds.
  EXPECT_DOUBLE_EQ(*grainlab::slurm_time_limit_minutes("90"), 90.0);
  EXPECT_DOUBLE_EQ(*grainlab::slurm_time_limit_minutes("5:30"), 5.5);
  EXPECT_DOUBLE_EQ(*grainlab::slurm_time_limit_minutes("4:00:00"), 240.0);
  EXPECT_DOUBLE_EQ(*grainlab::slurm_time_limit_minutes("2-12"), 2 * 1440.0 + 12 * 60.0);
  EXPECT_DOUBLE_EQ(*grainlab::slurm_time_limit_minutes("1-02:30"), 1440.0 + 150.0);
  EXPECT_DOUBLE_EQ(*grainlab::slurm_time_limit_minutes("1-00:00:30"), 1440.5);
  for (const char* bad : {"", "abc", "1h", "1:2:3:4", "-5", "1-", "1--2", "1:", "10 "})
    EXPECT_FALSE(grainlab::slurm_time_limit_minutes(bad).has_value()) << bad;
}

TEST(SlurmSettings, BadSlurmInputIsRefusedBeforeAnythingIsWritten) {
  const std::string dir = grainlab::test::temp_folder("grainlab-slurm-settings");
  const std::string study = std::string(R"(
[protocol.specimen]
particles = 400
allow_small_diameter_ratio = true
p0_kPa = 200.0
[[specimens]]
name = "a"
[[tests]]
name = "t"
specimen = "a"
[[stages]]
name = "drained"
type = "drained"
axial_strain_rate = 5.0
stop = { axial_strain = 0.01 }
)");
  struct Case { std::string slurm, options, message; };
  const Case cases[] = {
      {"[slurm]\ntime_limit = \"4 hours\"\n", "", "key 'slurm.time_limit'"},
      {"[slurm]\ncpus_per_job = 0\n", "", "key 'slurm.cpus_per_job'"},
      {"[slurm]\nsbatch_lines = [\"mem=8G\"]\n", "", "key 'slurm.sbatch_lines'"},
      {"[slurm]\nqueue = \"long\"\n", "", "slurm.queue"},
      {"[slurm]\ntime_limit = \"5\"\n", "--signal-seconds 300", "must be shorter than the time limit"},
      {"", "--time-limit 2h", "not in Slurm's format"},
  };
  for (const Case& c : cases) {
    const std::string file = dir + "/study.toml", out = dir + "/study-dir", log = dir + "/log.txt";
    std::filesystem::remove_all(out);
    std::ofstream(file) << c.slurm << study;
    EXPECT_EQ(shell(std::string(GRAINLAB_BINARY) + " study " + file + " -o " + out + " --slurm " + c.options + " > " +
                    log + " 2>&1"),
              2)
        << c.slurm << c.options;
    const std::string text = grainlab::test::read_file(log);
    EXPECT_NE(text.find(c.message), std::string::npos) << text;
    EXPECT_FALSE(std::filesystem::exists(out)) << "nothing is written for refused input: " << c.slurm;
  }
}
