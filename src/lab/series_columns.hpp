#pragma once
// The columns of series.csv, each declared once: its name (unit in the suffix), unit, number
// format and what it is, with its source. A wing lists the columns of its rows in their order
// (the header is that list) and writes each row through a SeriesRowWriter, which checks every
// value against the list. docs/protocol-reference.md "series.csv columns" is this table
// (tests/lab/series_columns_test.cpp holds them together).
#include <cstdint>
#include <string>
#include <vector>

namespace grainlab {

enum class ColumnFormat { integer, text, fixed5, fixed6, scientific6, scientific9 };

struct SeriesColumn {
  const char* name;
  const char* unit;  // "-" for a number without unit
  ColumnFormat format;
  const char* meaning;
};

using SeriesColumns = std::vector<const SeriesColumn*>;

std::string series_header_of(const SeriesColumns& columns);

// One row: the values put in the list's order; finish() refuses a row that misses a column.
class SeriesRowWriter {
 public:
  explicit SeriesRowWriter(const SeriesColumns& columns) : columns_(columns) {}
  SeriesRowWriter& put(const SeriesColumn& column, double value);
  SeriesRowWriter& put(const SeriesColumn& column, std::uint64_t value);
  SeriesRowWriter& put(const SeriesColumn& column, const std::string& text);
  std::string finish() const;

 private:
  void next(const SeriesColumn& column, ColumnFormat as);
  const SeriesColumns& columns_;
  std::size_t index_ = 0;
  std::string row_;
};

// The columns both wings write (lab/series_columns.cpp).
namespace series {
extern const SeriesColumn time, step, stage, stage_index, axial_strain, volumetric_strain, stage_axial_strain,
    void_ratio, sxx, syy, szz, sxy, sxz, syz, p_contacts, q_contacts, eta_contacts, unbalanced_force_ratio,
    kinetic_energy, time_step, inertial_number, coordination, particle_contacts, coordination_mechanical,
    fabric_deviatoric, a_c, a_c_invariant, a_n, a_t, w2_particle_scale, w2_normalized, w2_negative_fraction,
    w2_contact_term, w2_particle_term, d2w_macro, dq_dp, w2_window_steps;
}  // namespace series

}  // namespace grainlab
