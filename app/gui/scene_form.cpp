// The wizard's model (see scene_form.h).
#include "app/gui/scene_form.h"

#include "core/io/scene_writer.h"
#include "core/error.h"
#include "core/io/scene_loader.h"
#include "core/sim/accuracy.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>

namespace iw::gui {

namespace {

constexpr const char* kName = "wizard";

bool is_toml_number(const std::string& s) {
  if (s.empty()) return false;
  std::size_t i = (s[0] == '+' || s[0] == '-') ? 1 : 0;
  if (i == s.size()) return false;
  bool digit = false, dot = false, exp = false;
  for (; i < s.size(); ++i) {
    const char c = s[i];
    if (c >= '0' && c <= '9') {
      digit = true;
    } else if (c == '.' && !dot && !exp && digit) {
      dot = true;
      if (i + 1 == s.size() || s[i + 1] < '0' || s[i + 1] > '9') return false;
    } else if ((c == 'e' || c == 'E') && !exp && digit) {
      exp = true;
      if (i + 1 < s.size() && (s[i + 1] == '+' || s[i + 1] == '-')) ++i;
      if (i + 1 == s.size()) return false;
    } else {
      return false;
    }
  }
  return digit;
}

std::string trimmed(const std::string& s) {
  const auto b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

bool key_matches(const std::string& field, const std::string& err) {
  auto under = [](const std::string& a, const std::string& b) {
    return a.size() > b.size() && a.compare(0, b.size(), b) == 0 &&
           (a[b.size()] == '.' || a[b.size()] == '[');
  };
  return field == err || under(err, field);
}

}  // namespace

std::string toml_value_text(const std::string& typed) {
  const std::string t = trimmed(typed);
  if (is_toml_number(t)) return t;
  return toml_string(t);
}

std::string display_number(double v) {
  if (v == 0.0) return "0";
  char buf[64];
  const double a = std::abs(v);
  const auto fmt = (a >= 1e-3 && a < 1e7) ? std::chars_format::fixed : std::chars_format::scientific;
  const auto res = std::to_chars(buf, buf + sizeof buf, v, fmt);
  return std::string(buf, res.ptr);
}

namespace {

// The default scene's wall: its title, concrete, body, geometry, base support and self weight.
std::string default_wall_toml() {
  return R"(title = "New impact wall"

[[materials]]
name = "concrete"
E = 33e9
nu = 0.2
rho = 2500.0

[[bodies]]
name = "wall"
material = "concrete"
thickness = 1.0
plane = "strain"
order = 1
mass = "consistent"

[bodies.geometry]
type = "trapezoid"
origin = [9.0, 0.0]
height = 2.0
base_width = 1.0
top_width = 0.5
vertical = "back"
element_count = 300

[[supports]]
set = "base"
fix = ["x", "y"]

[[loads]]
type = "gravity"
acceleration = [0.0, -9.81]

)";
}

// The default scene's rocks: gravity on them, the DEM's settings, the rock, the source zone and
// the slope.
std::string default_rocks_toml() {
  return R"([gravity]
acceleration = [0.0, -9.81]

[dem]
stiffness = "auto"
max_overlap = 0.01
safety = 0.2

[[dem.materials]]
name = "rock"
rho = 2700
e_n = 0.4
e_t = 0.9
mu = 0.6

[[dem.sources]]
polygon = [[1.0, 6.2], [4.5, 2.2], [6.5, 2.2], [6.5, 7.5], [1.0, 7.5]]
count = 80
radius = [0.1, 0.2]
seed = 1
material = "rock"

[[dem.boundaries]]
name = "slope_and_ground"
points = [[0.0, 10.0], [0.0, 7.0], [6.0, 0.0], [16.0, 0.0]]
e_n = 0.4
e_t = 0.9
mu = 0.6

)";
}

// The default scene's coupling of the rocks to the wall, and its design checks.
std::string default_coupling_and_design_toml() {
  return R"([coupling]
mode = "pinballs"
pinballs_per_edge = 2
substeps = "auto"
e_n = 0.4
e_t = 0.9
mu = 0.6
critical_nodes = 3

[design]
code = "nbr11682"
risk_life = "medium"
risk_property = "medium"
concrete = "C25/30"
gamma_c = 1.4
base_friction = 0.6
freeboard = 0.5
design_volume = 5.0
storage_factor = 1.0
service_life = 50

)";
}

// The default scene's transient analysis and outputs.
std::string default_analysis_toml() {
  return R"([analysis.transient]
duration = 2.0
dt = 4e-6
initial = "static"
theta1 = 0.6
theta2 = 0.6

[output]
snapshots = [0.0, 0.5, 1.0, 1.5, 2.0]
probe_every = 25

[[output.probes]]
name = "bottom_right"
set = "bottom_right"

[[output.sections]]
name = "base"
set = "base"
)";
}

}  // namespace

std::string default_scene_toml() {
  return default_wall_toml() + default_rocks_toml() + default_coupling_and_design_toml() +
         default_analysis_toml();
}

std::string wizard_limits(const Scene& s) {
  if (!s.coupling.enabled)
    return "the wizard edits coupled scenes (one FE wall and rocks); use impactwall run for this one";
  if (s.bodies.size() != 1 || s.bodies[0].geometry.type != GeometryType::trapezoid)
    return "the wizard edits one trapezoid wall ([bodies.geometry] type = \"trapezoid\")";
  if (s.materials.empty()) return "the scene has no wall material";
  if (s.dem.materials.empty()) return "the scene has no rock material ([[dem.materials]])";
  if (s.dem.sources.empty()) return "the wizard edits rocks packed in a source zone ([[dem.sources]])";
  if (s.dem.boundaries.empty() || s.dem.boundaries[0].closed)
    return "the wizard edits an open ground polyline as the first [[dem.boundaries]] entry";
  if (!s.transient.enabled) return "the scene has no transient analysis";
  return {};
}

Scene prepare_for_wizard(Scene s) {
  if (!s.bodies.empty()) {
    GeometrySpec& g = s.bodies[0].geometry;
    if (g.type == GeometryType::trapezoid && g.element_size > 0.0) {
      // Equilateral triangles of edge h: area sqrt(3)/4 h^2 each.
      const double area = 0.5 * (g.base_width + g.top_width) * g.height;
      const double each = std::sqrt(3.0) / 4.0 * g.element_size * g.element_size;
      g.element_count = std::max(2, static_cast<int>(std::lround(area / each)));
      g.element_size = 0.0;
    }
  }
  s.design.enabled = true;
  return s;
}

SceneForm::SceneForm(QObject* parent) : QObject(parent) {
  set_base(load_scene_text(default_scene_toml(), kName), ".");
}

void SceneForm::set_base(const Scene& scene, const std::string& base_dir) {
  base_ = scene;
  base_dir_ = base_dir.empty() ? "." : base_dir;
  base_text_ = write_scene_toml(base_);
  fields_.clear();
  validate();
  saved_ = scene_;
  emit base_changed();
}

void SceneForm::own(const std::string& key, int page) { owner_[key] = page; }

void SceneForm::set_field(const std::string& key, const std::string& toml_value) {
  auto it = fields_.find(key);
  if (it != fields_.end() && it->second == toml_value) return;
  fields_[key] = toml_value;
  validate();
}

void SceneForm::set_fields(const std::vector<std::pair<std::string, std::string>>& values) {
  for (const auto& [k, v] : values) fields_[k] = v;
  validate();
}

std::vector<std::string> SceneForm::overrides() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : fields_) out.push_back(k + "=" + v);
  return out;
}

void SceneForm::set_source_kind(bool volume, bool grading, int count_hint) {
  const RockSourceSpec cur = scene_.dem.sources[0];   // the last valid values
  RockSourceSpec& b = base_.dem.sources[0];
  const std::string k = "dem.sources[0].";
  bool changed = false;
  if (volume != source_volume()) {
    if (volume) {
      b.count = 0;
      b.target_fraction = cur.target_fraction > 0.0 ? cur.target_fraction : 0.5;
    } else {
      b.count = count_hint > 0 ? count_hint : (cur.count > 0 ? cur.count : 80);
      b.target_fraction = 0.0;
    }
    fields_.erase(k + "count");
    fields_.erase(k + "target_fraction");
    changed = true;
  }
  if (grading != source_grading()) {
    if (grading) {
      const double lo = cur.r_min, hi = cur.r_max > cur.r_min ? cur.r_max : 2.0 * cur.r_min;
      b.grading_radius = {lo, 0.5 * (lo + hi), hi};
      b.grading_passing = {0.0, 0.5, 1.0};
    } else {
      const bool g = !cur.grading_radius.empty();
      b.r_min = g ? cur.grading_radius.front() : cur.r_min;
      b.r_max = g ? cur.grading_radius.back() : cur.r_max;
      b.grading_radius.clear();
      b.grading_passing.clear();
    }
    fields_.erase(k + "radius");
    fields_.erase(k + "grading");
    changed = true;
  }
  if (!changed) return;
  base_text_ = write_scene_toml(base_);
  validate();
}

void SceneForm::set_accuracy(const std::string& preset, double custom_dt, double custom_safety) {
  base_.accuracy = preset;
  base_.transient.dt = preset.empty() ? custom_dt : 0.0;
  base_.dem.dt_auto = true;
  if (const AccuracyPreset* p = find_accuracy_preset(preset)) base_.dem.safety = p->dem_safety;
  else base_.dem.safety = custom_safety;
  fields_.erase("analysis.transient.dt");
  fields_.erase("dem.safety");
  fields_.erase("accuracy");
  base_text_ = write_scene_toml(base_);
  validate();
}

void SceneForm::validate() {
  const std::vector<std::string> ov = overrides();
  try {
    scene_ = load_scene_text(base_text_, kName, ov, base_dir_);
    valid_ = true;
    error_.clear();
    error_key_.clear();
  } catch (const InputError& e) {
    valid_ = false;
    std::string msg = e.what();
    // The location: the --set (a field) or the place in the base text.
    bool stripped = false;
    for (const std::string& o : ov) {
      const std::string prefix = "--set " + o + ": ";
      if (msg.compare(0, prefix.size(), prefix) == 0) {
        msg = msg.substr(prefix.size());
        stripped = true;
        break;
      }
    }
    const std::string name = std::string(kName) + ":";
    if (!stripped && msg.compare(0, name.size(), name) == 0) {
      std::size_t i = name.size();
      while (i < msg.size() && (std::isdigit(static_cast<unsigned char>(msg[i])) || msg[i] == ':')) ++i;
      msg = trimmed(msg.substr(i));
    }
    error_ = msg;
    const std::size_t colon = msg.find(": ");
    error_key_ = colon == std::string::npos ? std::string() : msg.substr(0, colon);
  }
  emit validated();
}

int SceneForm::error_page() const {
  if (valid_) return -1;
  int page = -1;
  std::size_t best = 0;
  for (const auto& [key, p] : owner_)
    if (key_matches(key, error_key_) || key_matches(error_key_, key))
      if (key.size() >= best) {
        best = key.size();
        page = p;
      }
  return page;
}

bool SceneForm::blocks(int page) const {
  if (valid_) return false;
  const int owner = error_page();
  return owner < 0 || owner <= page;
}

bool SceneForm::error_on(const std::string& key) const {
  return !valid_ && (key_matches(key, error_key_) || key_matches(error_key_, key));
}

std::string SceneForm::toml() const {
  if (!valid_) return {};
  return write_scene_toml(scene_, "Written by impactwall-gui; run it with: impactwall design FILE -o OUT");
}

bool SceneForm::modified() const { return !scene_differences(scene_, saved_).empty(); }

void SceneForm::mark_saved() { saved_ = scene_; }

}  // namespace iw::gui
