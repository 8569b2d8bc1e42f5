// Scene -> TOML (see scene_writer.h). The tables follow docs/scene-format.md; keys whose value is
// the loader's default are still written, so the file says what the run uses.
#include "core/io/scene_writer.h"

#include "core/scene/scene_fields.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace iw {

std::string toml_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, res.ptr);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::string toml_number(double v, int digits) {
  if (!std::isfinite(v)) return toml_number(v);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  std::string s = buf;
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::string toml_string(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20 || c == 0x7f) {
          char esc[8];
          std::snprintf(esc, sizeof esc, "\\u%04X", static_cast<unsigned>(c));
          out += esc;
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

namespace {

std::string vec2(const Eigen::Vector2d& v) {
  return std::string("[").append(toml_number(v.x())).append(", ").append(toml_number(v.y())).append("]");
}

std::string points(const std::vector<Eigen::Vector2d>& pts) {
  std::string out = "[";
  for (std::size_t i = 0; i < pts.size(); ++i) out.append(i ? ", " : "").append(vec2(pts[i]));
  return out + "]";
}

std::string numbers(const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out.append(i ? ", " : "").append(toml_number(v[i]));
  return out + "]";
}

class Writer {
 public:
  void header(const std::string& h) { out_ << "\n" << h << "\n"; }
  void key(const std::string& k, const std::string& raw) { out_ << k << " = " << raw << "\n"; }
  void num(const std::string& k, double v) { key(k, toml_number(v)); }
  void integer(const std::string& k, long long v) { key(k, std::to_string(v)); }
  void str(const std::string& k, const std::string& v) { key(k, toml_string(v)); }
  void boolean(const std::string& k, bool v) { key(k, v ? "true" : "false"); }
  void comment(const std::string& c) {
    std::istringstream in(c);
    for (std::string line; std::getline(in, line);) out_ << "# " << line << "\n";
  }
  std::string text() const { return out_.str(); }

 private:
  std::ostringstream out_;
};

std::string time_function(const TimeFunctionSpec& t) {
  switch (t.type) {
    case TimeFunctionType::constant: return "{ type = \"constant\" }";
    case TimeFunctionType::step:
      return std::string("{ type = \"step\", t0 = ").append(toml_number(t.t0)).append(" }");
    case TimeFunctionType::ramp:
    case TimeFunctionType::pulse:
      return std::string("{ type = ")
          .append(t.type == TimeFunctionType::ramp ? "\"ramp\"" : "\"pulse\"")
          .append(", t0 = ").append(toml_number(t.t0))
          .append(", duration = ").append(toml_number(t.duration)).append(" }");
    case TimeFunctionType::table:
      return std::string("{ type = \"table\", times = ").append(numbers(t.times))
          .append(", factors = ").append(numbers(t.factors)).append(" }");
  }
  return "{ type = \"constant\" }";
}

// One [[bodies]] entry with its geometry.
void write_body(Writer& w, const BodySpec& b) {
  w.header("[[bodies]]");
  w.str("name", b.name);
  w.str("material", b.material);
  w.num("thickness", b.thickness);
  w.str("plane", b.plane == PlaneModel::stress ? "stress" : "strain");
  w.integer("order", b.order);
  w.str("mass", b.mass == MassModel::consistent ? "consistent" : "lumped");
  w.header("[bodies.geometry]");
  const GeometrySpec& g = b.geometry;
  switch (g.type) {
    case GeometryType::rectangle:
      w.str("type", "rectangle");
      w.key("origin", vec2(g.origin));
      w.num("width", g.width);
      w.num("height", g.height);
      w.boolean("structured", g.structured);
      break;
    case GeometryType::trapezoid:
      w.str("type", "trapezoid");
      w.key("origin", vec2(g.origin));
      w.num("height", g.height);
      w.num("base_width", g.base_width);
      w.num("top_width", g.top_width);
      w.str("vertical", g.vertical == VerticalFace::back     ? "back"
                        : g.vertical == VerticalFace::impact ? "impact"
                                                             : "none");
      break;
    case GeometryType::msh_file:
      w.str("type", "msh");
      w.key("origin", vec2(g.origin));
      w.str("file", g.file);
      break;
  }
  if (g.type != GeometryType::msh_file) {
    if (g.element_count > 0)
      w.integer("element_count", g.element_count);
    else
      w.num("element_size", g.element_size);
  }
}

// One [[supports]] entry: fixed DOFs or the frictional base.
void write_support(Writer& w, const SupportSpec& sp) {
  w.header("[[supports]]");
  if (!sp.body.empty()) w.str("body", sp.body);
  w.str("set", sp.set);
  if (sp.frictional) {
    w.str("type", "frictional");
    w.num("mu", sp.friction);
    w.num("subgrade_modulus", sp.subgrade_modulus);
    if (sp.shear_subgrade_modulus > 0.0)
      w.num("shear_subgrade_modulus", sp.shear_subgrade_modulus);
    w.num("damping_ratio", sp.base_damping_ratio);
    return;
  }
  std::string fix = "[";
  if (sp.fix_x) fix += "\"x\"";
  if (sp.fix_y) fix.append(sp.fix_x ? ", " : "").append("\"y\"");
  w.key("fix", fix + "]");
}

// One [[loads]] entry with its time function.
void write_load(Writer& w, const LoadSpec& l) {
  w.header("[[loads]]");
  switch (l.type) {
    case LoadType::point:
      w.str("type", "point");
      if (!l.body.empty()) w.str("body", l.body);
      if (l.at) w.key("at", vec2(*l.at));
      else w.str("set", l.set);
      w.key("force", vec2(l.force));
      break;
    case LoadType::edge_pressure:
      w.str("type", "edge_pressure");
      if (!l.body.empty()) w.str("body", l.body);
      w.str("set", l.set);
      w.num("pressure", l.pressure);
      break;
    case LoadType::gravity:
      w.str("type", "gravity");
      if (!l.body.empty()) w.str("body", l.body);
      w.key("acceleration", vec2(l.acceleration));
      break;
  }
  w.key("time", time_function(l.time));
}

// The [damping] table: Rayleigh by its targets or its coefficients.
void write_damping(Writer& w, const DampingSpec& d) {
  w.header("[damping]");
  w.str("type", "rayleigh");
  if (d.from_targets) {
    w.key("targets", std::string("[[").append(toml_number(d.f1)).append(", ")
                         .append(toml_number(d.zeta1)).append("], [").append(toml_number(d.f2))
                         .append(", ").append(toml_number(d.zeta2)).append("]]"));
  } else {
    w.num("a0", d.a0);
    w.num("a1", d.a1);
  }
}

void write_fe(Writer& w, const Scene& s) {
  for (const MaterialSpec& m : s.materials) {
    w.header("[[materials]]");
    w.str("name", m.name);
    w.num("E", m.youngs_modulus);
    w.num("nu", m.poisson_ratio);
    w.num("rho", m.density);
  }
  for (const BodySpec& b : s.bodies) write_body(w, b);
  for (const SupportSpec& sp : s.supports) write_support(w, sp);
  for (const LoadSpec& l : s.loads) write_load(w, l);
  if (s.damping.enabled) write_damping(w, s.damping);
}

// The [dem] table's own settings.
void write_dem_settings(Writer& w, const Scene& s) {
  const DemSpec& d = s.dem;
  w.header("[dem]");
  w.num("thickness", d.thickness);
  if (d.blocks) {
    w.str("rocks", "blocks");
    w.num("effective_width", d.effective_width);
  }
  if (d.stiffness_auto) {
    w.str("stiffness", "auto");
    w.num("max_overlap", d.max_overlap);
    w.num("impact_speed", d.impact_speed);
  } else if (d.stiffness_materials) {
    w.str("stiffness", "materials");
    w.num("impact_speed", d.impact_speed);
  } else {
    w.num("stiffness", d.stiffness);
  }
  w.num("tangential_stiffness_ratio", d.tangential_stiffness_ratio);
  w.num("air_drag", d.air_drag);
  if (d.dt_auto) {
    w.str("dt", "auto");
    if (s.accuracy.empty()) w.num("safety", d.safety);   // a preset sets it
  } else {
    w.num("dt", d.dt);
  }
  w.boolean("allow_unstable", d.allow_unstable);
  if (d.sleep) {   // the thresholds are refused without the rule
    w.boolean("sleep", true);
    w.num("sleep_speed", d.sleep_speed);
    w.num("sleep_time", d.sleep_time);
    w.num("wake_speed", d.wake_speed);
  }
  if (d.domain) {
    const auto& b = *d.domain;
    w.key("domain", numbers({b[0], b[1], b[2], b[3]}));
  }
  w.num("domain_margin", d.domain_margin);
  w.num("energy_tolerance", d.energy_tolerance);
}

// The [coupling] table.
void write_coupling(Writer& w, const CouplingSpec& c) {
  w.header("[coupling]");
  w.str("mode", c.mode == CouplingMode::pinballs ? "pinballs" : "edges");
  if (c.mode == CouplingMode::pinballs) w.integer("pinballs_per_edge", c.pinballs_per_edge);
  if (c.mode == CouplingMode::pinballs && c.pinball_spheres) w.str("pinball_surface", "spheres");
  if (c.substeps > 0) w.integer("substeps", c.substeps);
  else w.str("substeps", "auto");
  w.num("e_n", c.e_n);
  if (c.R_t > 0.0) w.num("R_t", c.R_t);
  else w.num("e_t", c.e_t);
  w.num("mu", c.mu);
  w.num("rolling_resistance", c.rolling_resistance);
  w.integer("critical_nodes", c.critical_nodes);
  if (!c.interface_solve) w.str("interface", "predicted");
}

void write_dem(Writer& w, const Scene& s) {
  const DemSpec& d = s.dem;
  if (s.gravity) {
    w.header("[gravity]");
    w.key("acceleration", vec2(*s.gravity));
  }
  const bool any = d.enabled || !d.materials.empty() || !d.boundaries.empty();
  if (!any) return;
  write_dem_settings(w, s);
  for (const RockMaterialSpec& m : d.materials) {
    w.header("[[dem.materials]]");
    w.str("name", m.name);
    w.num("rho", m.rho);
    w.num("e_n", m.e_n);
    // R_t and e_t exclude each other (the loader refuses both).
    if (m.R_t > 0.0) w.num("R_t", m.R_t);
    else w.num("e_t", m.e_t);
    w.num("mu", m.mu);
    w.num("rolling_resistance", m.rolling_resistance);
    if (d.stiffness_materials) {   // refused under the other rules
      w.num("E", m.youngs_modulus);
      w.num("nu", m.poisson_ratio);
    }
  }
  for (const DiscSpec& disc : d.discs) {
    w.header("[[dem.discs]]");
    w.key("position", vec2(disc.position));
    w.key("velocity", vec2(disc.velocity));
    w.num("omega", disc.angular_velocity);
    w.num("radius", disc.radius);
    if (!disc.material.empty()) w.str("material", disc.material);
  }
  for (const RockSourceSpec& src : d.sources) {
    w.header("[[dem.sources]]");
    w.key("polygon", points(src.polygon));
    if (src.count > 0) w.integer("count", src.count);
    else w.num("target_fraction", src.target_fraction);
    if (!src.grading_radius.empty())
      w.key("grading", std::string("{ radius = ").append(numbers(src.grading_radius))
                           .append(", passing = ").append(numbers(src.grading_passing)).append(" }"));
    else
      w.key("radius", numbers({src.r_min, src.r_max}));
    w.integer("seed", src.seed);
    if (!src.material.empty()) w.str("material", src.material);
    w.key("velocity", vec2(src.velocity));
  }
  for (const BoundarySpec& b : d.boundaries) {
    w.header("[[dem.boundaries]]");
    w.str("name", b.name);
    w.key("points", points(b.points));
    w.boolean("closed", b.closed);
    w.num("e_n", b.e_n);
    if (b.R_t > 0.0) w.num("R_t", b.R_t);
    else w.num("e_t", b.e_t);
    w.num("mu", b.mu);
    w.num("rolling_resistance", b.rolling_resistance);
    if (d.stiffness_materials && b.youngs_modulus > 0.0) {   // without E: rigid
      w.num("E", b.youngs_modulus);
      w.num("nu", b.poisson_ratio);
    }
  }
  if (s.coupling.enabled) write_coupling(w, s.coupling);
}

void write_design(Writer& w, const DesignSpec& g) {
  if (!g.enabled) return;
  w.header("[design]");
  for (const auto& f : design_fields()) {
    const std::string key(f.key);
    if (auto* m = std::get_if<double DesignSpec::*>(&f.member)) {
      w.num(key, g.*(*m));
    } else if (auto* o = std::get_if<std::optional<double> DesignSpec::*>(&f.member)) {
      if (g.*(*o)) w.num(key, *(g.*(*o)));   // unset: the code's default, not written
    } else {
      w.str(key, g.*std::get<std::string DesignSpec::*>(f.member));
    }
  }
}

void write_analysis_output(Writer& w, const Scene& s) {
  if (s.static_analysis.enabled) w.header("[analysis.static]");
  if (s.modal.enabled) {
    w.header("[analysis.modal]");
    w.integer("modes", s.modal.n_modes);
  }
  if (s.transient.enabled) {
    const TransientAnalysisSpec& t = s.transient;
    w.header("[analysis.transient]");
    w.num("duration", t.duration);
    if (t.dt > 0.0) w.num("dt", t.dt);
    w.num("theta1", t.theta1);
    w.num("theta2", t.theta2);
    w.str("initial", t.static_start ? "static" : "rest");
  }
  const OutputSpec& o = s.output;
  w.header("[output]");
  if (s.transient.enabled) w.key("snapshots", numbers(o.snapshots));
  w.integer("probe_every", o.probe_every);
  if (o.interface_loads) {
    w.boolean("interface_loads", true);
    w.integer("interface_loads_every", o.interface_loads_every);
  }
  for (const ProbeSpec& p : o.probes) {
    w.header("[[output.probes]]");
    w.str("name", p.name);
    if (!p.body.empty()) w.str("body", p.body);
    if (p.at) w.key("at", vec2(*p.at));
    else w.str("set", p.set);
  }
  for (const SectionSpec& sec : o.sections) {
    w.header("[[output.sections]]");
    w.str("name", sec.name);
    if (!sec.body.empty()) w.str("body", sec.body);
    w.str("set", sec.set);
  }
}

}  // namespace

std::string write_scene_toml(const Scene& scene, const std::string& header) {
  Writer w;
  if (!header.empty()) w.comment(header);
  w.str("title", scene.title);
  if (!scene.accuracy.empty()) w.str("accuracy", scene.accuracy);
  write_fe(w, scene);
  write_dem(w, scene);
  write_design(w, scene.design);
  write_analysis_output(w, scene);
  return w.text();
}

}  // namespace iw
