// Bad scenes are rejected before the first step with file, key and reason.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "io/scene_loader.hpp"
#include "support/files.hpp"

using namespace grainlab;

namespace {

const std::string kValidScene = R"(# two spheres
[simulation]
time_step = 1e-8
steps = 10

[[materials]]
name = "sand"
density = 2650.0
shear_modulus = 12e9
poisson_ratio = 0.15
friction = 0.3

[[particles]]
position = [0.0, 0.0, 0.0]
radius = 1e-3
material = "sand"

[[particles]]
position = [2.1e-3, 0.0, 0.0]
radius = 1e-3
velocity = [-0.1, 0.0, 0.0]
material = "sand"

[[walls]]
type = "plane"
point = [0.0, 0.0, -1.1e-3]
normal = [0.0, 0.0, 1.0]
material = "sand"
)";

std::string write_scene(const std::string& name, const std::string& text) {
  return grainlab::test::write_file(grainlab::test::temp_folder("grainlab-scene-tests"), name, text);
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return text.replace(pos, from.size(), to);
}

// Loads the scene and returns the error message ("" if it loaded).
std::string error_of(const std::string& path) {
  try {
    load_scene(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

void expect_rejected(const std::string& name, const std::string& text, const std::string& key,
                     const std::string& reason) {
  const std::string path = write_scene(name, text);
  const std::string message = error_of(path);
  EXPECT_NE(message.find(path), std::string::npos) << "no file in: " << message;
  EXPECT_NE(message.find("'" + key + "'"), std::string::npos) << "no key " << key << " in: " << message;
  EXPECT_NE(message.find(reason), std::string::npos) << "no reason '" << reason << "' in: " << message;
}

}  // namespace

TEST(SceneValidation, ValidSceneLoads) {
  const std::string path = write_scene("valid.toml", kValidScene);
  EXPECT_EQ(error_of(path), "");
  Scene s = load_scene(path);
  EXPECT_EQ(s.simulation.particles.size(), 2u);
  EXPECT_EQ(s.steps, 10u);
  EXPECT_GT(s.time_step_estimate.rayleigh, 1e-8);
}

TEST(SceneValidation, MissingKey) {
  expect_rejected("missing.toml", replace(kValidScene, "radius = 1e-3\nmaterial", "material"), "particles[0].radius",
                  "missing required key");
}

TEST(SceneValidation, UnknownKeyWithHint) {
  expect_rejected("unknown.toml", replace(kValidScene, "friction = 0.3", "friction = 0.3\nfrction = 0.2"),
                  "materials[0].frction", "unknown key (did you mean 'friction'?)");
}

TEST(SceneValidation, ErrorNamesTheLine) {
  const std::string path = write_scene("line.toml", replace(kValidScene, "radius = 1e-3\nmaterial", "radius = -1e-3\nmaterial"));
  // particles[0].radius is on line 15 of the scene.
  EXPECT_NE(error_of(path).find(path + ":15:"), std::string::npos) << error_of(path);
}

TEST(SceneValidation, NegativeOrZeroRadius) {
  expect_rejected("negative-radius.toml", replace(kValidScene, "radius = 1e-3\nmaterial", "radius = -1e-3\nmaterial"),
                  "particles[0].radius", "must be > 0");
  expect_rejected("zero-radius.toml", replace(kValidScene, "radius = 1e-3\nmaterial", "radius = 0.0\nmaterial"),
                  "particles[0].radius", "must be > 0");
}

TEST(SceneValidation, UnknownMaterial) {
  expect_rejected("material.toml", replace(kValidScene, "velocity = [-0.1, 0.0, 0.0]\nmaterial = \"sand\"",
                                           "velocity = [-0.1, 0.0, 0.0]\nmaterial = \"clay\""),
                  "particles[1].material", "unknown material \"clay\"");
}

TEST(SceneValidation, PoissonRatioOutsideOpenInterval) {
  for (const char* nu : {"0.5", "-1.0", "0.7"})
    expect_rejected("poisson.toml", replace(kValidScene, "poisson_ratio = 0.15", std::string("poisson_ratio = ") + nu),
                    "materials[0].poisson_ratio", "must be in (-1, 0.5)");
}

TEST(SceneValidation, NegativeFriction) {
  expect_rejected("friction.toml", replace(kValidScene, "friction = 0.3", "friction = -0.1"), "materials[0].friction",
                  "must be >= 0");
}

TEST(SceneValidation, TimeStepAboveCritical) {
  // Rayleigh step of a 1 mm sphere of this material: 1.64e-6 s.
  expect_rejected("dt.toml", replace(kValidScene, "time_step = 1e-8", "time_step = 5e-6"), "simulation.time_step",
                  "exceeds the critical time step");
  const std::string allowed = replace(replace(kValidScene, "time_step = 1e-8", "time_step = 5e-6"), "steps = 10",
                                      "steps = 10\nallow_supercritical_time_step = true");
  EXPECT_EQ(error_of(write_scene("dt-allowed.toml", allowed)), "");
}

TEST(SceneValidation, TomlSyntaxErrorNamesLine) {
  const std::string path = write_scene("syntax.toml", replace(kValidScene, "steps = 10", "steps = = 10"));
  EXPECT_NE(error_of(path).find(path + ":4:"), std::string::npos) << error_of(path);
}

TEST(SceneValidation, CommandLineExitsNonZeroAndNamesTheKey) {
  const std::string path = write_scene("cli.toml", replace(kValidScene, "friction = 0.3", "friction = -0.1"));
  const std::string log = path + ".log";
  const int status = std::system((std::string(GRAINLAB_BINARY) + " check " + path + " > " + log + " 2>&1").c_str());
  EXPECT_NE(status, 0);
  const std::string text = grainlab::test::read_file(log);
  EXPECT_NE(text.find("materials[0].friction"), std::string::npos) << text;
}

TEST(SceneValidation, UnwritableOutputDirectoryIsReported) {
  const std::string path = write_scene("unwritable.toml", kValidScene);
  const std::string log = path + ".log";
  // A directory cannot be created below a regular file.
  const int status = std::system((std::string(GRAINLAB_BINARY) + " run " + path + " -o " + path + "/out > " + log +
                                  " 2>&1").c_str());
  EXPECT_NE(status, 0);
  const std::string text = grainlab::test::read_file(log);
  EXPECT_NE(text.find("cannot create output directory"), std::string::npos) << text;
}

TEST(SceneValidation, RunsOfMoreThan1e12StepsAndAZeroTimeStepAreRefused) {
  // duration / time_step would be 1e316 (infinite) or 1e300 steps; llround of them is undefined.
  expect_rejected("duration-huge.toml", replace(kValidScene, "steps = 10", "duration = 1e308"), "simulation.duration",
                  "more than the limit 1e+12");
  expect_rejected("dt-tiny.toml",
                  replace(replace(kValidScene, "steps = 10", "duration = 1.0"), "time_step = 1e-8", "time_step = 1e-300"),
                  "simulation.duration", "more than the limit 1e+12");
  expect_rejected("steps-huge.toml", replace(kValidScene, "steps = 10", "steps = 2000000000000"), "simulation.steps",
                  "more than the limit 1e+12");
  expect_rejected("dt-zero.toml", replace(kValidScene, "time_step = 1e-8", "time_step = 0.0"), "simulation.time_step",
                  "must be > 0");
  expect_rejected("duration-short.toml", replace(kValidScene, "steps = 10", "duration = 1e-12"), "simulation.duration",
                  "no step would run");
}

TEST(SceneValidation, IntegersOutOfRangeAreRefusedNotTruncated) {
  // 4294967297 = 2^32 + 1 would become 1 thread as a 32-bit int.
  expect_rejected("threads.toml", replace(kValidScene, "steps = 10", "steps = 10\nthreads = 4294967297"),
                  "simulation.threads", "must be an integer in [0, 4096] (got 4294967297)");
}

TEST(SceneValidation, ParticlesOutsideTheWallsAreRefused) {
  // The floor is the plane z = -1.1 mm facing +z; the second sphere's centre below it.
  expect_rejected("below-floor.toml", replace(kValidScene, "position = [2.1e-3, 0.0, 0.0]", "position = [2.1e-3, 0.0, -2e-3]"),
                  "particles[1].position", "outside wall 'wall0'");
  // Inside a cylinder of radius 5 mm, one centre 6 mm from the axis.
  const std::string cylinder = kValidScene + std::string(R"(
[[walls]]
type = "cylinder"
name = "cell"
radius = 5e-3
material = "sand"
)");
  EXPECT_EQ(error_of(write_scene("in-cylinder.toml", cylinder)), "");
  expect_rejected("outside-cylinder.toml", replace(cylinder, "position = [2.1e-3, 0.0, 0.0]", "position = [6e-3, 0.0, 0.0]"),
                  "particles[1].position", "outside cylinder wall 'cell'");
}

TEST(SceneValidation, NamesWrittenIntoCsvFilesAreRestricted) {
  expect_rejected("wall-name.toml", replace(kValidScene, "type = \"plane\"", "type = \"plane\"\nname = \"floor,1\""),
                  "walls[0].name", "may use only letters, digits");
  expect_rejected("material-name.toml", replace(replace(kValidScene, "name = \"sand\"", "name = \"sa\\\"nd\""),
                                                 "friction = 0.3", "friction = 0.3"),
                  "materials[0].name", "may use only letters, digits");
}
