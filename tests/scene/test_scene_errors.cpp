// Tests of the scene loader's error paths: exact messages and locations, --set overrides,
// mangled input that must never escape as anything but InputError, and the malformed scenes in
// tests/bad_inputs/, each of which must fail with the message (and location) in its first lines.
// Suites are named scene_* so that `ctest -R scene` selects them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "scene_fixtures.h"

using namespace scene_test;

TEST(scene_messages, exact_text_and_locations) {
  // Lines: 1 [[materials]], ..., 6 blank, 7 [[bodies]], 8 name, 9 material, 10 thicknes.
  const std::string text =
      "[[materials]]\nname = \"m\"\nE = 1e9\nnu = 0.1\nrho = 1000\n\n[[bodies]]\nname = \"b\"\n"
      "material = \"m\"\nthicknes = 1\n";
  EXPECT_EQ(error_of(text),
            "test.toml:10:1: bodies[0].thicknes: unknown key (did you mean 'thickness'? allowed: "
            "name, material, thickness, plane, order, mass, geometry)");
  const std::string beam = "\n\n\n" + with(with(text, "thicknes = 1", "thickness = -1"),
                                           "name = \"b\"\n", "name = \"b\"\n\n\n");
  EXPECT_EQ(error_of(beam), "test.toml:15:13: bodies[0].thickness: must be > 0 (got -1, unit m)");
  EXPECT_EQ(
      error_of(with(kMinimal, "material = \"m\"", "material = \"m\"\nplane = \"stres\"")),
      "test.toml:11:9: bodies[0].plane: must be one of \"stress\", \"strain\" (got \"stres\")");
  // A missing required key points at its table: here the [bodies.geometry] header.
  EXPECT_EQ(error_of(with(kMinimal, "width = 1\n", "")),
            "test.toml:11:1: bodies[0].geometry.width: required key missing (number, unit m)");
  const std::string syntax = error_of("title = \"x\"\nE = 30 GPa\n");
  EXPECT_EQ(syntax.rfind("test.toml:2:8: ", 0), 0u) << syntax;
}

// ------------------------------------------------------------------------------ overrides

TEST(scene_overrides, change_values_and_the_hash) {
  const std::vector<std::string> sets = {"bodies[0].thickness=0.25", "bodies.0.plane=strain",
                                         "materials[0].E=\"2 GPa\"", "title=My wall"};
  const Scene s = load(kMinimal, sets);
  EXPECT_EQ(s.bodies[0].thickness, 0.25);
  EXPECT_EQ(s.bodies[0].plane, iw::PlaneModel::strain);  // bare word taken as a string
  EXPECT_DOUBLE_EQ(s.materials[0].youngs_modulus, 2e9);
  EXPECT_EQ(s.title, "My wall");
  EXPECT_EQ(s.overrides, sets);
  EXPECT_EQ(s.source_text, kMinimal);  // the text stays as read
  std::string hashed = kMinimal;
  for (const std::string& o : sets) hashed += "\n--set " + o;
  EXPECT_EQ(s.sha256, iw::sha256_hex(hashed));
  EXPECT_NE(s.sha256, load(kMinimal).sha256);
  EXPECT_NE(s.sha256, load(kMinimal, {sets[1], sets[0], sets[2], sets[3]}).sha256);
}

TEST(scene_overrides, both_index_forms_and_later_wins) {
  EXPECT_EQ(load(kMinimal, {"bodies[0].thickness=2"}).bodies[0].thickness, 2.0);
  EXPECT_EQ(load(kMinimal, {"bodies.0.thickness=2"}).bodies[0].thickness, 2.0);
  EXPECT_EQ(load(kMinimal, {"bodies[0].thickness=2", "bodies[0].thickness=3"}).bodies[0].thickness,
            3.0);
  EXPECT_DOUBLE_EQ(
      load(kMinimal, {"bodies[0].geometry.element_size=5 cm"}).bodies[0].geometry.element_size,
      0.05);
  EXPECT_EQ(load(kMinimal, {" loads[1].force = [3, 4] "}).loads[1].force, Eigen::Vector2d(3, 4));
  // A whole array entry replaced by an inline table.
  const Scene m = load(kMinimal, {"materials[0]={name=\"m\", E=2e9, nu=0.1, rho=900}"});
  EXPECT_EQ(m.materials[0].density, 900.0);
}

TEST(scene_overrides, create_missing_tables) {
  const Scene s = load(kMinimal, {"analysis.transient.duration=0.1", "analysis.transient.dt=1e-3",
                                  "damping.a0=0.2", "analysis.modal.modes=4"});
  EXPECT_TRUE(s.transient.enabled);
  EXPECT_EQ(s.transient.duration, 0.1);
  EXPECT_EQ(s.transient.dt, 1e-3);
  EXPECT_TRUE(s.damping.enabled);
  EXPECT_EQ(s.damping.a0, 0.2);
  EXPECT_EQ(s.modal.n_modes, 4);
  const Scene t = load(kMinimal, {"loads[1].time.type=ramp", "loads[1].time.duration=0.5"});
  EXPECT_EQ(t.loads[1].time.type, iw::TimeFunctionType::ramp);
  EXPECT_EQ(t.loads[1].time.duration, 0.5);
}

TEST(scene_overrides, errors_name_the_override) {
  auto starts = [](const std::string& msg, const std::string& prefix) {
    return msg.rfind(prefix, 0) == 0;
  };
  const std::pair<std::string, std::string> cases[] = {
      {"bodies[0].thickness=-1", "bodies[0].thickness: must be > 0 (got -1, unit m)"},
      {"bodies[0].thicknes=2", "bodies[0].thicknes: unknown key (did you mean 'thickness'?"},
      {"bodies[3].thickness=1", "index 3 out of range (bodies has 1 entry)"},
      {"bodies.7.thickness=1", "index 7 out of range"},
      {"thickness", "expected key.path=value"},
      {"=1", "bad key path"},
      {"bodies[x].thickness=1", "bad array index"},
      {"bodies..thickness=1", "bad key path"},
      {"bodies.thickness=1", "is an array; address its entries as bodies[N]"},
      {"materials[0].name.x=1", "is a string \"m\", not a table"},
      {"output.probes[0][1]=1", "is a table, not an array"},
      {"nothing[0]=1", "\"nothing\" does not exist"},
      {"bodies[0].plane=stres",
       "bodies[0].plane: must be one of \"stress\", \"strain\" (got \"stres\")"},
      {"analysis.transient.dt=1e-3", "analysis.transient.duration: required key missing"},
      {"title.sub=1", "title: must be a string (got table)"},
  };
  for (const auto& [set, fragment] : cases) {
    const std::string msg = error_of(kMinimal, {set});
    EXPECT_TRUE(starts(msg, "--set " + set + ": ")) << msg;
    EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
  }
  // Values that stay from the file keep the file location even when another --set applied.
  const std::string msg =
      error_of(with(kMinimal, "rho = 1000", "rho = -1"), {"bodies[0].thickness=2"});
  EXPECT_TRUE(starts(msg, "test.toml:6:7: materials[0].rho: must be > 0")) << msg;
}

// ----------------------------------------------------------------------------- robustness

// Mangled scenes: every line dropped, every value replaced by odd ones, every prefix of the
// text. Each must load or raise InputError; anything else (another exception, a crash) fails.
TEST(scene_robustness, mangled_input_raises_only_input_error) {
  expect_only_input_errors(kFull);
}

// ---------------------------------------------------------------------------- bad inputs

namespace {

std::vector<std::string> bad_input_files() {
  std::vector<std::string> files;
  const fs::path dir = fs::path(IW_SOURCE_DIR) / "tests" / "bad_inputs";
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.path().extension() == ".toml") files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

class scene_bad_inputs : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST(scene_bad_inputs_dir, holds_enough_cases) {
  EXPECT_GE(bad_input_files().size(), 30u);
}

TEST_P(scene_bad_inputs, fails_with_the_expected_message) {
  const std::string path = GetParam();
  std::istringstream head(read_text(path));
  std::string first, second;
  std::getline(head, first);
  std::getline(head, second);
  const std::string expect_tag = "# expect: ", location_tag = "# expect-location: ";
  ASSERT_EQ(first.rfind(expect_tag, 0), 0u) << path << ": first line must be '# expect: ...'";
  const std::string fragment = first.substr(expect_tag.size());
  const std::string location =
      second.rfind(location_tag, 0) == 0 ? second.substr(location_tag.size()) : "";
  try {
    iw::load_scene_file(path);
    FAIL() << path << ": loaded without error";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(path + ":", 0), 0u) << msg;
    EXPECT_NE(msg.find(fragment), std::string::npos)
        << "expected: " << fragment << "\ngot: " << msg;
    if (!location.empty()) {
      EXPECT_EQ(msg.rfind(path + ":" + location + ": ", 0), 0u) << msg;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(files, scene_bad_inputs, ::testing::ValuesIn(bad_input_files()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name = fs::path(info.param).stem().string();
                           for (char& ch : name)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return name;
                         });
