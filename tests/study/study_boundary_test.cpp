// A study whose specimen is prepared in the periodic cell: its tests start from that state in
// the same boundary (the [start] table of each test's protocol carries the specimen's
// `boundary`), and a specimen without the key stays in the cylinder.
#include <gtest/gtest.h>

#include <fstream>

#include "study/study_spec.hpp"
#include "lab/protocol.hpp"
#include "support/files.hpp"

using namespace grainlab;

TEST(StudyBoundary, TestsStartInTheBoundaryOfTheirSpecimen) {
  const std::string dir = grainlab::test::temp_folder("grainlab-study-boundary-tests");
  const std::string file = grainlab::test::write_file(dir, "study.toml", "[study]\ntitle = \"two boundaries\"\n" +
                                   grainlab::test::read_file(std::string(GRAINLAB_SOURCE_DIR) +
                                                             "/tests/support/tiny-study-protocol.toml") +
                                   R"(
[[specimens]]
name = "cell"
boundary = "periodic"

[[specimens]]
name = "cylinder"

[[stages]]
name = "drained"
type = "drained"
axial_strain_rate = 5.0
[stages.stop]
axial_strain = 0.01

[[tests]]
name = "in-cell"
specimen = "cell"
q_kPa = 60.0

[[tests]]
name = "in-cylinder"
specimen = "cylinder"
q_kPa = 60.0
)");
  const StudySpec study = load_study(file, StudyOptions{});
  ASSERT_EQ(study.jobs.size(), 4u);
  for (const StudyJob& job : study.jobs) {
    const std::string path = grainlab::test::write_file(dir, job.name + ".toml", job.protocol_text);
    const ProtocolSpec spec = load_protocol(path);
    const bool cell = job.specimen == "cell";
    EXPECT_EQ(spec.boundary, cell ? Boundary::periodic : Boundary::rigid_walls) << job.name;
  }
}
