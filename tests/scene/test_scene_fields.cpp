// The scene field lists (core/scene/scene_fields.h) against what reads them: the structure's
// own defaults, the loader (every key read, its default and its range), the writer and the diff
// (a round trip), and docs/scene-format.md, whose table of the section is generated from the
// list (on a mismatch the test prints the table the list gives).
#include <gtest/gtest.h>

#include "core/error.h"
#include "core/io/scene_loader.h"
#include "core/io/scene_writer.h"
#include "core/scene/scene_fields.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <variant>

namespace iw {
namespace {

// The smallest coupled scene the [design] table is accepted in.
std::string coupled_scene(const std::string& design) {
  return R"(
[[materials]]
name = "concrete"
E = 30e9
nu = 0.2
rho = 2400
[[bodies]]
name = "wall"
material = "concrete"
[bodies.geometry]
type = "rectangle"
origin = [0, 0]
width = 1
height = 1
element_size = 0.5
[[supports]]
body = "wall"
set = "bottom"
fix = ["x", "y"]
[dem]
stiffness = 1e7
[[dem.materials]]
name = "rock"
rho = 2600
[[dem.discs]]
position = [2.0, 0.5]
radius = 0.1
velocity = [-1.0, 0.0]
[coupling]
mode = "pinballs"
[analysis.transient]
duration = 0.01
dt = 1e-5
[design]
)" + design;
}

// Shortest round-trip form with the exponent as a user writes it (1e6, 2.5e-3).
std::string shortest(double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  if (const std::size_t e = s.find('e'); e != std::string::npos) {
    std::size_t d = e + 1;
    if (s[d] == '+') s.erase(d, 1);
    else if (s[d] == '-') ++d;
    while (d + 1 < s.size() && s[d] == '0') s.erase(d, 1);
  }
  return s;
}

std::string range_text(const FieldRange& r) {
  return std::string(r.lo_open ? "(" : "[") + shortest(r.lo) + ", " + shortest(r.hi) +
         (r.hi_open ? ")" : "]");
}

// docs/scene-format.md's table of a section, as its field list gives it.
template <class Spec>
std::string markdown_table(std::span<const SceneField<Spec>> fields) {
  std::string out = "| key | unit | default | allowed | meaning |\n| --- | --- | --- | --- | --- |\n";
  for (const auto& f : fields) {
    std::string def, allowed;
    if (std::holds_alternative<std::string Spec::*>(f.member)) {
      def = "`\"" + std::string(f.default_text) + "\"`";
      for (std::string_view c : f.choices)
        allowed += (allowed.empty() ? "" : ", ") + std::string("`\"") + std::string(c) + "\"`";
    } else {
      def = std::holds_alternative<double Spec::*>(f.member)
                ? "`" + shortest(f.default_number) + "`"
                : std::string(f.default_text);
      if (!f.default_note.empty()) def += " (" + std::string(f.default_note) + ")";
      allowed = range_text(f.range);
    }
    out += "| `" + std::string(f.key) + "` | " + (f.unit.empty() ? "—" : std::string(f.unit)) +
           " | " + def + " | " + allowed + " | " + std::string(f.help) + " |\n";
  }
  return out;
}

// The table that follows the heading `heading` in docs/scene-format.md.
std::string documented_table(const std::string& heading) {
  std::ifstream in(std::string(IW_SOURCE_DIR) + "/docs/scene-format.md");
  std::string line, out;
  bool in_section = false;
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) in_section = line == heading;
    if (in_section && line.rfind("|", 0) == 0) out += line + "\n";
  }
  return out;
}

TEST(scene_fields, DesignDefaultsAreTheStructuresOwn) {
  const DesignSpec g;
  for (const auto& f : design_fields()) {
    SCOPED_TRACE(std::string(f.key));
    if (auto* m = std::get_if<double DesignSpec::*>(&f.member)) {
      EXPECT_EQ(g.*(*m), f.default_number);
      EXPECT_TRUE(f.default_number >= f.range.lo && f.default_number <= f.range.hi);
    } else if (auto* o = std::get_if<std::optional<double> DesignSpec::*>(&f.member)) {
      EXPECT_FALSE((g.*(*o)).has_value());
    } else {
      EXPECT_EQ(g.*std::get<std::string DesignSpec::*>(f.member), f.default_text);
    }
    EXPECT_FALSE(f.help.empty());
  }
}

TEST(scene_fields, LoaderReadsEveryDesignKeyAndItsRange) {
  // An empty [design] gives the defaults; each key set to a value inside its range is read
  // into its member; just past a closed end it is refused naming the key.
  const Scene base = load_scene_text(coupled_scene(""), "<test>");
  EXPECT_TRUE(scene_differences(base, load_scene_text(coupled_scene(""), "<test>")).empty());
  for (const auto& f : design_fields()) {
    SCOPED_TRACE(std::string(f.key));
    const std::string key(f.key);
    if (std::holds_alternative<std::string DesignSpec::*>(f.member)) {
      const std::string last(f.choices.back());
      const Scene s = load_scene_text(coupled_scene(key + " = \"" + last + "\"\n"), "<test>");
      EXPECT_EQ(s.design.*std::get<std::string DesignSpec::*>(f.member), last);
      EXPECT_THROW((void)load_scene_text(coupled_scene(key + " = \"none\"\n"), "<test>"),
                   InputError);
      continue;
    }
    const double inside = std::isfinite(f.range.hi) ? f.range.hi : f.range.lo + 1.0;
    const Scene s =
        load_scene_text(coupled_scene(key + " = " + shortest(inside) + "\n"), "<test>");
    const std::vector<std::string> diff = scene_differences(base, s);
    ASSERT_EQ(diff.size(), inside == f.default_number ? 0u : 1u);
    if (!diff.empty()) {
      EXPECT_EQ(diff[0].rfind("design." + key + ":", 0), 0u) << diff[0];
    }
    const double past = f.range.hi * 1.5 + 1.0;
    try {
      (void)load_scene_text(coupled_scene(key + " = " + shortest(past) + "\n"), "<test>");
      ADD_FAILURE() << key << " = " << past << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("design." + key), std::string::npos) << e.what();
    }
  }
}

TEST(scene_fields, DesignSurvivesTheWriterAndTheLoader) {
  // Every key away from its default, written and read back: no difference.
  std::string design;
  for (const auto& f : design_fields()) {
    const std::string key(f.key);
    if (std::holds_alternative<std::string DesignSpec::*>(f.member))
      design += key + " = \"" + std::string(f.choices.back()) + "\"\n";
    else
      design += key + " = " + shortest(f.range.lo_open ? f.range.hi : f.range.lo + 0.5) + "\n";
  }
  const Scene a = load_scene_text(coupled_scene(design), "<test>");
  const Scene b = load_scene_text(write_scene_toml(a), "<test>");
  EXPECT_EQ(scene_differences(a, b), std::vector<std::string>{});
  EXPECT_TRUE(a.design.factor_bearing.has_value());
}

TEST(scene_fields, DocsTableOfDesignIsTheFieldList) {
  const std::string expected = markdown_table(design_fields());
  EXPECT_EQ(documented_table("## `[design]`"), expected)
      << "docs/scene-format.md, section `[design]`: replace its table by\n" << expected;
}

}  // namespace
}  // namespace iw
