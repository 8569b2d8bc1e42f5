// `impactwall study`: the cartesian product of a few scene keys, each variant run through
// run_scene, its quantities of interest measured and compared with a reference.
#include "workflows/study.h"
#include "workflows/csv.h"

#include "workflows/pipeline.h"
#include "workflows/validation.h"
#include "core/error.h"
#include "core/io/scene_loader.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace iw {

namespace {

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return {};
  const auto b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

std::string two_digits(int n) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%02d", n);
  return buf;
}

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

/// "KEY=value" overrides of variant `combo` (one value index per axis).
std::vector<std::string> variant_overrides(const StudyOptions& o, const std::vector<int>& combo) {
  std::vector<std::string> out = o.overrides;
  for (std::size_t a = 0; a < o.axes.size(); ++a)
    out.push_back(std::string(o.axes[a].key).append("=").append(o.axes[a].values[combo[a]]));
  return out;
}

std::string describe(const StudyOptions& o, const std::vector<int>& combo) {
  std::string s;
  for (std::size_t a = 0; a < o.axes.size(); ++a) {
    if (!s.empty()) s += ", ";
    s.append(o.axes[a].key).append("=").append(o.axes[a].values[combo[a]]);
  }
  return s;
}

/// The quantities of interest the run has.
void measure(const RunOutcome& out, StudyVariant& v) {
  const FeRunResult& r = out.result;
  if (!r.modes_hz.empty()) v.quantities.push_back({"f1", "Hz", r.modes_hz[0]});
  if (r.modes_hz.size() > 1) v.quantities.push_back({"f2", "Hz", r.modes_hz[1]});
  if (r.steps > 0) {
    for (const auto& p : r.probes)
      v.quantities.push_back({std::string("vm_").append(p.name), "Pa", p.max_von_mises});
    if (out.coupled && !out.coupled->critical.empty())
      v.quantities.push_back({"vm_critical1", "Pa", out.coupled->critical.front().max_von_mises});
    for (const auto& s : r.sections) {
      double m = 0.0;
      for (double x : s.moment) m = std::max(m, std::abs(x));
      v.quantities.push_back({std::string("M_").append(s.name), "N m", m});
    }
  }
  if (out.coupled)
    v.quantities.push_back({"rocks_passed", "-", static_cast<double>(out.coupled->passed)});
  if (out.coupled) {
    v.energy_error = out.coupled->max_relative_energy_error;
  } else if (r.steps > 0) {
    v.energy_error = r.max_relative_energy_error;
  } else if (out.dem) {
    v.energy_error = out.dem->max_relative_energy_error;
  }
  v.steps = r.steps > 0 ? r.steps : (out.dem ? out.dem->steps : 0);
}

/// Timoshenko (kappa = 5/6) f1, f2 of the scene's rectangular body as a simply supported beam,
/// by the validation suite's formula.
std::vector<StudyQuantity> analytic_reference(const Scene& scene) {
  const BodySpec& body = single_fe_body(scene);
  if (body.geometry.type != GeometryType::rectangle)
    throw InputError("--reference analytic needs a rectangular body (the simply supported beam "
                     "of samples/beam_modes.toml)");
  const MaterialSpec& mat = scene.material(body.material);
  std::vector<StudyQuantity> ref;
  for (int n = 1; n <= 2; ++n)
    ref.push_back({n == 1 ? "f1" : "f2", "Hz",
                   timoshenko_frequency(n, body.geometry.width, body.geometry.height,
                                        mat.youngs_modulus, mat.poisson_ratio, mat.density,
                                        5.0 / 6.0)});
  return ref;
}

void compute_errors(StudyVariant& v, const std::vector<StudyQuantity>& ref) {
  v.errors.assign(v.quantities.size(), std::nullopt);
  if (v.status != "ok") return;
  for (std::size_t q = 0; q < v.quantities.size(); ++q)
    for (const auto& r : ref)
      if (r.name == v.quantities[q].name && r.value != 0.0)
        v.errors[q] = std::abs(v.quantities[q].value - r.value) / std::abs(r.value);
}

const StudyQuantity* find(const StudyVariant& v, const std::string& name, std::size_t* at) {
  for (std::size_t q = 0; q < v.quantities.size(); ++q)
    if (v.quantities[q].name == name) {
      *at = q;
      return &v.quantities[q];
    }
  return nullptr;
}

}  // namespace

StudyAxis parse_study_axis(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || trim(text.substr(0, eq)).empty())
    throw InputError(std::string("--vary ").append(text).append(
        ": expected KEY=v1,v2,... (e.g. --vary bodies[0].geometry.element_size=0.5,0.25)"));
  StudyAxis axis;
  axis.key = trim(text.substr(0, eq));
  const std::string rest = text.substr(eq + 1);
  std::string cur;
  int depth = 0;
  char quote = 0;
  auto flush = [&] {
    const std::string v = trim(cur);
    if (v.empty())
      throw InputError(std::string("--vary ").append(text).append(": empty value in the list"));
    axis.values.push_back(v);
    cur.clear();
  };
  for (char c : rest) {
    if (quote != 0) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if (c == ']' || c == '}') {
      --depth;
    } else if (c == ',' && depth == 0) {
      flush();
      continue;
    }
    cur += c;
  }
  flush();
  return axis;
}

namespace {

// The combinations of the axes' values, first axis outermost (slowest), last axis innermost.
std::vector<std::vector<int>> study_combinations(const std::vector<StudyAxis>& axes) {
  std::vector<std::vector<int>> combos(1);
  for (const auto& axis : axes) {
    std::vector<std::vector<int>> next;
    for (const auto& c : combos)
      for (std::size_t k = 0; k < axis.values.size(); ++k) {
        auto d = c;
        d.push_back(static_cast<int>(k));
        next.push_back(d);
      }
    combos = std::move(next);
  }
  return combos;
}

// Every variant's scene, loaded first: a bad key or value is an input error before anything
// runs.
std::vector<Scene> variant_scenes(const StudyOptions& o,
                                  const std::vector<std::vector<int>>& combos) {
  std::vector<Scene> scenes;
  for (std::size_t i = 0; i < combos.size(); ++i) {
    try {
      scenes.push_back(load_scene_file(o.scene_path, variant_overrides(o, combos[i])));
    } catch (const InputError& e) {
      throw InputError(std::string("variant ").append(two_digits(static_cast<int>(i) + 1))
                           .append(" (").append(describe(o, combos[i])).append("): ")
                           .append(e.what()));
    }
  }
  return scenes;
}

// Variant `index` (1-based) of `total`: its `run` output in its folder, its quantities and wall
// time, and its two log lines. A variant that fails is kept with its message.
StudyVariant run_variant(const StudyOptions& o, const std::vector<int>& combo, int index,
                         int total, const Scene& scene) {
  namespace fs = std::filesystem;
  auto log = [&](const std::string& s) { if (o.log) o.log(s); };
  StudyVariant v;
  v.index = index;
  for (std::size_t a = 0; a < o.axes.size(); ++a) v.values.push_back(o.axes[a].values[combo[a]]);
  v.dir = (fs::path(o.out_dir) / std::string("variant_").append(two_digits(v.index))).string();
  log(std::string("variant ").append(two_digits(v.index)).append("/")
          .append(two_digits(total)).append("  ").append(describe(o, combo)));
  RunOptions ro;
  ro.out_dir = v.dir;
  ro.cancel = o.cancel;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    const RunOutcome out = run_scene(scene, ro);
    measure(out, v);
    if (out.cancelled) {
      v.status = "cancelled";
      const double t = out.coupled ? out.coupled->time_reached
                       : out.dem   ? out.dem->time_reached
                                   : out.result.time_reached;
      v.message = std::string("stopped at t = ").append(fmt("%.6g", t))
                      .append(" s; its values cover the run up to there");
    }
  } catch (const SolverError& e) {
    v.status = "failed";
    v.message = e.what();
  } catch (const InputError& e) {
    // Refused only once computed (a step above the critical one, a probe outside the mesh):
    // the variant cannot be computed; the others still can.
    v.status = "failed";
    v.message = e.what();
  }
  v.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  log(std::string("           ").append(v.status).append(fmt(", %.2f s", v.wall_time_s))
          .append(v.message.empty() ? "" : ": ").append(v.message));
  return v;
}

// The reference of the errors (each variant's analytic values, or the last variant's) and
// every variant's errors against it.
void set_reference(const StudyOptions& o, const std::vector<std::vector<StudyQuantity>>& analytic,
                   StudyResult& res) {
  if (o.reference == StudyReference::analytic) {
    res.reference_note = "analytic: Timoshenko (kappa = 5/6) f1, f2 of each variant's beam "
                         "(workflows/validation.cpp); other quantities have no reference. Wall-time "
                         "ratios against the last variant";
    if (!analytic.empty()) res.reference = analytic.back();
    for (auto& v : res.variants) compute_errors(v, analytic[v.index - 1]);
    if (!res.variants.empty() && res.variants.back().index == res.total_variants &&
        res.variants.back().status == "ok")
      res.reference_index = res.total_variants;
  } else {
    const int last = res.total_variants;
    const bool have = !res.variants.empty() && res.variants.back().index == last &&
                      res.variants.back().status == "ok";
    if (have) {
      res.reference_index = last;
      res.reference = res.variants.back().quantities;
      res.reference_note = std::string("finest: variant ").append(two_digits(last))
                               .append(", the last combination (every varied key at its last "
                                       "value)");
    } else {
      res.reference_note = std::string("finest: variant ").append(two_digits(last)).append(
          res.cancelled ? " was not run (the study was stopped): no errors"
                        : " failed: no errors");
    }
    for (auto& v : res.variants) compute_errors(v, res.reference);
  }
}

}  // namespace

StudyResult run_study(const StudyOptions& o) {
  if (o.axes.empty()) throw InputError("study needs at least one --vary KEY=v1,v2,...");
  StudyResult res;
  res.axes = o.axes;
  const std::vector<std::vector<int>> combos = study_combinations(o.axes);
  res.total_variants = static_cast<int>(combos.size());
  const std::vector<Scene> scenes = variant_scenes(o, combos);
  std::vector<std::vector<StudyQuantity>> analytic;
  if (o.reference == StudyReference::analytic)
    for (const auto& s : scenes) analytic.push_back(analytic_reference(s));

  for (std::size_t i = 0; i < combos.size(); ++i) {
    if (cancel_requested(o.cancel)) {
      res.cancelled = true;
      break;
    }
    StudyVariant v =
        run_variant(o, combos[i], static_cast<int>(i) + 1, res.total_variants, scenes[i]);
    for (const auto& q : v.quantities)
      if (std::find(res.quantity_names.begin(), res.quantity_names.end(), q.name) ==
          res.quantity_names.end()) {
        res.quantity_names.push_back(q.name);
        res.quantity_units.push_back(q.unit);
      }
    res.variants.push_back(std::move(v));
    if (res.variants.back().status == "cancelled") {
      res.cancelled = true;
      break;
    }
  }
  set_reference(o, analytic, res);
  return res;
}

std::string StudyResult::table() const {
  // Columns: variant, the axes, then per quantity its value and error, energy error, steps,
  // wall time and its ratio to the reference run, status.
  std::vector<std::string> head = {"variant"};
  for (const auto& a : axes) head.push_back(a.key);
  for (std::size_t q = 0; q < quantity_names.size(); ++q) {
    head.push_back(std::string(quantity_names[q]).append(" [").append(quantity_units[q]).append("]"));
    head.push_back("err");
  }
  for (const char* h : {"energy_err", "steps", "wall_s", "wall/ref", "status"}) head.push_back(h);
  double ref_wall = 0.0;
  for (const auto& v : variants)
    if (v.index == reference_index) ref_wall = v.wall_time_s;

  std::vector<std::vector<std::string>> rows;
  for (const auto& v : variants) {
    std::vector<std::string> row = {two_digits(v.index) + (v.index == reference_index ? "*" : "")};
    for (const auto& x : v.values) row.push_back(x);
    for (const auto& name : quantity_names) {
      std::size_t at = 0;
      const StudyQuantity* q = find(v, name, &at);
      row.push_back(q ? fmt("%.6g", q->value) : "-");
      row.push_back(q && v.errors.size() > at && v.errors[at] ? fmt("%.2e", *v.errors[at]) : "-");
    }
    row.push_back(v.status == "failed" ? "-" : fmt("%.1e", v.energy_error));
    row.push_back(v.status == "failed" ? "-" : std::to_string(v.steps));
    row.push_back(fmt("%.2f", v.wall_time_s));
    row.push_back(ref_wall > 0 ? fmt("%.3f", v.wall_time_s / ref_wall) : "-");
    row.push_back(v.status);
    rows.push_back(row);
  }
  std::vector<std::size_t> width(head.size(), 0);
  for (std::size_t c = 0; c < head.size(); ++c) {
    width[c] = head[c].size();
    for (const auto& r : rows) width[c] = std::max(width[c], r[c].size());
  }
  std::string out;
  auto line = [&](const std::vector<std::string>& r) {
    for (std::size_t c = 0; c < r.size(); ++c) {
      out += r[c];
      if (c + 1 < r.size()) out += std::string(width[c] - r[c].size() + 2, ' ');
    }
    out += "\n";
  };
  line(head);
  for (const auto& r : rows) line(r);
  out.append("reference: ").append(reference_note).append("\n");
  for (const auto& v : variants)
    if (!v.message.empty())
      out.append("variant ").append(two_digits(v.index)).append(" ").append(v.status).append(": ")
          .append(v.message).append("\n");
  if (cancelled)
    out.append(std::string("stopped: ").append(std::to_string(variants.size())).append(" of ")
                   .append(std::to_string(total_variants)).append(" variants run\n"));
  return out;
}

void StudyResult::write_csv(const std::string& path) const {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path);
  double ref_wall = 0.0;
  for (const auto& v : variants)
    if (v.index == reference_index) ref_wall = v.wall_time_s;
  f << "variant";
  for (const auto& a : axes) f << "," << csv_field(a.key);
  f << ",status";
  for (std::size_t q = 0; q < quantity_names.size(); ++q)
  {
    // Column names carry the unit: f1_Hz, vm_quarter_span_Pa, M_left_support_Nm, rocks_passed.
    std::string unit = quantity_units[q] == "-" ? "" : "_" + quantity_units[q];
    unit.erase(std::remove(unit.begin(), unit.end(), ' '), unit.end());
    f << "," << csv_field(quantity_names[q] + unit) << "," << csv_field(quantity_names[q] + "_rel_error");
  }
  f << ",energy_balance_error,steps,wall_time_s,wall_time_ratio,message\n";
  for (const auto& v : variants) {
    f << v.index;
    for (const auto& x : v.values) f << "," << csv_field(x);
    f << "," << v.status;
    for (const auto& name : quantity_names) {
      std::size_t at = 0;
      const StudyQuantity* q = find(v, name, &at);
      f << ",";
      if (q) f << fmt("%.10g", q->value);
      f << ",";
      if (q && v.errors.size() > at && v.errors[at]) f << fmt("%.6e", *v.errors[at]);
    }
    f << "," << (v.status == "failed" ? "" : fmt("%.6e", v.energy_error)) << "," << v.steps << ","
      << fmt("%.4f", v.wall_time_s) << ","
      << (ref_wall > 0 ? fmt("%.4f", v.wall_time_s / ref_wall) : "") << ","
      << csv_field(v.message) << "\n";
  }
  if (!f) throw std::runtime_error("cannot write " + path);
}

}  // namespace iw
