#pragma once
// Files of a scene run: manifest.json, series.csv, particles.csv, contacts.csv, walls.csv.
#include <cstdio>
#include <memory>
#include <string>

#include "io/scene_loader.hpp"

namespace grainlab {

// A CSV file written row by row; throws std::runtime_error naming the path on any I/O error.
class CsvWriter {
 public:
  CsvWriter(const std::string& path, const std::string& header);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  void row(const std::string& line);
  void flush();

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
};

class SceneOutput {
 public:
  SceneOutput(const Scene& scene, const std::string& directory);
  void write(const Simulation& sim);  // one snapshot at the current step
  void finish(const Simulation& sim, double wall_clock_seconds);

 private:
  const Scene& scene_;
  std::string directory_;
  std::unique_ptr<CsvWriter> series_, particles_, contacts_, walls_;
};

}  // namespace grainlab
