#include "lab/series_columns.hpp"

#include <fmt/format.h>
#include <stdexcept>

namespace grainlab {

std::string series_header_of(const SeriesColumns& columns) {
  std::string out;
  for (const SeriesColumn* c : columns) {
    if (!out.empty()) out += ',';
    out += c->name;
  }
  return out;
}

void SeriesRowWriter::next(const SeriesColumn& column, ColumnFormat as) {
  if (index_ >= columns_.size() || columns_[index_] != &column)
    throw std::logic_error(fmt::format("series row: column '{}' put at position {}, where the list has '{}'",
                                       column.name, index_, index_ < columns_.size() ? columns_[index_]->name : "none"));
  const bool numeric = as != ColumnFormat::text, integer = as == ColumnFormat::integer;
  if ((column.format == ColumnFormat::text) == numeric || (column.format == ColumnFormat::integer) != integer)
    throw std::logic_error(fmt::format("series row: column '{}' given a value of the wrong kind", column.name));
  if (index_++ > 0) row_ += ',';
}

SeriesRowWriter& SeriesRowWriter::put(const SeriesColumn& c, double v) {
  next(c, ColumnFormat::fixed6);
  switch (c.format) {
    case ColumnFormat::fixed5: row_ += fmt::format("{:.5f}", v); break;
    case ColumnFormat::fixed6: row_ += fmt::format("{:.6f}", v); break;
    case ColumnFormat::scientific6: row_ += fmt::format("{:.6e}", v); break;
    case ColumnFormat::scientific9: row_ += fmt::format("{:.9e}", v); break;
    default: break;  // refused by next()
  }
  return *this;
}

SeriesRowWriter& SeriesRowWriter::put(const SeriesColumn& c, std::uint64_t v) {
  next(c, ColumnFormat::integer);
  row_ += fmt::format("{}", v);
  return *this;
}

SeriesRowWriter& SeriesRowWriter::put(const SeriesColumn& c, const std::string& text) {
  next(c, ColumnFormat::text);
  row_ += text;
  return *this;
}

std::string SeriesRowWriter::finish() const {
  if (index_ != columns_.size())
    throw std::logic_error(fmt::format("series row: {} of {} columns written (next: '{}')", index_, columns_.size(),
                                       columns_[index_]->name));
  return row_;
}

namespace series {
using F = ColumnFormat;
const SeriesColumn time{"time_s", "s", F::scientific9, "model time"};
const SeriesColumn step{"step", "-", F::integer, "model step"};
const SeriesColumn stage{"stage", "-", F::text, "the stage's name ('start' for the row before the first stage)"};
const SeriesColumn stage_index{"stage_index", "-", F::integer, "the stage's number, from 1 (0: before the first)"};
const SeriesColumn axial_strain{"axial_strain", "-", F::scientific9,
                                "axial strain since the start of the protocol's stages, compression + (physics §5.2)"};
const SeriesColumn volumetric_strain{"volumetric_strain", "-", F::scientific9,
                                     "volumetric strain since the start of the protocol's stages, compression +"};
const SeriesColumn stage_axial_strain{"stage_axial_strain", "-", F::scientific9,
                                      "axial strain since the start of the stage, compression +"};
const SeriesColumn void_ratio{"void_ratio", "-", F::fixed6,
                              "void ratio V/V_s - 1 of the chamber (between the walls) or of the cell (physics §5.3)"};
const SeriesColumn sxx{"sxx_contacts_kPa", "kPa", F::fixed6,
                       "contact stress (1/V) sum f_i l_j, particle-particle contacts (Love-Weber; physics §5.1): xx"};
const SeriesColumn syy{"syy_contacts_kPa", "kPa", F::fixed6, "contact stress: yy"};
const SeriesColumn szz{"szz_contacts_kPa", "kPa", F::fixed6, "contact stress: zz (axial)"};
const SeriesColumn sxy{"sxy_contacts_kPa", "kPa", F::fixed6, "contact stress: xy"};
const SeriesColumn sxz{"sxz_contacts_kPa", "kPa", F::fixed6, "contact stress: xz"};
const SeriesColumn syz{"syz_contacts_kPa", "kPa", F::fixed6, "contact stress: yz"};
const SeriesColumn p_contacts{"p_contacts_kPa", "kPa", F::fixed6, "p' of the contact stress"};
const SeriesColumn q_contacts{"q_contacts_kPa", "kPa", F::fixed6, "q = sigma_zz - (sigma_xx + sigma_yy)/2 of the contact stress"};
const SeriesColumn eta_contacts{"eta_contacts", "-", F::fixed6, "q/p' of the contact stress"};
const SeriesColumn unbalanced_force_ratio{"unbalanced_force_ratio", "-", F::scientific6,
                                          "mean |resultant| / mean contact normal force (PFC)"};
const SeriesColumn kinetic_energy{"kinetic_energy_J", "J", F::scientific6, "translational and rotational kinetic energy"};
const SeriesColumn time_step{"time_step_s", "s", F::scientific6, "the time step"};
const SeriesColumn inertial_number{"inertial_number", "-", F::scientific6,
                                   "I = eps_dot d sqrt(rho/p') (MiDi 2004), the larger of the measured and the "
                                   "prescribed strain rate, the boundary's p'"};
const SeriesColumn coordination{"coordination", "-", F::fixed5, "Z = 2 N_c / N_p, particle-particle contacts (physics §5.4)"};
const SeriesColumn particle_contacts{"particle_contacts", "-", F::integer, "N_c, touching particle-particle contacts"};
const SeriesColumn coordination_mechanical{"coordination_mechanical", "-", F::fixed5,
                                           "Z_m without rattlers (Thornton 2000; physics §5.4)"};
const SeriesColumn fabric_deviatoric{"fabric_deviatoric", "-", F::fixed6, "Phi_1 - Phi_3 of the Satake fabric (physics §7)"};
const SeriesColumn a_c{"a_c", "-", F::fixed6, "the paper's contact-normal anisotropy (physics §7.2)"};
const SeriesColumn a_c_invariant{"a_c_invariant", "-", F::fixed6, "contact-normal anisotropy, the invariant form (physics §7.2)"};
const SeriesColumn a_n{"a_n", "-", F::fixed6, "normal-force anisotropy (physics §7)"};
const SeriesColumn a_t{"a_t", "-", F::fixed6, "tangential-force anisotropy (physics §7)"};
const SeriesColumn w2_particle_scale{"w2_particle_scale_J", "J", F::scientific6,
                                     "W2^P over the window since the previous row (Nicot et al. 2012; physics §6.2)"};
const SeriesColumn w2_normalized{"w2_normalized", "-", F::scientific6,
                                 "W2^P / (sum |df||dl| + sum |df^p||dx^p|), in [-1, 1]"};
const SeriesColumn w2_negative_fraction{"w2_negative_fraction", "-", F::fixed6, "fraction of contacts with df.dl < 0"};
const SeriesColumn w2_contact_term{"w2_contact_term_J", "J", F::scientific6, "W2^P's contact term sum df^c . dl^c"};
const SeriesColumn w2_particle_term{"w2_particle_term_J", "J", F::scientific6, "W2^P's particle term sum df^p . dx^p"};
const SeriesColumn d2w_macro{"d2W_macro_Pa", "Pa", F::scientific6,
                             "d2W = dsigma : deps over the window, contact stress and boundary strains (physics §5.2)"};
const SeriesColumn dq_dp{"dq_dp", "-", F::scientific6, "dq/dp' over the window, contact stress"};
const SeriesColumn w2_window_steps{"w2_window_steps", "-", F::integer, "steps of the window (0: the first row)"};
}  // namespace series

}  // namespace grainlab
