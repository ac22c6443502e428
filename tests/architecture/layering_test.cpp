// The architecture as rules over the repository's files (docs/architecture.md):
//  - layers, lowest first: util, geometry, model, contact, walls, integrate, control, engine,
//    measure, io, lab, bench, cli (the folder under src/; lab/triaxial is lab). A file includes
//    headers of its own layer and lower ones only ("folder/..." names the layer);
//  - each CMake library holds the files of its layers and links only lower libraries;
//  - only the engine (src/geometry, src/contact, src/engine, src/walls and their tests) reads
//    the neighbour list's rows: every other reader visits contacts through the contact view;
//  - citations of the physics notes name the repository's file, docs/physics.md, and a section
//    that is a heading there; no file names a path outside the repository.
// Each checker is also run on a small made-up input, so that it is seen to find what it should.
// Expected: no violation at all (the lists printed on failure name file:line).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "support/source_tree.hpp"

using namespace grainlab::test;

namespace {

const std::string kRoot = GRAINLAB_SOURCE_DIR;

// The lab is three storeys: its core (src/lab/*: the stage runner, the protocol, the wing
// interface), the wings (src/lab/triaxial/, src/lab/periodic/: one boundary each, side by side,
// never including each other) and the run of a protocol on the wing it names (src/lab/run/).
const std::vector<std::string> kLayers = {"util",     "geometry", "model",   "contact", "walls", "integrate",
                                          "control",  "engine",   "measure", "io",      "lab",   "lab/wings",
                                          "lab/run",  "study",    "bench",   "cli",     "python"};
const std::vector<std::string> kWings = {"lab/triaxial", "lab/periodic"};

bool is_wing(const std::string& layer) { return std::find(kWings.begin(), kWings.end(), layer) != kWings.end(); }

int layer_rank(const std::string& layer) {
  const auto it = std::find(kLayers.begin(), kLayers.end(), is_wing(layer) ? std::string("lab/wings") : layer);
  return it == kLayers.end() ? -1 : static_cast<int>(it - kLayers.begin());
}

// The layer of a path under src/ (or of an included header): its folder, and for the lab its
// storey: "lab", "lab/run" or the wing ("lab/triaxial").
std::string first_component(const std::string& path) {
  const std::string folder = path.substr(0, path.find('/'));
  if (folder != "lab" || path.find('/') == std::string::npos) return folder;
  const std::string rest = path.substr(4);
  if (rest.find('/') == std::string::npos) return "lab";  // a file of the core
  return "lab/" + rest.substr(0, rest.find('/'));
}

std::string join(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += "  " + l + "\n";
  return s;
}

// Includes of a higher layer (or of a folder that is no layer) in the C++ files under
// root/src, as "src/file:line -> header".
std::vector<std::string> layering_violations(const std::string& root, std::size_t* includes_checked = nullptr) {
  static const std::regex include(R"re(^\s*#\s*include\s*"([^"]+)")re");
  std::vector<std::string> out;
  std::size_t checked = 0;
  for (const TextFile& f : text_files(root, "src")) {
    if (f.path.ends_with(".md") || f.path.ends_with("CMakeLists.txt")) continue;
    const std::string own = first_component(f.path.substr(4));  // after "src/"
    if (layer_rank(own) < 0) {
      out.push_back(f.path + ": folder '" + own + "' is not in the layer order");
      continue;
    }
    std::size_t line_number = 0, start = 0;
    while (start <= f.text.size()) {
      const std::size_t end = std::min(f.text.find('\n', start), f.text.size());
      const std::string line = f.text.substr(start, end - start);
      ++line_number;
      start = end + 1;
      std::smatch m;
      if (!std::regex_search(line, m, include)) continue;
      const std::string header = m[1];
      if (header.find('/') == std::string::npos) continue;  // beside the file: its own layer
      ++checked;
      const int rank = layer_rank(first_component(header));
      const std::string where = f.path + ":" + std::to_string(line_number) + " -> " + header;
      const std::string layer = first_component(header);
      if (rank < 0) out.push_back(where + " (not a layer)");
      else if (rank > layer_rank(own)) out.push_back(where);
      else if (is_wing(own) && is_wing(layer) && layer != own) out.push_back(where + " (another wing)");
    }
  }
  if (includes_checked) *includes_checked = checked;
  return out;
}

void write_source(const std::string& root, const std::string& path, const std::string& text) {
  std::filesystem::create_directories(std::filesystem::path(root + "/" + path).parent_path());
  std::ofstream(root + "/" + path) << text;
}

}  // namespace

TEST(Layering, NoSourceFileIncludesAHigherLayer) {
  std::size_t checked = 0;
  const std::vector<std::string> violations = layering_violations(kRoot, &checked);
  std::printf("  %zu includes of %zu layers checked: %zu violations (expected 0)\n", checked, kLayers.size(),
              violations.size());
  EXPECT_GT(checked, 100u);
  EXPECT_TRUE(violations.empty()) << join(violations);
}

TEST(Layering, CheckerReportsAHigherLayerAndAnUnknownFolder) {
  const std::string root = temp_folder("grainlab-layering-test");
  std::filesystem::remove_all(root + "/src");
  write_source(root, "src/model/good.hpp", "#include \"geometry/vec3.hpp\"\n#include <vector>\n");
  write_source(root, "src/model/bad.hpp", "#pragma once\n// x\n#include \"engine/simulation.hpp\"\n");
  write_source(root, "src/lab/triaxial/wing.hpp", "#include \"measure/contact_stress.hpp\"\n#include \"cli/x.hpp\"\n");
  write_source(root, "src/util/odd.hpp", "  #  include \"thirdparty/x.hpp\"\n");
  // A wing including another wing, or the run above them; the core including a wing.
  write_source(root, "src/lab/periodic/peer.hpp", "#include \"lab/triaxial/x.hpp\"\n#include \"lab/run/y.hpp\"\n");
  write_source(root, "src/lab/core.hpp", "#include \"lab/stage.hpp\"\n#include \"lab/periodic/z.hpp\"\n");
  const std::vector<std::string> expected = {"src/lab/core.hpp:2 -> lab/periodic/z.hpp",
                                             "src/lab/periodic/peer.hpp:1 -> lab/triaxial/x.hpp (another wing)",
                                             "src/lab/periodic/peer.hpp:2 -> lab/run/y.hpp",
                                             "src/lab/triaxial/wing.hpp:2 -> cli/x.hpp",
                                             "src/model/bad.hpp:3 -> engine/simulation.hpp",
                                             "src/util/odd.hpp:1 -> thirdparty/x.hpp (not a layer)"};
  EXPECT_EQ(layering_violations(root), expected);
}

// Each library holds its layers' files (every .cpp under src/ exactly once) and links only
// libraries of lower layers.
TEST(Layering, CMakeLibrariesFollowTheLayers) {
  struct Target {
    std::string name, lowest, highest;  // layers it holds
  };
  const std::vector<Target> targets = {{"grainlab_engine", "util", "engine"}, {"grainlab_measure", "measure", "measure"},
                                       {"grainlab_io", "io", "io"},           {"grainlab_lab", "lab", "lab/run"},
                                       {"grainlab_study", "study", "study"},
                                       {"grainlab_bench", "bench", "bench"},  {"_grainlab", "python", "python"},
                                       {"grainlab", "cli", "cli"}};
  auto target_index = [&](const std::string& name) {
    for (std::size_t t = 0; t < targets.size(); ++t)
      if (targets[t].name == name) return static_cast<int>(t);
    return -1;
  };
  const std::string cmake = read_file(kRoot + "/CMakeLists.txt");
  std::vector<std::string> problems;
  std::map<std::string, int> listed;  // source -> times listed
  static const std::regex target_block(R"((?:add_library|add_executable|pybind11_add_module)\((_?grainlab\w*)\s([^)]*)\))");
  static const std::regex source(R"(src/([\w/]+\.cpp))");
  for (std::sregex_iterator it(cmake.begin(), cmake.end(), target_block), end; it != end; ++it) {
    const int t = target_index((*it)[1]);
    const std::string body = (*it)[2];
    for (std::sregex_iterator s(body.begin(), body.end(), source); s != end; ++s) {
      const std::string file = (*s)[1];
      ++listed["src/" + file];
      const int rank = layer_rank(first_component(file));
      if (t < 0) problems.push_back("src/" + file + " is in " + std::string((*it)[1]) + ", which is no layer library");
      else if (rank < layer_rank(targets[t].lowest) || rank > layer_rank(targets[t].highest))
        problems.push_back("src/" + file + " is in " + targets[t].name);
    }
  }
  for (const TextFile& f : text_files(kRoot, "src"))
    if (f.path.ends_with(".cpp") && listed[f.path] != 1)
      problems.push_back(f.path + " is listed " + std::to_string(listed[f.path]) + " times");
  static const std::regex links(R"(target_link_libraries\((grainlab\w*)\s+(?:PUBLIC|PRIVATE)\s+([^)]*)\))");
  static const std::regex library(R"(grainlab_\w+)");
  std::size_t link_count = 0;
  for (std::sregex_iterator it(cmake.begin(), cmake.end(), links), end; it != end; ++it) {
    const int t = target_index((*it)[1]);
    if (t < 0) continue;  // grainlab_core, tests, fuzzers, benchmarks: above every layer
    const std::string body = (*it)[2];
    for (std::sregex_iterator l(body.begin(), body.end(), library); l != end; ++l) {
      ++link_count;
      // grainlab_core (every library) is for the top: the command, tests, fuzzers, benchmarks.
      const int u = (*l)[0] == "grainlab_core" ? static_cast<int>(targets.size()) - 1 : target_index((*l)[0]);
      const bool top = t == static_cast<int>(targets.size()) - 1;
      if (u < 0 || (u >= t && !(top && (*l)[0] == "grainlab_core")))
        problems.push_back(targets[t].name + " links " + std::string((*l)[0]));
    }
  }
  std::printf("  %zu sources in %zu libraries, %zu links between them: %zu problems (expected 0)\n", listed.size(),
              targets.size(), link_count, problems.size());
  EXPECT_GT(listed.size(), 30u);
  EXPECT_GE(link_count, 5u);
  EXPECT_TRUE(problems.empty()) << join(problems);
}

// ---------------------------------------------------------------------------------------------

namespace {

// The neighbour list's rows and a wall's candidate list, spelled in two pieces so that this
// file does not mention them.
const std::vector<std::string> kRowWords = {std::string("row_") + "start", std::string("candidates") + ".particle"};
const std::vector<std::string> kEngineFolders = {"geometry", "contact", "engine", "walls"};

// Mentions of the rows outside the engine's folders of src/ and tests/, and anywhere in
// bench/ and fuzz/, as "file:line mentions word".
std::vector<std::string> row_readers(const std::string& root, std::size_t* files_checked = nullptr) {
  std::vector<std::string> out;
  std::size_t checked = 0;
  for (const char* top : {"src", "tests", "bench", "fuzz"})
    for (const TextFile& f : text_files(root, top)) {
      const std::string rest = f.path.substr(f.path.find('/') + 1);
      const bool engine = (std::string(top) == "src" || std::string(top) == "tests") &&
                          std::find(kEngineFolders.begin(), kEngineFolders.end(), first_component(rest)) !=
                              kEngineFolders.end();
      if (engine) continue;
      ++checked;
      for (const std::string& word : kRowWords)
        for (std::size_t at = f.text.find(word); at != std::string::npos; at = f.text.find(word, at + 1))
          out.push_back(f.path + ":" + std::to_string(line_of(f.text, at)) + " mentions " + word);
    }
  if (files_checked) *files_checked = checked;
  return out;
}

}  // namespace

TEST(Layering, OnlyTheEngineReadsTheNeighbourListRows) {
  std::size_t checked = 0;
  const std::vector<std::string> readers = row_readers(kRoot, &checked);
  std::printf("  %zu files outside the engine checked: %zu read the rows (expected 0)\n", checked, readers.size());
  EXPECT_GT(checked, 50u);
  EXPECT_TRUE(readers.empty()) << join(readers);
  // The checker on a made-up reader.
  const std::string root = temp_folder("grainlab-rows-test");
  std::filesystem::remove_all(root + "/src");
  write_source(root, "src/measure/reader.cpp", "// ok\nfor (k = nl." + kRowWords[0] + "[i]; ...)\n");
  write_source(root, "src/engine/owner.cpp", "nl." + kRowWords[0] + "\n");
  EXPECT_EQ(row_readers(root), std::vector<std::string>{"src/measure/reader.cpp:2 mentions " + kRowWords[0]});
}


// ---------------------------------------------------------------------------------------------
// Citations of the physics notes, and paths.

namespace {

const std::string kNotes = std::string("physics") + ".md";  // spelled in two pieces: see below

// Section numbers of the notes' headings: "## 1. Hertz–Mindlin contact" -> "1", "### 1.1 ..." -> "1.1".
std::set<std::string> note_sections(const std::string& notes) {
  static const std::regex heading(R"(^#{1,6}\s+(\d+(?:\.\d+)*)\.?\s)");
  std::set<std::string> out;
  std::size_t start = 0;
  while (start < notes.size()) {
    const std::size_t end = std::min(notes.find('\n', start), notes.size());
    const std::string line = notes.substr(start, end - start);
    std::smatch m;
    if (std::regex_search(line, m, heading)) out.insert(m[1]);
    start = end + 1;
  }
  return out;
}

// Every citation of the notes in `files` (but the notes themselves), a mention followed by
// sections ("§1.3", "§1.3–§1.4", "§1, §10 step 2"), must name docs/, or, in a file of docs/, be a
// relative link [notes §N](notes); every section cited must be a heading of the notes.
// Problems as "file:line: ...".
std::vector<std::string> citation_problems(const std::vector<TextFile>& files, const std::set<std::string>& sections,
                                           std::size_t* citations_checked = nullptr) {
  static const std::regex chain(
      R"(^\]?\s*(?://|#)?\s*(§\d+(?:\.\d+)*(?:\s*(?:–|-|,|and)\s*§\d+(?:\.\d+)*)*))");
  static const std::regex number(R"(§(\d+(?:\.\d+)*))");
  std::vector<std::string> out;
  std::size_t checked = 0;
  for (const TextFile& f : files) {
    if (f.path == "docs/" + kNotes) continue;
    const bool in_docs = f.path.starts_with("docs/");
    for (std::size_t at = f.text.find(kNotes); at != std::string::npos; at = f.text.find(kNotes, at + 1)) {
      const std::string where = f.path + ":" + std::to_string(line_of(f.text, at));
      const bool named_in_docs = at >= 5 && f.text.compare(at - 5, 5, "docs/") == 0;
      const bool relative_link = in_docs && at >= 1 && (f.text[at - 1] == '[' || f.text[at - 1] == '(');
      std::smatch m;
      const std::string after = f.text.substr(at + kNotes.size(), 80);
      if (!std::regex_search(after, m, chain)) continue;  // a mention, not a citation
      if (!named_in_docs && !relative_link) out.push_back(where + ": " + kNotes + " without docs/");
      const std::string cited = m[1];
      for (std::sregex_iterator n(cited.begin(), cited.end(), number), end; n != end; ++n, ++checked)
        if (!sections.count((*n)[1])) out.push_back(where + ": §" + std::string((*n)[1]) + " is no heading of the notes");
    }
  }
  if (citations_checked) *citations_checked = checked;
  return out;
}

// Paths that leave the repository: parent steps climbing above its root, a folder named
// "shared", absolute paths into home or work folders (temporary files under /tmp are no
// references). This file spells its made-up examples in pieces, so that it mentions none.
std::vector<std::string> outside_paths(const std::vector<TextFile>& files) {
  static const std::regex climbing(R"((?:\.\./)+[\w.\-/]*)");
  static const std::regex foreign(R"((?:^|[^\w.~-])/(?:work|home|Users|root|mnt)/|\bshared/)");
  std::vector<std::string> out;
  for (const TextFile& f : files) {
    const std::filesystem::path folder = std::filesystem::path("repository") / std::filesystem::path(f.path).parent_path();
    for (std::sregex_iterator it(f.text.begin(), f.text.end(), climbing), end; it != end; ++it) {
      const std::string target = (folder / (*it)[0].str()).lexically_normal().generic_string();
      if (!target.starts_with("repository"))
        out.push_back(f.path + ":" + std::to_string(line_of(f.text, it->position())) + ": " + (*it)[0].str());
    }
    for (std::sregex_iterator it(f.text.begin(), f.text.end(), foreign), end; it != end; ++it)
      out.push_back(f.path + ":" + std::to_string(line_of(f.text, it->position())) + ": " + (*it)[0].str());
  }
  return out;
}

std::vector<TextFile> repository_files() {
  std::vector<TextFile> files;
  for (const char* top : {"src", "tests", "docs", "scripts", "examples", "bench", "fuzz", "README.md", "CMakeLists.txt"})
    for (TextFile& f : text_files(kRoot, top)) files.push_back(std::move(f));
  return files;
}

}  // namespace

TEST(Citations, EveryCitedSectionOfThePhysicsNotesIsAHeadingThere) {
  const std::set<std::string> sections = note_sections(read_file(kRoot + "/docs/" + kNotes));
  std::size_t checked = 0;
  const std::vector<TextFile> files = repository_files();
  const std::vector<std::string> problems = citation_problems(files, sections, &checked);
  std::printf("  %zu headings in docs/%s; %zu cited sections in %zu files: %zu problems (expected 0)\n",
              sections.size(), kNotes.c_str(), checked, files.size(), problems.size());
  EXPECT_TRUE(sections.count("1.1") && sections.count("6.2") && sections.count("10") && sections.count("12.5"));
  EXPECT_GT(checked, 50u);
  EXPECT_TRUE(problems.empty()) << join(problems);
  // The checker on made-up files.
  const std::vector<TextFile> made_up = {
      {"src/a.hpp", "// (docs/" + kNotes + " §1.3–§1.4) and (" + kNotes + " §6.2), " + kNotes + "\n// docs/" + kNotes +
                        " §99.1\n"},
      {"docs/b.md", "see [" + kNotes + " §10](" + kNotes + "), or docs/" + kNotes + " §1, §99 step 2\n"}};
  const std::vector<std::string> expected = {"src/a.hpp:1: " + kNotes + " without docs/",
                                             "src/a.hpp:2: §99.1 is no heading of the notes",
                                             "docs/b.md:1: §99 is no heading of the notes"};
  EXPECT_EQ(citation_problems(made_up, sections), expected);
}

TEST(Citations, NoFileNamesAPathOutsideTheRepository) {
  const std::vector<std::string> problems = outside_paths(repository_files());
  std::printf("  %zu paths outside the repository (expected 0)\n", problems.size());
  EXPECT_TRUE(problems.empty()) << join(problems);
  const std::string up = "..", shared = std::string("sha") + "red/", home = std::string("/ho") + "me/";
  const std::string climb = up + "/" + up + "/" + shared + "b";
  const std::vector<TextFile> made_up = {{"docs/a.md", "[x](" + up + "/README.md) and " + climb + "\n"},
                                         {"src/b.cpp", "\"" + home + "someone/data\" /tmp/ok\n"}};
  const std::vector<std::string> expected = {"docs/a.md:1: " + climb, "docs/a.md:1: " + shared,
                                             "src/b.cpp:1: \"" + home};
  EXPECT_EQ(outside_paths(made_up), expected);
}
