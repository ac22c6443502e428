#pragma once
// Files of a scene run: manifest.json, series.csv, particles.csv, contacts.csv, walls.csv.
#include <cstdio>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "io/scene_loader.hpp"

namespace grainlab {

// A CSV file written row by row; throws std::runtime_error naming the path on any I/O error.
class CsvWriter {
 public:
  CsvWriter(const std::string& path, const std::string& header);
  // Continue an existing file after its first `keep_bytes` bytes (later rows are discarded).
  static std::unique_ptr<CsvWriter> resume(const std::string& path, std::uint64_t keep_bytes);
  std::uint64_t bytes_written();  // flushes, then the file size
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  void row(const std::string& line);
  void flush();

 private:
  std::string path_;
  CsvWriter() = default;
  std::FILE* file_ = nullptr;
};

// The manifest fields every run shares: program, version, command, the input file echoed,
// time step, threads, particles, steps.
nlohmann::json manifest_base(const std::string& input_file, const Simulation& sim);
// Writes pretty JSON; throws std::runtime_error naming the path on failure.
void write_json(const std::string& path, const nlohmann::json& value);
// Writes `text` to `path` atomically (a temporary file renamed over the old one).
void write_text_file(const std::string& path, const std::string& text);

class SceneOutput {
 public:
  SceneOutput(const Scene& scene, const std::string& directory);
  void write(const Simulation& sim);  // one snapshot at the current step
  // Flushes every file and writes manifest.json (with the signal when a run was interrupted).
  void finish(const Simulation& sim, double wall_clock_seconds, int interrupted_by_signal = 0);

 private:
  const Scene& scene_;
  std::string directory_;
  std::unique_ptr<CsvWriter> series_, particles_, contacts_, walls_;
};

}  // namespace grainlab
