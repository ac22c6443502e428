// `grainlab plot` (scripts/plot_run.py): what is drawn is checked through plot-data.json, the
// exact arrays the script handed to matplotlib, against the series and summary it was given.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/files.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::vector<std::string> kColumns = {
    "time_s", "step", "stage", "stage_index", "axial_strain", "radial_strain", "volumetric_strain",
    "stage_axial_strain", "void_ratio", "void_ratio_interior", "height_m", "radius_m", "sxx_contacts_kPa",
    "syy_contacts_kPa", "szz_contacts_kPa", "sxy_contacts_kPa", "sxz_contacts_kPa", "syz_contacts_kPa",
    "p_contacts_kPa", "q_contacts_kPa", "eta_contacts", "p_all_contacts_kPa", "q_all_contacts_kPa",
    "sigma_axial_top_kPa", "sigma_axial_bottom_kPa", "sigma_radial_kPa", "p_walls_kPa", "q_walls_kPa", "eta_walls",
    "unbalanced_force_ratio", "kinetic_energy_J", "time_step_s", "inertial_number", "coordination",
    "particle_contacts", "wall_contacts", "coordination_mechanical", "fabric_deviatoric", "a_c", "a_c_invariant",
    "a_n", "a_t", "w2_particle_scale_J", "w2_normalized", "w2_negative_fraction", "w2_contact_term_J",
    "w2_particle_term_J", "w2_wall_term_J", "d2W_macro_Pa", "dq_dp"};
constexpr std::size_t kOldColumns = 36;  // up to wall_contacts: a series written before the micromechanics

const std::vector<std::string> kFigures = {"q_p", "w2_q_dqdp_time", "strain_p", "void_ratio_p", "micro_time",
                                           "eta_e_instability"};

// One synthetic run: drained shearing to q_csd, then CSD (p' falling at constant q) until the
// onset, after which q falls.  Columns are kept as numbers for the comparisons.
struct SyntheticRun {
  std::vector<std::string> stage;
  std::vector<std::vector<double>> rows;  // all columns, the stage column as NaN
  std::size_t onset_row = 0, csd_start_row = 0;

  double at(std::size_t row, const std::string& column) const {
    const auto it = std::find(kColumns.begin(), kColumns.end(), column);
    return rows[row][std::size_t(it - kColumns.begin())];
  }
  std::vector<double> column(const std::string& name, double scale = 1.0) const {
    std::vector<double> v;
    for (std::size_t r = 0; r < rows.size(); ++r) v.push_back(at(r, name) * scale);
    return v;
  }
};

SyntheticRun make_run(double p0, double q_csd, double e0) {
  SyntheticRun run;
  double p = p0, q = 0, ea = 0, e = e0, t = 0;
  auto add = [&](const std::string& stage, int index, double w2) {
    std::vector<double> row(kColumns.size(), 0.0);
    const std::size_t r = run.rows.size();
    auto set = [&](const std::string& name, double v) {
      row[std::size_t(std::find(kColumns.begin(), kColumns.end(), name) - kColumns.begin())] = v;
    };
    set("time_s", t);
    set("step", double(1000 * r));
    set("stage", NAN);
    set("stage_index", index);
    set("axial_strain", ea);
    set("void_ratio", e);
    set("void_ratio_interior", e - 0.08);
    set("p_contacts_kPa", p);
    set("q_contacts_kPa", q);
    set("eta_contacts", q / p);
    set("coordination", 5.1 - 30.0 * ea);
    set("a_n", 0.1 + 0.4 * q / p);
    set("a_c", 0.02 + 2.0 * ea);
    set("w2_particle_scale_J", w2);
    const double dq_dp = r == 0 ? NAN : (q - run.at(r - 1, "q_contacts_kPa")) / (p - run.at(r - 1, "p_contacts_kPa"));
    set("dq_dp", dq_dp);
    run.stage.push_back(stage);
    run.rows.push_back(row);
  };
  add("start", 0, 0.0);
  for (int i = 1; i <= 8; ++i) {
    t += 1.25e-5, q = q_csd * i / 8.0, p = p0 + q / 3.0, ea += 3.0e-4, e -= 1.0e-4;
    add("drained", 1, 2.5e-9 * i);
  }
  run.csd_start_row = run.rows.size() - 1;
  for (int i = 1; i <= 12; ++i) {
    t += 1.25e-5, p -= 0.04 * p0, ea += i <= 7 ? 1.0e-4 : 2.0e-3, e += 2.0e-4;
    if (i > 7) q *= 0.95;
    add("csd", 2, i < 7 ? 4.0e-10 : -1.5e-10 * i);
    if (i == 7) run.onset_row = run.rows.size() - 1;
  }
  return run;
}

std::string csv_row(const SyntheticRun& run, std::size_t r, std::size_t columns) {
  std::string line;
  for (std::size_t c = 0; c < columns; ++c) {
    if (c > 0) line += ',';
    if (kColumns[c] == "stage") line += run.stage[r];
    else if (std::isnan(run.rows[r][c])) line += "nan";
    else line += fmt::format("{}", run.rows[r][c]);  // shortest round-trip text
  }
  return line;
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_series(const fs::path& dir, const SyntheticRun& run, std::size_t columns = kColumns.size(),
                  const std::string& tail = "") {
  std::string text;
  for (std::size_t c = 0; c < columns; ++c) text += (c ? "," : "") + kColumns[c];
  text += '\n';
  for (std::size_t r = 0; r < run.rows.size(); ++r) text += csv_row(run, r, columns) + '\n';
  write_file(dir / "series.csv", text + tail);
}

json point(const SyntheticRun& run, std::size_t r) {
  return {{"time_s", run.at(r, "time_s")},       {"step", run.at(r, "step")},
          {"p_kPa", run.at(r, "p_contacts_kPa")}, {"q_kPa", run.at(r, "q_contacts_kPa")},
          {"eta", run.at(r, "eta_contacts")},      {"void_ratio", run.at(r, "void_ratio")},
          {"coordination", run.at(r, "coordination")}, {"axial_strain", run.at(r, "axial_strain")}};
}

// criterion "sustained": onset there, an earlier first negative; "first_negative": onset there,
// sustained null.  The drained stage has the older form without start or instability.
void write_summary(const fs::path& dir, const SyntheticRun& run, const std::string& criterion) {
  json instability = {{"first_negative", nullptr}, {"sustained", nullptr}};
  if (criterion == "sustained") instability["first_negative"] = point(run, run.onset_row - 2);
  instability[criterion] = point(run, run.onset_row);
  const json summary = {
      {"stages",
       {{{"name", "shear"}, {"type", "drained"}, {"end", point(run, run.csd_start_row)}},
        {{"name", "csd"}, {"type", "csd"}, {"start", point(run, run.csd_start_row)}, {"instability", instability}}}}};
  write_file(dir / "summary.json", summary.dump(2));
}

// Per process, so that concurrent test runs do not share files (temp_folder).
fs::path test_root() { return grainlab::test::temp_folder("grainlab-plot-tests"); }

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = test_root() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

struct Result {
  int code = -1;
  std::string err;
};

Result plot(const std::vector<fs::path>& runs, const fs::path& out) {
  std::string cmd = std::string("'") + GRAINLAB_BINARY + "' plot";
  for (const auto& r : runs) cmd += " '" + r.string() + "'";
  const fs::path err = out.parent_path() / (out.filename().string() + ".stderr");
  cmd += " -o '" + out.string() + "' >/dev/null 2>'" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_file(err)};
}

const json& panel(const json& data, const std::string& figure, const std::string& name) {
  for (const json& p : data.at("figures").at(figure).at("panels"))
    if (p.at("name") == name) return p;
  throw std::runtime_error("no panel " + name + " in " + figure);
}

const json& series_of(const json& panel, const std::string& run) {
  for (const json& s : panel.at("series"))
    if (s.at("run") == run) return s;
  throw std::runtime_error("no series of " + run);
}

void expect_values(const json& plotted, const std::vector<double>& expected, const std::string& what) {
  ASSERT_EQ(plotted.size(), expected.size()) << what;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    if (std::isnan(expected[i])) EXPECT_TRUE(plotted[i].is_null()) << what << "[" << i << "]";
    else EXPECT_DOUBLE_EQ(plotted[i].get<double>(), expected[i]) << what << "[" << i << "]";
  }
}

class PlotTest : public ::testing::Test {
 protected:
  void SetUp() override { unsetenv("GRAINLAB_PLOT_SCRIPT"); }  // the script of this source tree
};

TEST_F(PlotTest, TwoRunsPlotTheirSeriesMarkersAndInstabilityLine) {
  const fs::path base = fresh_dir("two-runs");
  const std::vector<std::string> names = {"csd-q120", "csd-q150"};
  const std::vector<SyntheticRun> runs = {make_run(200.0, 120.0, 0.562), make_run(200.0, 150.0, 0.585)};
  const std::vector<std::string> criteria = {"sustained", "first_negative"};
  std::vector<fs::path> dirs;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    dirs.push_back(base / names[k]);
    fs::create_directories(dirs.back());
    write_series(dirs.back(), runs[k]);
    write_summary(dirs.back(), runs[k], criteria[k]);
  }
  const fs::path out = base / "figures";
  const Result r = plot(dirs, out);
  ASSERT_EQ(r.code, 0) << r.err;

  for (const auto& f : kFigures) {
    for (const std::string ext : {".png", ".svg"}) {
      const fs::path file = out / (f + ext);
      ASSERT_TRUE(fs::exists(file)) << file;
      EXPECT_GT(fs::file_size(file), 1000u) << file;
    }
    EXPECT_EQ(read_file(out / (f + ".png")).substr(1, 3), "PNG") << f;
    EXPECT_NE(read_file(out / (f + ".svg")).find("<svg"), std::string::npos) << f;
  }
  const json data = json::parse(read_file(out / "plot-data.json"));
  EXPECT_TRUE(data.at("skipped").empty()) << data.at("skipped").dump();

  double spq = 0, spp = 0;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const SyntheticRun& run = runs[k];
    const std::string& name = names[k];  // legend = run directory name
    SCOPED_TRACE(name);
    EXPECT_EQ(data.at("runs").at(k).at("rows"), run.rows.size());

    const json& qp = panel(data, "q_p", "q_p");
    expect_values(series_of(qp, name).at("x"), run.column("p_contacts_kPa"), "q_p x");
    expect_values(series_of(qp, name).at("y"), run.column("q_contacts_kPa"), "q_p y");
    expect_values(series_of(panel(data, "strain_p", "strain_p"), name).at("y"), run.column("axial_strain", 100.0),
                  "strain %");
    expect_values(series_of(panel(data, "void_ratio_p", "void_ratio_p"), name).at("y"), run.column("void_ratio"),
                  "void ratio");
    expect_values(series_of(panel(data, "void_ratio_p", "void_ratio_p"), name).at("x"),
                  run.column("p_contacts_kPa"), "void ratio p");
    for (const std::string col : {"w2", "q", "dq_dp"}) {
      const json& s = series_of(panel(data, "w2_q_dqdp_time", col), name);
      expect_values(s.at("x"), run.column("time_s"), col + " t");
      expect_values(s.at("y"), run.column(s.at("y_column").get<std::string>()), col);
    }
    EXPECT_TRUE(series_of(panel(data, "w2_q_dqdp_time", "dq_dp"), name).at("y")[0].is_null());
    for (const std::string col : {"coordination", "a_n", "a_c"})
      expect_values(series_of(panel(data, "micro_time", col), name).at("y"), run.column(col), col);

    // Diamond at the CSD start and cross at the onset (sustained, else first_negative).
    const double p_start = run.at(run.csd_start_row, "p_contacts_kPa"), q_start = run.at(run.csd_start_row, "q_contacts_kPa");
    const double p_on = run.at(run.onset_row, "p_contacts_kPa"), q_on = run.at(run.onset_row, "q_contacts_kPa");
    int diamonds = 0, crosses = 0;
    for (const json& m : qp.at("markers")) {
      if (m.at("run") != name) continue;
      if (m.at("kind") == "csd_start") {
        ++diamonds;
        EXPECT_DOUBLE_EQ(m.at("x").get<double>(), p_start);
        EXPECT_DOUBLE_EQ(m.at("y").get<double>(), q_start);
      } else {
        ++crosses;
        EXPECT_EQ(m.at("kind"), "instability");
        EXPECT_DOUBLE_EQ(m.at("x").get<double>(), p_on);
        EXPECT_DOUBLE_EQ(m.at("y").get<double>(), q_on);
      }
    }
    EXPECT_EQ(diamonds, 1);
    EXPECT_EQ(crosses, 1);
    for (const json& m : panel(data, "strain_p", "strain_p").at("markers")) {
      if (m.at("run") == name && m.at("kind") == "instability") {
        EXPECT_DOUBLE_EQ(m.at("y").get<double>(), 100.0 * run.at(run.onset_row, "axial_strain"));
      }
    }
    spq += p_on * q_on;
    spp += p_on * p_on;

    // Fig 8: (e, eta) at the onset.
    int points = 0;
    for (const json& pt : data.at("figures").at("eta_e_instability").at("points")) {
      if (pt.at("run") != name) continue;
      ++points;
      EXPECT_DOUBLE_EQ(pt.at("x").get<double>(), run.at(run.onset_row, "void_ratio"));
      EXPECT_DOUBLE_EQ(pt.at("y").get<double>(), run.at(run.onset_row, "eta_contacts"));
      EXPECT_EQ(pt.at("criterion"), criteria[k]);
    }
    EXPECT_EQ(points, 1);
  }
  // Instability line through the origin: least squares of q = eta_IL p' through both onsets.
  const json& line = data.at("figures").at("q_p").at("instability_line");
  const double slope = spq / spp;
  EXPECT_NEAR(line.at("slope").get<double>(), slope, 1e-12 * slope);
  EXPECT_EQ(line.at("points").size(), 2u);
  EXPECT_EQ(line.at("x")[0].get<double>(), 0.0);
  EXPECT_EQ(line.at("y")[0].get<double>(), 0.0);
  EXPECT_NEAR(line.at("y")[1].get<double>(), slope * line.at("x")[1].get<double>(), 1e-9);
  std::printf("[plot] eta_IL fitted %.6f, analytic sum(pq)/sum(p^2) %.6f\n", line.at("slope").get<double>(), slope);
}

// A series still being written: old header (no micromechanics), last row cut mid-number.
TEST_F(PlotTest, TruncatedLastLinePlotsTheCompleteRows) {
  const fs::path base = fresh_dir("truncated");
  const fs::path dir = base / "running";
  fs::create_directories(dir);
  const SyntheticRun run = make_run(200.0, 150.0, 0.562);
  const std::string partial = csv_row(run, 0, kOldColumns).substr(0, 40);  // no newline
  write_series(dir, run, kOldColumns, partial);
  const fs::path out = base / "figures";
  const Result r = plot({dir}, out);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("incomplete"), std::string::npos) << r.err;
  const json data = json::parse(read_file(out / "plot-data.json"));
  EXPECT_EQ(data.at("runs")[0].at("rows"), run.rows.size());
  const json& s = series_of(panel(data, "q_p", "q_p"), "running");
  expect_values(s.at("x"), run.column("p_contacts_kPa"), "p");
  expect_values(s.at("y"), run.column("q_contacts_kPa"), "q");
  EXPECT_TRUE(panel(data, "q_p", "q_p").at("markers").empty());  // no summary.json: no markers
  EXPECT_TRUE(data.at("figures").at("q_p").at("instability_line").is_null());
  // No second-order work or dq/dp' columns: that figure is skipped; Fig 7 keeps coordination only.
  EXPECT_TRUE(data.at("skipped").contains("w2_q_dqdp_time"));
  EXPECT_TRUE(data.at("skipped").contains("eta_e_instability"));
  EXPECT_FALSE(fs::exists(out / "w2_q_dqdp_time.png"));
  EXPECT_TRUE(panel(data, "micro_time", "coordination").at("drawn").get<bool>());
  EXPECT_FALSE(panel(data, "micro_time", "a_n").at("drawn").get<bool>());
  EXPECT_GT(fs::file_size(out / "micro_time.png"), 1000u);
}

TEST_F(PlotTest, BadSeriesAreRejectedNamingTheFile) {
  const fs::path base = fresh_dir("bad");
  const SyntheticRun run = make_run(200.0, 120.0, 0.562);
  auto expect_error = [&](const fs::path& dir, const std::string& what) {
    const Result r = plot({dir}, base / (dir.filename().string() + "-figures"));
    EXPECT_NE(r.code, 0) << what;
    EXPECT_NE(r.err.find("error: " + (dir / "series.csv").string()), std::string::npos) << what << ": " << r.err;
    EXPECT_FALSE(fs::exists(base / (dir.filename().string() + "-figures") / "plot-data.json")) << what;
    std::printf("[plot] %s -> %s", what.c_str(), r.err.c_str());
  };

  const fs::path missing = base / "missing";
  fs::create_directories(missing);
  expect_error(missing, "no series.csv");

  const fs::path empty = base / "empty";
  fs::create_directories(empty);
  write_file(empty / "series.csv", "");
  expect_error(empty, "empty series.csv");

  const fs::path no_q = base / "no-q";
  fs::create_directories(no_q);
  std::string text = "time_s,stage,axial_strain,void_ratio,p_contacts_kPa\n0,start,0,0.56,200\n";
  write_file(no_q / "series.csv", text);
  expect_error(no_q, "header without q_contacts_kPa");

  const fs::path malformed = base / "malformed";
  fs::create_directories(malformed);
  std::string rows;
  for (std::size_t c = 0; c < kColumns.size(); ++c) rows += (c ? "," : "") + kColumns[c];
  rows += '\n';
  for (std::size_t r = 0; r < run.rows.size(); ++r) {
    std::string line = csv_row(run, r, kColumns.size());
    if (r == 5) line = line.substr(0, line.rfind(','));  // a field short, in the middle
    rows += line + '\n';
  }
  write_file(malformed / "series.csv", rows);
  expect_error(malformed, "short middle row");
  EXPECT_NE(plot({malformed}, base / "m2").err.find("line 7"), std::string::npos);

  const fs::path not_number = base / "not-number";
  fs::create_directories(not_number);
  const std::string good = csv_row(run, 3, kColumns.size());
  const std::size_t step_begin = good.find(',') + 1, step_end = good.find(',', step_begin);
  const std::string bad = good.substr(0, step_begin) + "abc" + good.substr(step_end);  // step = "abc"
  write_file(not_number / "series.csv", rows.substr(0, rows.find('\n') + 1) + good + '\n' + bad + '\n' + good + '\n');
  expect_error(not_number, "non-numeric field in the middle");

  // Override of the script.
  setenv("GRAINLAB_PLOT_SCRIPT", (base / "no-such-script.py").c_str(), 1);
  const Result r = plot({missing}, base / "override");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("no-such-script.py"), std::string::npos) << r.err;
}

}  // namespace
