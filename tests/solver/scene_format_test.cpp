// The settings tables (solver/scene/scene.cpp: "solver", "camera"; shapes.cpp: "box",
// "sphere", "torus") are the one source of the docs' tables and the fuzz dictionary's keys:
// these tests fail when docs/scene-format.md or tests/fuzz/scene.dict drift from them. To
// regenerate both after changing a table:
//   RADIOSITY_UPDATE_FORMAT=1 ./build/tests/solver_tests --gtest_filter='SceneFormat.*'
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "scene/scene.h"

namespace rad {
namespace {

const std::string kRoot = std::string(RADIOSITY_SCENES_DIR) + "/..";

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The lines between `begin` and `end` in the file must be `expected`. With RADIOSITY_UPDATE_FORMAT
// set they are rewritten instead, so regenerating is running this test.
void expectGenerated(const std::string& file, const std::string& begin, const std::string& end,
                     const std::string& expected) {
  const std::string path = kRoot + "/" + file;
  std::string text = readFile(path);
  size_t from = text.find(begin + "\n"), to = text.find(end + "\n");
  ASSERT_NE(from, std::string::npos) << file << " lacks the line: " << begin;
  ASSERT_NE(to, std::string::npos) << file << " lacks the line: " << end;
  ASSERT_LT(from, to) << file;
  from += begin.size() + 1;
  if (std::getenv("RADIOSITY_UPDATE_FORMAT")) {
    text.replace(from, to - from, expected);
    std::ofstream(path, std::ios::binary) << text;
    return;
  }
  EXPECT_EQ(text.substr(from, to - from), expected)
      << file << " has drifted from the settings tables; regenerate it with\n"
      << "  RADIOSITY_UPDATE_FORMAT=1 ./build/tests/solver_tests --gtest_filter='SceneFormat.*'";
}

std::string cells(const std::vector<std::string>& columns) {
  std::string row = "|";
  for (const std::string& c : columns) row += " " + c + " |";
  return row + "\n";
}

std::string code(const std::string& key) { return "`" + key + "`"; }

std::string keyTable(const std::vector<SettingDoc>& docs) {
  std::string table = cells({"key", "type", "units", "range", "default", "meaning"}) +
                      "|-----|------|-------|-------|---------|---------|\n";
  for (const SettingDoc& s : docs) table += cells({code(s.key), s.type, s.unit, s.range, s.defaultValue, s.meaning});
  return table;
}

TEST(SceneFormat, DocsSolverTableIsTheSettingsTable) {
  expectGenerated("docs/scene-format.md", "<!-- begin generated: solver settings (solver/scene/scene.cpp) -->",
                  "<!-- end generated: solver settings -->", keyTable(solverSettingDocs()));
}

TEST(SceneFormat, DocsCameraTableIsTheSettingsTable) {
  expectGenerated("docs/scene-format.md", "<!-- begin generated: camera settings (solver/scene/scene.cpp) -->",
                  "<!-- end generated: camera settings -->", keyTable(cameraSettingDocs()));
}

TEST(SceneFormat, DocsLightTableIsTheSettingsTable) {
  expectGenerated("docs/scene-format.md", "<!-- begin generated: light settings (solver/scene/lights.cpp) -->",
                  "<!-- end generated: light settings -->", keyTable(lightSettingDocs()));
}

TEST(SceneFormat, DocsShapeTableIsTheSettingsTable) {
  std::string table = cells({"shape", "key", "type", "range", "default", "meaning"}) +
                      "|-------|-----|------|-------|---------|---------|\n";
  for (const SettingDoc& s : shapeSettingDocs()) {
    size_t dot = s.key.find('.');
    table += cells({code(s.key.substr(0, dot)), code(s.key.substr(dot + 1)), s.type, s.range, s.defaultValue,
                    s.meaning});
  }
  expectGenerated("docs/scene-format.md", "<!-- begin generated: shape settings (solver/scene/shapes.cpp) -->",
                  "<!-- end generated: shape settings -->", table);
}

// Every key of a dotted path ("raycast.shadow_rays": raycast, shadow_rays) and every choice of
// a string setting, once, as libFuzzer's -dict reads them ("\"key\"").
TEST(SceneFormat, FuzzDictionaryHasEveryTableKeyAndChoice) {
  std::vector<std::string> words;
  auto add = [&](const std::string& w) {
    if (std::find(words.begin(), words.end(), w) == words.end()) words.push_back(w);
  };
  for (const auto& docs : {solverSettingDocs(), cameraSettingDocs(), shapeSettingDocs(), lightSettingDocs()})
    for (const SettingDoc& s : docs) {
      for (size_t start = 0; start <= s.key.size();) {
        size_t dot = std::min(s.key.find('.', start), s.key.size());
        add(s.key.substr(start, dot - start));
        start = dot + 1;
      }
      for (const std::string& v : s.values) add(v);
    }
  std::string block;
  for (const std::string& w : words) block += "\"\\\"" + w + "\\\"\"\n";
  expectGenerated("tests/fuzz/scene.dict", "# begin generated: settings tables (solver/scene/scene.cpp, shapes.cpp)",
                  "# end generated: settings tables", block);

  // The hand-written rest (top level, materials, surfaces, camera, transforms) repeats none.
  std::istringstream lines(readFile(kRoot + "/tests/fuzz/scene.dict"));
  std::set<std::string> seen;
  for (std::string line; std::getline(lines, line);)
    if (!line.empty() && line[0] != '#') {
      EXPECT_TRUE(seen.insert(line).second) << "repeated in scene.dict: " << line;
    }
}

}  // namespace
}  // namespace rad
