// A run stopped by SIGINT or killed by SIGKILL at a random moment and resumed with
// `grainlab resume` writes exactly the series of the run that never stopped.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "io/run_directory.hpp"
#include "support/files.hpp"
#include "support/process.hpp"
#include "support/tiny_specimen.hpp"

namespace {

std::string dir() { return grainlab::test::temp_folder("grainlab-resume-tests"); }
std::string read(const std::string& path) { return grainlab::test::read_file(path); }

int shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

const std::string kBinary = GRAINLAB_BINARY;

}  // namespace

TEST(Resume, AfterSigintAndSigkillSeriesIsIdenticalAndCorruptCheckpointsAreRefused) {
  const std::string d = dir();
  std::filesystem::remove_all(d + "/prep");
  std::ofstream(d + "/prep.toml") << grainlab::test::kTinySpecimen;
  ASSERT_EQ(shell(kBinary + " run " + d + "/prep.toml -o " + d + "/prep > /dev/null"), 0);
  std::ofstream(d + "/test.toml") << "[start]\nstate = \"" + d + "/prep/consolidated.state\"\n" + R"(
[[stages]]
name = "shear"
type = "drained"
axial_strain_rate = 5.0
[stages.stop]
q_kPa = 60.0
[[stages]]
name = "csd"
type = "csd"
csd_mode = "mean_stress_ramp"
mean_stress_rate_kPa_s = 20000.0
[stages.stop]
max_steps = 50000
[output]
every = 200
checkpoint_every = 2500
)";
  for (const char* name : {"whole", "sigint", "sigkill"}) std::filesystem::remove_all(d + "/" + name);
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(shell(kBinary + " run " + d + "/test.toml -o " + d + "/whole > /dev/null"), 0);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string reference = read(d + "/whole/series.csv");
  ASSERT_GT(reference.size(), 1000u);

  std::random_device device;
  std::mt19937 random(device());
  // The signal falls in the first part of the run: the reference may have run on a loaded
  // machine (ctest -j2) and this one on an idle core, up to twice as fast (seen in CI: a
  // 2.18 s reference, a 1.2 s run, a SIGINT at 1.24 s that came after the end).
  std::uniform_real_distribution<double> moment(0.1 * seconds, 0.35 * seconds);
  for (const char* signal : {"INT", "KILL"}) {
    const std::string out = d + (signal[0] == 'I' ? "/sigint" : "/sigkill");
    const double delay = moment(random);
    const int code = shell("timeout -s " + std::string(signal) + " " + std::to_string(delay) + " " + kBinary + " run " +
                           d + "/test.toml -o " + out + " > " + out + ".log 2>&1");
    const std::string log = read(out + ".log");
    std::printf("  SIG%s after %.2f s of a %.2f s run: exit %d\n", signal, delay, seconds, code);
    // `timeout -s KILL` kills its own process group, itself included, so the shell may return
    // while the killed run is still exiting with its directory's lock (seen under load: "in use
    // by another grainlab process"); a user resumes after the process is gone, so does the test.
    EXPECT_TRUE(grainlab::test::wait_until([&] { return grainlab::run_directory_holder(out).empty(); }, 30));
    if (signal[0] == 'I') {
      // timeout reports 124 when it had to send the signal; the run itself says how to resume.
      EXPECT_NE(log.find("resume with: grainlab resume " + out), std::string::npos) << log;
    }
    ASSERT_EQ(shell(kBinary + " resume " + out + " > " + out + ".resume.log 2>&1"), 0) << read(out + ".resume.log");
    EXPECT_TRUE(read(out + "/series.csv") == reference) << "series differ after SIG" << signal;
  }

  // A corrupt newest checkpoint is detected and resume falls back to the previous one.
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(d + "/whole/checkpoints"))
    if (e.path().extension() == ".state") files.push_back(e.path().string());  // not the run records
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 2u);
  // Flip one byte in the middle of the newest checkpoint: the checksum must catch it.
  {
    std::fstream f(files.back(), std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(0, std::ios::end);
    const auto size = static_cast<long>(f.tellg());
    f.seekp(size / 2);
    char c;
    f.seekg(size / 2);
    f.get(c);
    f.seekp(size / 2);
    f.put(static_cast<char>(c ^ 0x5a));
  }
  const std::string log = d + "/fallback.log";
  EXPECT_EQ(shell(kBinary + " resume " + d + "/whole > " + log + " 2>&1"), 0);
  const std::string text = read(log);
  EXPECT_NE(text.find("checksum mismatch"), std::string::npos) << text;
  EXPECT_NE(text.find(files[files.size() - 2]), std::string::npos) << text;  // resumed from the previous one
  // Truncated: refused with a clear message too (the resumed run above rewrote the checkpoints).
  files.clear();
  for (const auto& e : std::filesystem::directory_iterator(d + "/whole/checkpoints"))
    if (e.path().extension() == ".state") files.push_back(e.path().string());  // not the run records
  std::sort(files.begin(), files.end());
  std::filesystem::resize_file(files.back(), 100);
  shell(kBinary + " resume " + d + "/whole > " + log + " 2>&1");
  EXPECT_NE(read(log).find("checksum mismatch"), std::string::npos) << read(log);
}

TEST(Resume, PreparationStoppedAfterACompactionTrialContinuesFromItsCheckpoint) {
  // A friction search of two trials (mu_c = 0, then the test friction 0.3 reaches e0 = 0.85 within
  // 0.01) and a short stage.
  const std::string d = dir();
  std::string specimen = grainlab::test::kTinySpecimen;
  specimen.replace(specimen.find("compaction_friction = 0.1"), 25, "target_void_ratio = 0.85\nvoid_ratio_tolerance = 0.01");
  // Three threads asked for: more than the OpenMP default of a 2-core machine, so a resumed
  // preparation that lost the protocol's count would show it in the manifest.
  std::ofstream(d + "/search.toml") << specimen << R"(
[simulation]
threads = 3
[[stages]]
name = "shear"
type = "drained"
axial_strain_rate = 5.0
[stages.stop]
max_steps = 1000
[output]
every = 100
)";
  for (const char* name : {"search-whole", "search-stopped"}) std::filesystem::remove_all(d + "/" + name);
  ASSERT_EQ(shell(kBinary + " run " + d + "/search.toml -o " + d + "/search-whole > " + d + "/search-whole.log 2>&1"), 0)
      << read(d + "/search-whole.log");
  // Stopped by SIGINT as soon as the first trial's end state is there (during the second trial).
  const std::string out = d + "/search-stopped";
  grainlab::test::Child run({kBinary, "run", d + "/search.toml", "-o", out}, out + ".log");
  ASSERT_TRUE(grainlab::test::wait_until(
      [&] { return std::filesystem::exists(out + "/checkpoints/preparation-trial-001.state"); }, 60))
      << read(out + ".log");
  run.signal(SIGINT);
  // Expected: exit 3, naming the trial's own checkpoint and the resume command; resume replays
  // the first trial from the checkpoint, goes on with the second from its step, and the specimen
  // and the series are those of the run that never stopped, byte for byte.
  EXPECT_EQ(run.wait(60), 3) << read(out + ".log");
  EXPECT_NE(read(out + ".log").find("while preparing the specimen ("), std::string::npos) << read(out + ".log");
  EXPECT_NE(read(out + ".log").find("checkpoints/preparation-progress.state written"), std::string::npos)
      << read(out + ".log");
  EXPECT_NE(read(out + ".log").find("resume with: grainlab resume " + out), std::string::npos) << read(out + ".log");
  ASSERT_EQ(shell(kBinary + " resume " + out + " > " + out + ".resume.log 2>&1"), 0) << read(out + ".resume.log");
  EXPECT_NE(read(out + ".resume.log").find("(from the checkpoint)"), std::string::npos) << read(out + ".resume.log");
  EXPECT_NE(read(out + ".resume.log").find("compaction trial 2: resumed at step"), std::string::npos)
      << read(out + ".resume.log");
  EXPECT_TRUE(read(out + "/consolidated.state") == read(d + "/search-whole/consolidated.state"));
  EXPECT_TRUE(read(out + "/series.csv") == read(d + "/search-whole/series.csv"));
  EXPECT_FALSE(std::filesystem::exists(out + "/checkpoints/preparation.state"));  // not needed any more
  // The resumed preparation and the stages after it ran with the protocol's thread count.
  EXPECT_NE(read(out + "/manifest.json").find("\"threads\": 3"), std::string::npos) << read(out + "/manifest.json");
}

// Reliability round three: a preparation killed (SIGKILL) while it grows the cloud, resumed,
// then killed again inside its compaction trial and resumed once more, ends with the specimen
// and the series of a preparation that never stopped. The growth and the trial checkpoint on
// the stages' schedule (output.checkpoint_every = 500 here: the first after 50 steps).
TEST(Resume, PreparationKilledWhileGrowingAndInsideATrialResumesBitIdentical) {
  const std::string d = dir();
  std::string specimen = grainlab::test::kTinySpecimen;
  specimen.replace(specimen.find("growth_steps = 2000"), 19, "growth_steps = 12000");
  std::ofstream(d + "/killed-prep.toml") << specimen << R"(
[[stages]]
name = "shear"
type = "drained"
axial_strain_rate = 5.0
[stages.stop]
max_steps = 500
[output]
every = 100
checkpoint_every = 500
)";
  for (const char* name : {"killed-whole", "killed-prep"}) std::filesystem::remove_all(d + "/" + name);
  ASSERT_EQ(shell(kBinary + " run " + d + "/killed-prep.toml -o " + d + "/killed-whole > " + d + "/killed-whole.log 2>&1"), 0)
      << read(d + "/killed-whole.log");
  const std::string out = d + "/killed-prep", progress = out + "/checkpoints/preparation-progress.state",
                    grown = out + "/checkpoints/preparation.state";
  const auto exists = [](const std::string& p) { return std::filesystem::exists(p); };
  {
    grainlab::test::Child run({kBinary, "run", d + "/killed-prep.toml", "-o", out}, out + ".log");
    ASSERT_TRUE(grainlab::test::wait_until([&] { return exists(progress); }, 60)) << read(out + ".log");
    ASSERT_FALSE(exists(grown)) << "the growth ended before the kill: make it longer";
    run.signal(SIGKILL);
    EXPECT_EQ(run.wait(20), 128 + SIGKILL);
  }
  {
    grainlab::test::Child run({kBinary, "resume", out}, out + ".resume1.log");
    ASSERT_TRUE(grainlab::test::wait_until([&] { return exists(grown) && exists(progress); }, 60))
        << read(out + ".resume1.log");
    run.signal(SIGKILL);
    EXPECT_EQ(run.wait(20), 128 + SIGKILL);
  }
  EXPECT_NE(read(out + ".resume1.log").find("resuming the preparation from " + progress + ": growth step "),
            std::string::npos) << read(out + ".resume1.log");
  ASSERT_EQ(shell(kBinary + " resume " + out + " > " + out + ".resume2.log 2>&1"), 0) << read(out + ".resume2.log");
  EXPECT_NE(read(out + ".resume2.log").find("compaction trial 1, in its"), std::string::npos) << read(out + ".resume2.log");
  EXPECT_TRUE(read(out + "/consolidated.state") == read(d + "/killed-whole/consolidated.state"));
  EXPECT_TRUE(read(out + "/series.csv") == read(d + "/killed-whole/series.csv"));
  EXPECT_FALSE(exists(progress));  // not needed any more
}

