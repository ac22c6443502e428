// The series.csv columns (lab/series_columns.hpp): each declared once, both wings' headers are
// their lists, a row writer refuses a value out of its list's order or a row with a column
// missing, and docs/protocol-reference.md's column table is the declarations' own (names, units,
// wings, meanings), so the docs cannot drift from the code.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <map>
#include <set>
#include <string>

#include "lab/periodic/cell_wing.hpp"
#include "lab/triaxial/triaxial_wing.hpp"
#include "support/files.hpp"

using namespace grainlab;

namespace {

// The docs' table as the declarations make it: the cylinder's columns in its order, then the
// cell's own ones.
std::string expected_table() {
  std::vector<const SeriesColumn*> all;
  std::map<const SeriesColumn*, std::string> wings;
  for (const auto& [list, wing] : {std::pair<const SeriesColumns*, const char*>{&triaxial_series_columns(), "cylinder"},
                                   {&cell_series_columns(), "cell"}})
    for (const SeriesColumn* c : *list) {
      if (!wings.count(c)) all.push_back(c);
      wings[c] += wings[c].empty() ? wing : std::string(", ") + wing;
    }
  std::string out = "| column | unit | in | meaning |\n|---|---|---|---|\n";
  for (const SeriesColumn* c : all)
    out += fmt::format("| `{}` | {} | {} | {} |\n", c->name, c->unit, wings[c], c->meaning);
  return out;
}

}  // namespace

TEST(SeriesColumns, EachWingsHeaderIsItsListOfUniqueColumns) {
  for (const SeriesColumns* list : {&triaxial_series_columns(), &cell_series_columns()}) {
    std::set<std::string> names;
    for (const SeriesColumn* c : *list) EXPECT_TRUE(names.insert(c->name).second) << c->name << " twice";
  }
  ProtocolSpec spec;
  EXPECT_EQ(TriaxialWing(spec).series_header(), series_header_of(triaxial_series_columns()));
  EXPECT_EQ(PeriodicCellWing(spec).series_header(), series_header_of(cell_series_columns()));
  EXPECT_EQ(triaxial_series_columns().size(), 54u);
  EXPECT_EQ(cell_series_columns().size(), 45u);
}

TEST(SeriesColumns, TheRowWriterRefusesAValueOutOfOrderOrAMissingColumn) {
  const SeriesColumns list = {&series::time, &series::step, &series::stage};
  SeriesRowWriter ok(list);
  ok.put(series::time, 1.5e-3).put(series::step, std::uint64_t{42}).put(series::stage, std::string("csd"));
  EXPECT_EQ(ok.finish(), "1.500000000e-03,42,csd");
  SeriesRowWriter swapped(list);
  EXPECT_THROW(swapped.put(series::step, std::uint64_t{1}), std::logic_error);
  SeriesRowWriter wrong_kind(list);
  EXPECT_THROW(wrong_kind.put(series::time, std::uint64_t{1}), std::logic_error);
  SeriesRowWriter short_row(list);
  short_row.put(series::time, 0.0);
  EXPECT_THROW(short_row.finish(), std::logic_error);
}

TEST(SeriesColumns, TheDocsTableIsTheDeclarations) {
  const std::string docs = grainlab::test::read_file(std::string(GRAINLAB_SOURCE_DIR) + "/docs/protocol-reference.md");
  const std::string table = expected_table();
  EXPECT_NE(docs.find(table), std::string::npos)
      << "docs/protocol-reference.md lacks the series.csv column table of the declarations; it should read:\n"
      << table;
}
