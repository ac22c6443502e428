#include "io/toml_reader.hpp"

#include "io/input_file.hpp"
#include "util/value_checks.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>

namespace grainlab {

namespace {
const char* type_name(const toml::node& n) {
  if (n.is_string()) return "a string";
  if (n.is_boolean()) return "a boolean";
  if (n.is_array()) return "an array";
  if (n.is_table()) return "a table";
  if (n.is_date() || n.is_time() || n.is_date_time()) return "a date/time";
  return "a number";
}
}  // namespace

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string label_problem(const std::string& name) {
  if (name.empty()) return "must not be empty";
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_' ||
                    c == '.' || c == ' ';
    if (!ok)
      return fmt::format("\"{}\" may use only letters, digits, '-', '_', '.' and spaces (it goes into CSV files)", name);
  }
  return "";
}

toml::table parse_toml_file(const std::string& file) {
  std::error_code ec;
  const auto status = std::filesystem::status(file, ec);
  if (!std::filesystem::exists(status)) throw ConfigError(fmt::format("{}: no such file", file));
  if (std::filesystem::is_directory(status))
    throw ConfigError(fmt::format("{}: is a directory, not an input file (give the TOML file)", file));
  if (const std::string why = input_file_problem(file); !why.empty()) throw ConfigError(fmt::format("{}: {}", file, why));
  {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw ConfigError(fmt::format("{}: cannot read the file: {}", file, std::strerror(errno)));
    bool blank = true;
    for (char c; blank && in.get(c);) blank = c == ' ' || c == '\t' || c == '\n' || c == '\r';
    if (blank) throw ConfigError(fmt::format("{}: the file is empty", file));
  }
  try {
    return toml::parse_file(file);
  } catch (const toml::parse_error& e) {
    const auto& src = e.source();
    throw ConfigError(fmt::format("{}:{}:{}: TOML syntax error: {}", file, src.begin.line, src.begin.column,
                                  e.description()));
  }
}

TableReader::TableReader(const toml::table& table, std::string file, std::string path)
    : table_(&table), file_(std::move(file)), path_(std::move(path)) {}

std::string TableReader::where(const toml::node* node) const {
  const toml::source_region& src = node ? node->source() : table_->source();
  if (src.begin.line == 0) return file_;
  return fmt::format("{}:{}", file_, src.begin.line);
}

void TableReader::fail(const std::string& key, const std::string& reason) const {
  const toml::node* node = table_->get(key);
  throw ConfigError(fmt::format("{}: key '{}': {}", where(node), key_path(key), reason));
}

bool TableReader::has(const std::string& key) const { return table_->contains(key); }

const toml::node* TableReader::get(const std::string& key) {
  read_.insert(key);
  return table_->get(key);
}

double TableReader::number(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) fail(key, "missing required key");
  if (auto v = n->value<double>(); v && (n->is_floating_point() || n->is_integer())) {
    if (!std::isfinite(*v)) fail(key, "must be a finite number");
    return *v;
  }
  fail(key, fmt::format("must be a number (got {})", type_name(*n)));
}

double TableReader::number(const std::string& key, double fallback) { return has(key) ? number(key) : (read_.insert(key), fallback); }

std::int64_t TableReader::integer(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) fail(key, "missing required key");
  if (!n->is_integer()) fail(key, "must be an integer");
  return *n->value<std::int64_t>();
}

std::int64_t TableReader::integer(const std::string& key, std::int64_t fallback) {
  return has(key) ? integer(key) : (read_.insert(key), fallback);
}

std::int64_t TableReader::integer_in(const std::string& key, std::int64_t lo, std::int64_t hi) {
  const std::int64_t v = integer(key);
  if (v < lo || v > hi) fail(key, fmt::format("must be an integer in [{}, {}] (got {})", lo, hi, v));
  return v;
}

std::int64_t TableReader::integer_in(const std::string& key, std::int64_t fallback, std::int64_t lo, std::int64_t hi) {
  return has(key) ? integer_in(key, lo, hi) : (read_.insert(key), fallback);
}

std::string TableReader::label(const std::string& key) {
  const std::string v = string(key);
  if (const std::string why = label_problem(v); !why.empty()) fail(key, why);
  return v;
}

std::string TableReader::label(const std::string& key, const std::string& fallback) {
  return has(key) ? label(key) : (read_.insert(key), fallback);
}

bool TableReader::boolean(const std::string& key, bool fallback) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  if (!n->is_boolean()) fail(key, "must be true or false");
  return *n->value<bool>();
}

std::string TableReader::string(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) fail(key, "missing required key");
  if (!n->is_string()) fail(key, "must be a string");
  return *n->value<std::string>();
}

std::string TableReader::string(const std::string& key, const std::string& fallback) {
  return has(key) ? string(key) : (read_.insert(key), fallback);
}

std::vector<double> TableReader::numbers(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) fail(key, "missing required key");
  const toml::array* a = n->as_array();
  if (!a) fail(key, "must be an array of numbers");
  std::vector<double> out;
  for (const toml::node& e : *a) {
    auto v = e.value<double>();
    if (!v || !(e.is_floating_point() || e.is_integer()) || !std::isfinite(*v)) fail(key, "must be an array of finite numbers");
    out.push_back(*v);
  }
  return out;
}

Vec3 TableReader::vec3(const std::string& key) {
  const std::vector<double> v = numbers(key);
  if (v.size() != 3) fail(key, fmt::format("must have 3 components [x, y, z] (got {})", v.size()));
  return {v[0], v[1], v[2]};
}

Vec3 TableReader::vec3(const std::string& key, const Vec3& fallback) {
  return has(key) ? vec3(key) : (read_.insert(key), fallback);
}

std::string TableReader::choice(const std::string& key, const std::vector<std::string>& options,
                                const std::string& fallback) {
  const std::string v = string(key, fallback);
  if (std::find(options.begin(), options.end(), v) == options.end()) {
    std::string list;
    for (const auto& o : options) list += (list.empty() ? "" : ", ") + ("\"" + o + "\"");
    fail(key, fmt::format("unknown value \"{}\"; expected one of {}", v, list));
  }
  return v;
}

std::optional<TableReader> TableReader::table(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (!n->is_table()) fail(key, "must be a table");
  return TableReader(*n->as_table(), file_, key_path(key));
}

std::vector<TableReader> TableReader::tables(const std::string& key) {
  const toml::node* n = get(key);
  std::vector<TableReader> out;
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) fail(key, fmt::format("must be an array of tables ([[{}]])", key));
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::table* t = (*a)[i].as_table();
    if (!t) fail(key, fmt::format("element {} must be a table", i));
    out.emplace_back(*t, file_, fmt::format("{}[{}]", key_path(key), i));
  }
  return out;
}

void TableReader::require_positive(const std::string& key, double value) const {
  if (const std::string why = positive_problem(value); !why.empty()) fail(key, why);
}

void TableReader::require_non_negative(const std::string& key, double value) const {
  if (const std::string why = non_negative_problem(value); !why.empty()) fail(key, why);
}

void TableReader::require_range(const std::string& key, double value, double lo, double hi, bool lo_open,
                                bool hi_open) const {
  if (const std::string why = range_problem(value, lo, hi, lo_open, hi_open); !why.empty()) fail(key, why);
}

void TableReader::reject_unknown_keys() const {
  for (const auto& [k, node] : *table_) {
    const std::string key(k.str());
    if (read_.count(key)) continue;
    std::string best;
    std::size_t best_distance = 3;
    for (const auto& known : read_) {
      const std::size_t d = edit_distance(key, known);
      if (d < best_distance) best_distance = d, best = known;
    }
    const std::string hint = best.empty() ? "" : fmt::format(" (did you mean '{}'?)", best);
    throw ConfigError(fmt::format("{}: key '{}': unknown key{}", where(&node), key_path(key), hint));
  }
}

}  // namespace grainlab
