#include "io/packing.hpp"

#include "io/input_file.hpp"

#include <algorithm>

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace grainlab {

namespace {

[[noreturn]] void fail(const std::string& file, std::size_t line, const std::string& reason) {
  throw ConfigError(fmt::format("{}:{}: {}", file, line, reason));
}

// Whitespace-separated tokens of a line, without a trailing `# comment`.
std::vector<std::string> tokens(const std::string& line) {
  std::istringstream in(line.substr(0, line.find('#')));
  std::vector<std::string> out;
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

double to_double(const std::string& token, const std::string& file, std::size_t line, const char* what) {
  double value = 0.0;
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value))
    fail(file, line, fmt::format("{}: not a finite number '{}'", what, token));
  return value;
}

long long to_integer(const std::string& token, const std::string& file, std::size_t line, const char* what) {
  long long value = 0;
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value);
  if (ec != std::errc() || ptr != end) fail(file, line, fmt::format("{}: not an integer '{}'", what, token));
  return value;
}

std::ifstream open_input(const std::string& file) {
  if (const std::string why = input_file_problem(file); !why.empty()) throw ConfigError(fmt::format("{}: {}", file, why));
  std::ifstream in(file);
  if (!in) throw ConfigError(fmt::format("{}: cannot open file", file));
  return in;
}

void check_box(const PeriodicBox& box, const std::string& file, std::size_t line) {
  for (int k = 0; k < 3; ++k)
    if (!(box.hi[k] > box.lo[k])) fail(file, line, fmt::format("box: upper bound must exceed lower bound on axis {}", "xyz"[k]));
}

void check_inside(const PeriodicBox& box, const Vec3& x, const std::string& file, std::size_t line) {
  for (int k = 0; k < 3; ++k)
    if (x[k] < box.lo[k] || x[k] > box.hi[k])
      fail(file, line, fmt::format("{} = {} lies outside the box [{}, {}]", "xyz"[k], x[k], box.lo[k], box.hi[k]));
}

}  // namespace

SpherePacking read_lammps_data(const std::string& file) {
  std::ifstream in = open_input(file);
  SpherePacking p;
  std::string line;
  std::size_t line_no = 1;
  if (!std::getline(in, line)) fail(file, 1, "empty file (expected a LAMMPS data file)");  // title line
  long long atoms = -1;
  bool bounds[3] = {false, false, false};
  std::size_t header_end = 0;
  // Header: until the first section keyword.
  std::string section;
  while (std::getline(in, line)) {
    ++line_no;
    const auto t = tokens(line);
    if (t.empty()) continue;
    if (t.size() == 2 && t[1] == "atoms") {
      atoms = to_integer(t[0], file, line_no, "atoms");
      if (atoms < 0) fail(file, line_no, "atoms: must be >= 0");
    } else if (t.size() == 3 && t[1] == "atom" && t[2] == "types") {
      if (to_integer(t[0], file, line_no, "atom types") < 1) fail(file, line_no, "atom types: must be >= 1");
    } else if (t.size() == 4 && (t[2] == "xlo" || t[2] == "ylo" || t[2] == "zlo")) {
      const int k = t[2][0] - 'x';
      if (t[3] != std::string(1, t[2][0]) + "hi") fail(file, line_no, fmt::format("expected '{}lo {}hi'", t[2][0], t[2][0]));
      p.box.lo[k] = to_double(t[0], file, line_no, "box lower bound");
      p.box.hi[k] = to_double(t[1], file, line_no, "box upper bound");
      bounds[k] = true;
    } else if (t.size() == 6 && t[3] == "xy") {
      fail(file, line_no, "triclinic boxes (xy xz yz) are not supported");
    } else if (t[0] == "Atoms") {
      // LAMMPS writes the atom style as a comment: "Atoms # sphere".
      const std::size_t hash = line.find('#');
      const auto style = hash == std::string::npos ? std::vector<std::string>{} : tokens(line.substr(hash + 1));
      if (t.size() > 1) fail(file, line_no, fmt::format("unexpected text after 'Atoms': '{}'", line));
      if (!style.empty() && style[0] != "sphere")
        fail(file, line_no, fmt::format("Atoms section: atom style '{}' is not 'sphere'", style[0]));
      section = "Atoms";
      header_end = line_no;
      break;
    } else if (std::isupper(static_cast<unsigned char>(t[0][0]))) {
      fail(file, line_no, fmt::format("unsupported section '{}' (only Atoms, atom_style sphere)", t[0]));
    } else {
      fail(file, line_no, fmt::format("unrecognised header line '{}'", line));
    }
  }
  if (section.empty()) fail(file, line_no, "no Atoms section");
  if (atoms < 0) fail(file, header_end, "header has no 'N atoms' line");
  for (int k = 0; k < 3; ++k)
    if (!bounds[k]) fail(file, header_end, fmt::format("header has no '{}lo {}hi' line", "xyz"[k], "xyz"[k]));
  check_box(p.box, file, header_end);

  std::set<long long> seen;
  // The header's count is not trusted for the allocation (a damaged header could ask for
  // terabytes; found by fuzz/fuzz_packing.cpp): reserve at most a million, grow beyond.
  const std::size_t expected = static_cast<std::size_t>(std::min<long long>(atoms, 1LL << 20));
  p.id.reserve(expected); p.type.reserve(expected); p.position.reserve(expected); p.radius.reserve(expected);
  p.density.reserve(expected);
  while (static_cast<long long>(p.size()) < atoms && std::getline(in, line)) {
    ++line_no;
    const auto t = tokens(line);
    if (t.empty()) continue;
    if (t.size() != 7 && t.size() != 10)
      fail(file, line_no, fmt::format("Atoms line: expected 7 values 'id type diameter density x y z' (or 10 with image flags), got {}", t.size()));
    const long long id = to_integer(t[0], file, line_no, "atom-ID");
    if (id < 1 || id > 0xffffffffLL) fail(file, line_no, fmt::format("atom-ID {} out of range", id));
    if (!seen.insert(id).second) fail(file, line_no, fmt::format("duplicate atom-ID {}", id));
    const long long type = to_integer(t[1], file, line_no, "atom type");
    if (type < 1) fail(file, line_no, "atom type must be >= 1");
    const double diameter = to_double(t[2], file, line_no, "diameter");
    if (!(diameter > 0)) fail(file, line_no, fmt::format("diameter must be > 0 (got {})", diameter));
    const double density = to_double(t[3], file, line_no, "density");
    if (!(density > 0)) fail(file, line_no, fmt::format("density must be > 0 (got {})", density));
    const Vec3 x{to_double(t[4], file, line_no, "x"), to_double(t[5], file, line_no, "y"), to_double(t[6], file, line_no, "z")};
    // Image flags (t[7..9]) are accepted and ignored: positions are wrapped into the cell.
    for (std::size_t k = 7; k < t.size(); ++k) to_integer(t[k], file, line_no, "image flag");
    check_inside(p.box, x, file, line_no);
    p.id.push_back(static_cast<std::uint32_t>(id));
    p.type.push_back(static_cast<int>(type));
    p.radius.push_back(0.5 * diameter);
    p.density.push_back(density);
    p.position.push_back(x);
  }
  if (static_cast<long long>(p.size()) != atoms)
    fail(file, line_no, fmt::format("Atoms section ends after {} of {} atoms", p.size(), atoms));
  while (std::getline(in, line)) {
    ++line_no;
    const auto t = tokens(line);
    if (!t.empty()) fail(file, line_no, fmt::format("unexpected content after the Atoms section: '{}'", line));
  }
  return p;
}

void write_lammps_data(const std::string& file, const SpherePacking& p, const std::string& title, double default_density) {
  std::ofstream out(file);
  if (!out) throw ConfigError(fmt::format("{}: cannot write file", file));
  int types = 1;
  for (int t : p.type) types = std::max(types, t);
  std::string s = fmt::format("{}\n\n{} atoms\n{} atom types\n\n", title, p.size(), types);
  for (int k = 0; k < 3; ++k) s += fmt::format("{:.17g} {:.17g} {}lo {}hi\n", p.box.lo[k], p.box.hi[k], "xyz"[k], "xyz"[k]);
  s += "\nAtoms # sphere\n\n";
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::uint32_t id = i < p.id.size() ? p.id[i] : static_cast<std::uint32_t>(i + 1);
    const int type = i < p.type.size() ? p.type[i] : 1;
    const double density = i < p.density.size() ? p.density[i] : default_density;
    // 17 significant digits: the doubles read back bit-exactly.
    s += fmt::format("{} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", id, type, 2.0 * p.radius[i], density,
                     p.position[i].x, p.position[i].y, p.position[i].z);
  }
  out << s;
  if (!out) throw ConfigError(fmt::format("{}: write failed", file));
}

SpherePacking read_xyzr(const std::string& file) {
  std::ifstream in = open_input(file);
  SpherePacking p;
  std::string line;
  std::size_t line_no = 0;
  bool have_edge = false;
  while (std::getline(in, line)) {
    ++line_no;
    const auto t = tokens(line);
    if (t.empty()) continue;
    if (!have_edge) {
      if (t.size() != 1) fail(file, line_no, fmt::format("first line: expected the cube edge L alone, got {} values", t.size()));
      const double edge = to_double(t[0], file, line_no, "cube edge L");
      if (!(edge > 0)) fail(file, line_no, fmt::format("cube edge L must be > 0 (got {})", edge));
      p.box.lo = {0, 0, 0};
      p.box.hi = {edge, edge, edge};
      have_edge = true;
      continue;
    }
    if (t.size() != 4) fail(file, line_no, fmt::format("particle line: expected 4 values 'x y z r', got {}", t.size()));
    const Vec3 x{to_double(t[0], file, line_no, "x"), to_double(t[1], file, line_no, "y"), to_double(t[2], file, line_no, "z")};
    const double r = to_double(t[3], file, line_no, "r");
    if (!(r > 0)) fail(file, line_no, fmt::format("radius must be > 0 (got {})", r));
    check_inside(p.box, x, file, line_no);
    p.id.push_back(static_cast<std::uint32_t>(p.size() + 1));
    p.type.push_back(1);
    p.position.push_back(x);
    p.radius.push_back(r);
  }
  if (!have_edge) fail(file, std::max<std::size_t>(line_no, 1), "empty file (expected the cube edge L on the first line)");
  return p;
}

void write_xyzr(const std::string& file, const SpherePacking& p) {
  const Vec3 edge = p.box.length();
  if (p.box.lo != Vec3{0, 0, 0} || edge.x != edge.y || edge.x != edge.z)
    throw ConfigError(fmt::format("{}: the x y z r format needs a cube [0, L]^3", file));
  std::ofstream out(file);
  if (!out) throw ConfigError(fmt::format("{}: cannot write file", file));
  std::string s = fmt::format("{:.17g}\n", edge.x);
  for (std::size_t i = 0; i < p.size(); ++i)
    s += fmt::format("{:.17g} {:.17g} {:.17g} {:.17g}\n", p.position[i].x, p.position[i].y, p.position[i].z, p.radius[i]);
  out << s;
  if (!out) throw ConfigError(fmt::format("{}: write failed", file));
}

SpherePacking read_packing(const std::string& file) {
  const bool lammps = file.size() >= 5 && file.compare(file.size() - 5, 5, ".data") == 0;
  return lammps ? read_lammps_data(file) : read_xyzr(file);
}

SpherePacking replicate_periodic(const SpherePacking& packing, int copies) {
  if (copies < 1) throw ConfigError(fmt::format("replicate: copies must be >= 1 (got {})", copies));
  SpherePacking out;
  const Vec3 edge = packing.box.length();
  out.box = packing.box;
  out.box.hi = packing.box.lo + edge * static_cast<double>(copies);
  const std::size_t n = packing.size();
  for (int a = 0; a < copies; ++a)
    for (int b = 0; b < copies; ++b)
      for (int c = 0; c < copies; ++c) {
        const Vec3 shift{a * edge.x, b * edge.y, c * edge.z};
        for (std::size_t i = 0; i < n; ++i) {
          out.id.push_back(static_cast<std::uint32_t>(out.position.size() + 1));
          out.type.push_back(packing.type.empty() ? 1 : packing.type[i]);
          out.position.push_back(packing.position[i] + shift);
          out.radius.push_back(packing.radius[i]);
          if (!packing.density.empty()) out.density.push_back(packing.density[i]);
        }
      }
  return out;
}

}  // namespace grainlab
