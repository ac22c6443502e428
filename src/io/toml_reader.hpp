#pragma once
// Typed, range-checked reading of TOML tables with file/line/key in every error, and
// rejection of unknown keys with a "did you mean" hint.
#include <array>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "geometry/vec3.hpp"

namespace grainlab {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The most OpenMP threads an input may ask for.
inline constexpr std::int64_t kMaxThreads = 4096;

// Edit distance, for "did you mean" hints.
std::size_t edit_distance(const std::string& a, const std::string& b);

class TableReader {
 public:
  // `path` is the dotted key path of this table ("" for the root, "particles[3]" ...).
  TableReader(const toml::table& table, std::string file, std::string path);

  bool has(const std::string& key) const;
  double number(const std::string& key);                       // required
  double number(const std::string& key, double fallback);      // optional
  std::int64_t integer(const std::string& key);
  std::int64_t integer(const std::string& key, std::int64_t fallback);
  // Integers in [lo, hi]: a value outside is refused, never truncated.
  std::int64_t integer_in(const std::string& key, std::int64_t lo, std::int64_t hi);
  std::int64_t integer_in(const std::string& key, std::int64_t fallback, std::int64_t lo, std::int64_t hi);
  bool boolean(const std::string& key, bool fallback);
  std::string string(const std::string& key);
  std::string string(const std::string& key, const std::string& fallback);
  // A name written into CSV files (stage, wall and material names): letters, digits, '-', '_',
  // '.' and spaces only, not empty.
  std::string label(const std::string& key);
  std::string label(const std::string& key, const std::string& fallback);
  Vec3 vec3(const std::string& key);
  Vec3 vec3(const std::string& key, const Vec3& fallback);
  std::vector<double> numbers(const std::string& key);
  // A choice among named options (enum-like).
  std::string choice(const std::string& key, const std::vector<std::string>& options, const std::string& fallback);
  // Sub-table and array of sub-tables.
  std::optional<TableReader> table(const std::string& key);
  std::vector<TableReader> tables(const std::string& key);

  // Range checks on a value already read; they report the key's location.
  void require_positive(const std::string& key, double value) const;
  void require_non_negative(const std::string& key, double value) const;
  void require_range(const std::string& key, double value, double lo, double hi, bool lo_open, bool hi_open) const;

  // Error at this key (or at the table if the key is absent).
  [[noreturn]] void fail(const std::string& key, const std::string& reason) const;
  // Rejects every key of the table that was never read.
  void reject_unknown_keys() const;

  const std::string& file() const { return file_; }
  // The table itself (for readers that pass parts of it on, e.g. studies), and a key marked
  // as read by such a reader.
  const toml::table& raw() const { return *table_; }
  void mark_used(const std::string& key) { read_.insert(key); }
  // "file:line" of the key (of the table if the key is absent), as errors name it.
  std::string location(const std::string& key) const { return where(table_->get(key)); }
  std::string key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

 private:
  const toml::node* get(const std::string& key);
  std::string where(const toml::node* node) const;
  const toml::table* table_;
  std::string file_, path_;
  std::set<std::string> read_;
};

// Why `name` cannot be a label ("" if it can): see TableReader::label.
std::string label_problem(const std::string& name);

// Parses a TOML file; syntax errors become ConfigError with file:line:column, and so do a
// missing or unreadable file, a directory and an empty file.
toml::table parse_toml_file(const std::string& file);

}  // namespace grainlab
