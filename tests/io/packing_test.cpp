// Packing files: LAMMPS `atom_style sphere` data files and the `x y z r` text format read back
// exactly what was written, and malformed files are rejected with file:line and the reason.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "io/packing.hpp"
#include "support/files.hpp"

using namespace grainlab;

namespace {

std::string temp_path(const std::string& name) {
  return grainlab::test::temp_folder("grainlab-packing-tests") + "/" + name;
}

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

SpherePacking random_packing(std::size_t n, double edge) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  SpherePacking p;
  p.box.lo = {0, 0, 0};
  p.box.hi = {edge, edge, edge};
  for (std::size_t i = 0; i < n; ++i) {
    p.id.push_back(static_cast<std::uint32_t>(i + 1));
    p.type.push_back(1);
    p.position.push_back({edge * unit(rng), edge * unit(rng), edge * unit(rng)});
    p.radius.push_back(1e-4 * (0.75 + 0.75 * unit(rng)));
    p.density.push_back(2650.0);
  }
  return p;
}

// The message of the ConfigError thrown by reading `path`, or "" if it was accepted.
template <class Reader>
std::string rejection(Reader read, const std::string& path) {
  try {
    read(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Packing, LammpsDataRoundTripIsExact) {
  const SpherePacking p = random_packing(200, 7e-3);
  const std::string path = temp_path("round_trip.data");
  write_lammps_data(path, p);
  const SpherePacking q = read_packing(path);
  ASSERT_EQ(q.size(), p.size());
  EXPECT_EQ(q.box.lo, p.box.lo);
  EXPECT_EQ(q.box.hi, p.box.hi);
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(q.id[i], p.id[i]);
    EXPECT_EQ(q.type[i], 1);
    EXPECT_EQ(q.position[i], p.position[i]);
    EXPECT_EQ(q.radius[i], p.radius[i]);
    EXPECT_EQ(q.density[i], p.density[i]);
  }
}

TEST(Packing, XyzrRoundTripIsExact) {
  const SpherePacking p = random_packing(200, 7e-3);
  const std::string path = temp_path("round_trip.txt");
  write_xyzr(path, p);
  const SpherePacking q = read_packing(path);
  ASSERT_EQ(q.size(), p.size());
  EXPECT_EQ(q.box.hi, p.box.hi);
  EXPECT_TRUE(q.density.empty());
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(q.id[i], i + 1);
    EXPECT_EQ(q.position[i], p.position[i]);
    EXPECT_EQ(q.radius[i], p.radius[i]);
  }
}

TEST(Packing, LammpsDataWithCommentsAndImageFlags) {
  const std::string path = temp_path("flags.data");
  write_text(path,
             "title line\n\n2 atoms  # count\n1 atom types\n\n0 1e-3 xlo xhi\n0 1e-3 ylo yhi\n-1e-3 1e-3 zlo zhi\n\n"
             "Atoms # sphere\n\n7 1 2e-4 2500 1e-4 2e-4 3e-4 0 0 1\n3 1 1e-4 2600 5e-4 5e-4 -5e-4\n");
  const SpherePacking p = read_lammps_data(path);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p.id[0], 7u);
  EXPECT_EQ(p.radius[0], 1e-4);
  EXPECT_EQ(p.density[1], 2600.0);
  EXPECT_EQ(p.box.lo.z, -1e-3);
  EXPECT_EQ(p.position[1], (Vec3{5e-4, 5e-4, -5e-4}));
}

TEST(Packing, MalformedLammpsDataIsRejectedWithLineAndReason) {
  const std::string head = "t\n\n2 atoms\n1 atom types\n0 1e-3 xlo xhi\n0 1e-3 ylo yhi\n0 1e-3 zlo zhi\n\nAtoms\n\n";
  const std::string ok = "1 1 2e-4 2650 1e-4 1e-4 1e-4\n";
  struct Case {
    std::string text, expected;
  };
  const Case cases[] = {
      {head + ok + "2 1 2e-4 2650 1e-4 1e-4\n", ":12: Atoms line: expected 7 values"},
      {head + ok + "2 1 -2e-4 2650 1e-4 1e-4 1e-4\n", ":12: diameter must be > 0"},
      {head + ok + "1 1 2e-4 2650 1e-4 1e-4 1e-4\n", ":12: duplicate atom-ID 1"},
      {head + ok + "2 1 2e-4 2650 1e-4 abc 1e-4\n", ":12: y: not a finite number 'abc'"},
      {head + ok + "2 1 2e-4 2650 1e-4 1e-4 5e-3\n", ":12: z = 0.005 lies outside the box"},
      {head + ok, ":11: Atoms section ends after 1 of 2 atoms"},
      // A damaged count is an error, not an allocation of terabytes (found by the fuzzer).
      {"t\n\n45300000000 atoms\n1 atom types\n0 1e-3 xlo xhi\n0 1e-3 ylo yhi\n0 1e-3 zlo zhi\n\nAtoms\n\n" + ok,
       ":11: Atoms section ends after 1 of 45300000000 atoms"},
      {head + ok + ok.substr(0, 0) + "2 1 2e-4 0 1e-4 1e-4 1e-4\n", ":12: density must be > 0"},
      {"t\n\n2 atoms\n0 1e-3 xlo xhi\n0 1e-3 ylo yhi\n\nAtoms\n\n" + ok, ":7: header has no 'zlo zhi' line"},
      {"t\n\n2 atoms\n1 atom types\n1e-3 0 xlo xhi\n0 1e-3 ylo yhi\n0 1e-3 zlo zhi\nAtoms\n\n" + ok + ok,
       ":8: box: upper bound must exceed lower bound on axis x"},
      {"t\n\n2 atoms\nVelocities\n", ":4: unsupported section 'Velocities'"},
      {"t\n\n2 atoms\nAtoms # bond\n", ":4: Atoms section: atom style 'bond' is not 'sphere'"},
  };
  int index = 0;
  for (const Case& c : cases) {
    const std::string path = temp_path("bad" + std::to_string(index++) + ".data");
    write_text(path, c.text);
    const std::string message = rejection(read_lammps_data, path);
    std::printf("  %s\n", message.c_str());
    EXPECT_NE(message.find(path + c.expected), std::string::npos) << "got: " << message << "\nexpected: " << c.expected;
  }
}

TEST(Packing, MalformedXyzrIsRejectedWithLineAndReason) {
  struct Case {
    std::string text, expected;
  };
  const Case cases[] = {
      {"", ":1: empty file"},
      {"1e-3 2e-3\n", ":1: first line: expected the cube edge L alone"},
      {"-1e-3\n", ":1: cube edge L must be > 0"},
      {"1e-3\n1e-4 1e-4 1e-4 1e-4\n1e-4 1e-4 1e-4\n", ":3: particle line: expected 4 values"},
      {"1e-3\n1e-4 1e-4 1e-4 0\n", ":2: radius must be > 0"},
      {"1e-3\n1e-4 1e-4 nan 1e-4\n", ":2: z: not a finite number 'nan'"},
      {"1e-3\n1e-4 2e-3 1e-4 1e-4\n", ":2: y = 0.002 lies outside the box"},
  };
  int index = 0;
  for (const Case& c : cases) {
    const std::string path = temp_path("bad" + std::to_string(index++) + ".txt");
    write_text(path, c.text);
    const std::string message = rejection(read_xyzr, path);
    std::printf("  %s\n", message.c_str());
    EXPECT_NE(message.find(path + c.expected), std::string::npos) << "got: " << message << "\nexpected: " << c.expected;
  }
  EXPECT_NE(rejection(read_xyzr, temp_path("does-not-exist.txt")).find("no such file"), std::string::npos);
}
