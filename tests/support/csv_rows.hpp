#pragma once
// A CSV file of the run directory (series.csv, cycles.csv) as rows keyed by the header's names,
// for the tests that check its columns.
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace grainlab::test {

using CsvRow = std::map<std::string, std::string>;

inline std::vector<CsvRow> read_csv_rows(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream h(line);
  for (std::string name; std::getline(h, name, ',');) header.push_back(name);
  std::vector<CsvRow> rows;
  while (std::getline(in, line)) {
    std::stringstream fields(line);
    CsvRow row;
    std::size_t k = 0;
    for (std::string value; std::getline(fields, value, ',') && k < header.size(); ++k) row[header[k]] = value;
    rows.push_back(row);
  }
  return rows;
}

inline double number(const CsvRow& r, const std::string& key) { return std::stod(r.at(key)); }

}  // namespace grainlab::test
