// Field-by-field comparison of two scenes (see scene_writer.h): every field of the Scene
// structures except the provenance (source path and text, hash, overrides).
#include "core/io/scene_writer.h"

#include "core/scene/scene_fields.h"

#include <variant>

#include <sstream>

namespace iw {
namespace {

class Diff {
 public:
  explicit Diff(std::vector<std::string>& out) : out_(out) {}

  template <typename T>
  void eq(const std::string& key, const T& a, const T& b) {
    if (!(a == b)) out_.push_back(key + ": " + show(a) + " != " + show(b));
  }
  void vec(const std::string& key, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    if (a != b) out_.push_back(key + ": " + show(a) + " != " + show(b));
  }
  void opt_vec(const std::string& key, const std::optional<Eigen::Vector2d>& a,
               const std::optional<Eigen::Vector2d>& b) {
    if (a.has_value() != b.has_value())
      out_.push_back(key + ": " + (a ? "set" : "unset") + " != " + (b ? "set" : "unset"));
    else if (a)
      vec(key, *a, *b);
  }
  void points(const std::string& key, const std::vector<Eigen::Vector2d>& a,
              const std::vector<Eigen::Vector2d>& b) {
    if (a.size() != b.size()) {
      out_.push_back(key + ": " + std::to_string(a.size()) + " points != " +
                     std::to_string(b.size()));
      return;
    }
    for (std::size_t i = 0; i < a.size(); ++i) vec(key + "[" + std::to_string(i) + "]", a[i], b[i]);
  }
  /// Sizes first; returns whether the elements can be compared one by one.
  bool sizes(const std::string& key, std::size_t a, std::size_t b) {
    if (a == b) return true;
    out_.push_back(key + ": " + std::to_string(a) + " entries != " + std::to_string(b));
    return false;
  }

 private:
  static std::string show(const std::string& s) { return toml_string(s); }
  static std::string show(double v) { return toml_number(v); }
  static std::string show(bool v) { return v ? "true" : "false"; }
  static std::string show(int v) { return std::to_string(v); }
  static std::string show(unsigned v) { return std::to_string(v); }
  static std::string show(const Eigen::Vector2d& v) {
    return std::string("[").append(toml_number(v.x())).append(", ").append(toml_number(v.y())).append("]");
  }
  static std::string show(const std::vector<double>& v) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s.append(i ? ", " : "").append(toml_number(v[i]));
    return s + "]";
  }
  static std::string show(const std::optional<double>& v) { return v ? toml_number(*v) : "unset"; }
  template <typename E>
  static std::string show(const E& e) requires std::is_enum_v<E> {
    return std::to_string(static_cast<int>(e));
  }
  template <typename T, std::size_t N>
  static std::string show(const std::optional<std::array<T, N>>& v) {
    if (!v) return "unset";
    std::string s = "[";
    for (std::size_t i = 0; i < N; ++i) s.append(i ? ", " : "").append(toml_number((*v)[i]));
    return s + "]";
  }

  std::vector<std::string>& out_;
};

std::string at(const std::string& key, std::size_t i) {
  return key + "[" + std::to_string(i) + "]";
}

void fe(Diff& d, const Scene& a, const Scene& b) {
  d.eq("title", a.title, b.title);
  d.eq("accuracy", a.accuracy, b.accuracy);
  if (d.sizes("materials", a.materials.size(), b.materials.size()))
    for (std::size_t i = 0; i < a.materials.size(); ++i) {
      const auto &x = a.materials[i], &y = b.materials[i];
      const std::string k = at("materials", i);
      d.eq(k + ".name", x.name, y.name);
      d.eq(k + ".E", x.youngs_modulus, y.youngs_modulus);
      d.eq(k + ".nu", x.poisson_ratio, y.poisson_ratio);
      d.eq(k + ".rho", x.density, y.density);
    }
  if (d.sizes("bodies", a.bodies.size(), b.bodies.size()))
    for (std::size_t i = 0; i < a.bodies.size(); ++i) {
      const auto &x = a.bodies[i], &y = b.bodies[i];
      const std::string k = at("bodies", i);
      d.eq(k + ".name", x.name, y.name);
      d.eq(k + ".material", x.material, y.material);
      d.eq(k + ".thickness", x.thickness, y.thickness);
      d.eq(k + ".plane", x.plane, y.plane);
      d.eq(k + ".order", x.order, y.order);
      d.eq(k + ".mass", x.mass, y.mass);
      const auto &g = x.geometry, &h = y.geometry;
      const std::string gk = k + ".geometry";
      d.eq(gk + ".type", g.type, h.type);
      d.vec(gk + ".origin", g.origin, h.origin);
      d.eq(gk + ".width", g.width, h.width);
      d.eq(gk + ".height", g.height, h.height);
      d.eq(gk + ".structured", g.structured, h.structured);
      d.eq(gk + ".base_width", g.base_width, h.base_width);
      d.eq(gk + ".top_width", g.top_width, h.top_width);
      d.eq(gk + ".vertical", g.vertical, h.vertical);
      d.eq(gk + ".file", g.file, h.file);
      d.eq(gk + ".element_size", g.element_size, h.element_size);
      d.eq(gk + ".element_count", g.element_count, h.element_count);
    }
  if (d.sizes("supports", a.supports.size(), b.supports.size()))
    for (std::size_t i = 0; i < a.supports.size(); ++i) {
      const auto &x = a.supports[i], &y = b.supports[i];
      const std::string k = at("supports", i);
      d.eq(k + ".body", x.body, y.body);
      d.eq(k + ".set", x.set, y.set);
      d.eq(k + ".fix_x", x.fix_x, y.fix_x);
      d.eq(k + ".fix_y", x.fix_y, y.fix_y);
      d.eq(k + ".frictional", x.frictional, y.frictional);
      d.eq(k + ".friction", x.friction, y.friction);
      d.eq(k + ".subgrade_modulus", x.subgrade_modulus, y.subgrade_modulus);
      d.eq(k + ".shear_subgrade_modulus", x.shear_subgrade_modulus, y.shear_subgrade_modulus);
      d.eq(k + ".base_damping_ratio", x.base_damping_ratio, y.base_damping_ratio);
    }
  if (d.sizes("loads", a.loads.size(), b.loads.size()))
    for (std::size_t i = 0; i < a.loads.size(); ++i) {
      const auto &x = a.loads[i], &y = b.loads[i];
      const std::string k = at("loads", i);
      d.eq(k + ".type", x.type, y.type);
      d.eq(k + ".body", x.body, y.body);
      d.eq(k + ".set", x.set, y.set);
      d.opt_vec(k + ".at", x.at, y.at);
      d.vec(k + ".force", x.force, y.force);
      d.eq(k + ".pressure", x.pressure, y.pressure);
      d.vec(k + ".acceleration", x.acceleration, y.acceleration);
      d.eq(k + ".time.type", x.time.type, y.time.type);
      d.eq(k + ".time.t0", x.time.t0, y.time.t0);
      d.eq(k + ".time.duration", x.time.duration, y.time.duration);
      d.eq(k + ".time.times", x.time.times, y.time.times);
      d.eq(k + ".time.factors", x.time.factors, y.time.factors);
    }
  const auto &p = a.damping, &q = b.damping;
  d.eq("damping.enabled", p.enabled, q.enabled);
  d.eq("damping.a0", p.a0, q.a0);
  d.eq("damping.a1", p.a1, q.a1);
  d.eq("damping.f1", p.f1, q.f1);
  d.eq("damping.zeta1", p.zeta1, q.zeta1);
  d.eq("damping.f2", p.f2, q.f2);
  d.eq("damping.zeta2", p.zeta2, q.zeta2);
  d.eq("damping.from_targets", p.from_targets, q.from_targets);
}

void analysis(Diff& d, const Scene& a, const Scene& b) {
  d.eq("analysis.static.enabled", a.static_analysis.enabled, b.static_analysis.enabled);
  d.eq("analysis.modal.enabled", a.modal.enabled, b.modal.enabled);
  d.eq("analysis.modal.modes", a.modal.n_modes, b.modal.n_modes);
  const auto &t = a.transient, &u = b.transient;
  d.eq("analysis.transient.enabled", t.enabled, u.enabled);
  d.eq("analysis.transient.duration", t.duration, u.duration);
  d.eq("analysis.transient.dt", t.dt, u.dt);
  d.eq("analysis.transient.theta1", t.theta1, u.theta1);
  d.eq("analysis.transient.theta2", t.theta2, u.theta2);
  d.eq("analysis.transient.initial", t.static_start, u.static_start);
  const auto &o = a.output, &r = b.output;
  d.eq("output.snapshots", o.snapshots, r.snapshots);
  d.eq("output.probe_every", o.probe_every, r.probe_every);
  d.eq("output.interface_loads", o.interface_loads, r.interface_loads);
  d.eq("output.interface_loads_every", o.interface_loads_every, r.interface_loads_every);
  if (d.sizes("output.probes", o.probes.size(), r.probes.size()))
    for (std::size_t i = 0; i < o.probes.size(); ++i) {
      const std::string k = at("output.probes", i);
      d.eq(k + ".name", o.probes[i].name, r.probes[i].name);
      d.eq(k + ".set", o.probes[i].set, r.probes[i].set);
      d.opt_vec(k + ".at", o.probes[i].at, r.probes[i].at);
      d.eq(k + ".body", o.probes[i].body, r.probes[i].body);
    }
  if (d.sizes("output.sections", o.sections.size(), r.sections.size()))
    for (std::size_t i = 0; i < o.sections.size(); ++i) {
      const std::string k = at("output.sections", i);
      d.eq(k + ".name", o.sections[i].name, r.sections[i].name);
      d.eq(k + ".set", o.sections[i].set, r.sections[i].set);
      d.eq(k + ".body", o.sections[i].body, r.sections[i].body);
    }
}

void dem(Diff& d, const Scene& a, const Scene& b) {
  const DemSpec &x = a.dem, &y = b.dem;
  d.eq("gravity", a.gravity.has_value(), b.gravity.has_value());
  if (a.gravity && b.gravity) d.vec("gravity.acceleration", *a.gravity, *b.gravity);
  d.eq("dem.enabled", x.enabled, y.enabled);
  d.eq("dem.thickness", x.thickness, y.thickness);
  d.eq("dem.blocks", x.blocks, y.blocks);
  d.eq("dem.effective_width", x.effective_width, y.effective_width);
  d.eq("dem.stiffness_auto", x.stiffness_auto, y.stiffness_auto);
  d.eq("dem.stiffness_materials", x.stiffness_materials, y.stiffness_materials);
  d.eq("dem.stiffness", x.stiffness, y.stiffness);
  d.eq("dem.max_overlap", x.max_overlap, y.max_overlap);
  d.eq("dem.impact_speed", x.impact_speed, y.impact_speed);
  d.eq("dem.tangential_stiffness_ratio", x.tangential_stiffness_ratio, y.tangential_stiffness_ratio);
  d.eq("dem.air_drag", x.air_drag, y.air_drag);
  d.eq("dem.dt_auto", x.dt_auto, y.dt_auto);
  d.eq("dem.dt", x.dt, y.dt);
  d.eq("dem.safety", x.safety, y.safety);
  d.eq("dem.allow_unstable", x.allow_unstable, y.allow_unstable);
  d.eq("dem.sleep", x.sleep, y.sleep);
  d.eq("dem.sleep_speed", x.sleep_speed, y.sleep_speed);
  d.eq("dem.sleep_time", x.sleep_time, y.sleep_time);
  d.eq("dem.wake_speed", x.wake_speed, y.wake_speed);
  d.eq("dem.domain", x.domain, y.domain);
  d.eq("dem.domain_margin", x.domain_margin, y.domain_margin);
  d.eq("dem.energy_tolerance", x.energy_tolerance, y.energy_tolerance);
  if (d.sizes("dem.materials", x.materials.size(), y.materials.size()))
    for (std::size_t i = 0; i < x.materials.size(); ++i) {
      const auto &m = x.materials[i], &n = y.materials[i];
      const std::string k = at("dem.materials", i);
      d.eq(k + ".name", m.name, n.name);
      d.eq(k + ".rho", m.rho, n.rho);
      d.eq(k + ".e_n", m.e_n, n.e_n);
      d.eq(k + ".e_t", m.e_t, n.e_t);
      d.eq(k + ".R_t", m.R_t, n.R_t);
      d.eq(k + ".E", m.youngs_modulus, n.youngs_modulus);
      d.eq(k + ".nu", m.poisson_ratio, n.poisson_ratio);
      d.eq(k + ".mu", m.mu, n.mu);
      d.eq(k + ".rolling_resistance", m.rolling_resistance, n.rolling_resistance);
    }
  if (d.sizes("dem.discs", x.discs.size(), y.discs.size()))
    for (std::size_t i = 0; i < x.discs.size(); ++i) {
      const auto &m = x.discs[i], &n = y.discs[i];
      const std::string k = at("dem.discs", i);
      d.vec(k + ".position", m.position, n.position);
      d.vec(k + ".velocity", m.velocity, n.velocity);
      d.eq(k + ".omega", m.angular_velocity, n.angular_velocity);
      d.eq(k + ".radius", m.radius, n.radius);
      d.eq(k + ".material", m.material, n.material);
    }
  if (d.sizes("dem.sources", x.sources.size(), y.sources.size()))
    for (std::size_t i = 0; i < x.sources.size(); ++i) {
      const auto &m = x.sources[i], &n = y.sources[i];
      const std::string k = at("dem.sources", i);
      d.points(k + ".polygon", m.polygon, n.polygon);
      d.eq(k + ".count", m.count, n.count);
      d.eq(k + ".target_fraction", m.target_fraction, n.target_fraction);
      d.eq(k + ".r_min", m.r_min, n.r_min);
      d.eq(k + ".r_max", m.r_max, n.r_max);
      d.eq(k + ".grading.radius", m.grading_radius, n.grading_radius);
      d.eq(k + ".grading.passing", m.grading_passing, n.grading_passing);
      d.eq(k + ".seed", m.seed, n.seed);
      d.eq(k + ".material", m.material, n.material);
      d.vec(k + ".velocity", m.velocity, n.velocity);
    }
  if (d.sizes("dem.boundaries", x.boundaries.size(), y.boundaries.size()))
    for (std::size_t i = 0; i < x.boundaries.size(); ++i) {
      const auto &m = x.boundaries[i], &n = y.boundaries[i];
      const std::string k = at("dem.boundaries", i);
      d.eq(k + ".name", m.name, n.name);
      d.points(k + ".points", m.points, n.points);
      d.eq(k + ".closed", m.closed, n.closed);
      d.eq(k + ".e_n", m.e_n, n.e_n);
      d.eq(k + ".e_t", m.e_t, n.e_t);
      d.eq(k + ".R_t", m.R_t, n.R_t);
      d.eq(k + ".E", m.youngs_modulus, n.youngs_modulus);
      d.eq(k + ".nu", m.poisson_ratio, n.poisson_ratio);
      d.eq(k + ".mu", m.mu, n.mu);
      d.eq(k + ".rolling_resistance", m.rolling_resistance, n.rolling_resistance);
    }
  const CouplingSpec &c = a.coupling, &e = b.coupling;
  d.eq("coupling.enabled", c.enabled, e.enabled);
  d.eq("coupling.mode", c.mode, e.mode);
  d.eq("coupling.pinballs_per_edge", c.pinballs_per_edge, e.pinballs_per_edge);
  d.eq("coupling.pinball_surface", c.pinball_spheres, e.pinball_spheres);
  d.eq("coupling.substeps", c.substeps, e.substeps);
  d.eq("coupling.e_n", c.e_n, e.e_n);
  d.eq("coupling.e_t", c.e_t, e.e_t);
  d.eq("coupling.R_t", c.R_t, e.R_t);
  d.eq("coupling.mu", c.mu, e.mu);
  d.eq("coupling.rolling_resistance", c.rolling_resistance, e.rolling_resistance);
  d.eq("coupling.critical_nodes", c.critical_nodes, e.critical_nodes);
  d.eq("coupling.interface", c.interface_solve, e.interface_solve);
}

void design(Diff& d, const DesignSpec& g, const DesignSpec& h) {
  d.eq("design.enabled", g.enabled, h.enabled);
  for (const auto& f : design_fields()) {
    const std::string key = "design." + std::string(f.key);
    std::visit([&](auto member) { d.eq(key, g.*member, h.*member); }, f.member);
  }
}

}  // namespace

std::vector<std::string> scene_differences(const Scene& a, const Scene& b) {
  std::vector<std::string> out;
  Diff d(out);
  fe(d, a, b);
  analysis(d, a, b);
  dem(d, a, b);
  design(d, a.design, b.design);
  return out;
}

}  // namespace iw
