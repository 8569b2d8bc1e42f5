// Beam-mode validation (Teixeira et al., section 5.1): modal frequencies of T3 and T6 over a mesh sequence
// against Euler-Bernoulli, Timoshenko and the Richardson-extrapolated 2D value, and the
// frequencies read off the transient response's spectrum against the modal ones.
#include "workflows/validation.h"

#include "workflows/pipeline.h"
#include "workflows/validation_dem.h"
#include "core/error.h"
#include "core/io/scene_loader.h"
#include "core/sim/coupled_analysis.h"
#include "core/sim/fe_analysis.h"
#include "core/stability/rigid_block.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <numbers>
#include <sstream>

namespace iw {

void append_rigid_block_validation(ValidationReport& report) {
  // A 0.5 m x 1 m concrete block (docs/design-checks.md, "Validation rows").
  const double width = 0.5, height = 1.0, g = 9.81, mu = 0.6;
  FeMesh mesh;
  mesh.nodes.resize(4, 2);
  mesh.nodes << 0.0, 0.0, width, 0.0, width, height, 0.0, height;
  mesh.elements.resize(2, 3);
  mesh.elements << 0, 1, 2, 0, 2, 3;
  const RigidBlock b = rigid_block_of(mesh, 2400.0, 1.0, g);
  auto row = [&](const std::string& q, double value, double reference, const std::string& unit,
                 const std::string& note) {
    ValidationRow r;
    r.case_name = "rigid_block";
    r.quantity = q;
    r.element = "rigid";
    r.mesh = "0.5 x 1 m";
    r.value = value;
    r.unit = unit;
    r.versus = "analytic";
    r.analytic = reference;
    r.error_percent = 100.0 * (value - reference) / reference;
    r.tolerance_percent = 2.0;
    r.pass = std::abs(r.error_percent) <= r.tolerance_percent;
    r.note = note;
    report.rows.push_back(r);
  };
  const double v0 = 0.5;
  const SlidingResponse slide =
      coulomb_sliding(b, single_impulse(b.mass * v0, 0.2, 1e-4, 1e-3, 1.0), mu);
  row("slide after an impulse", slide.max_displacement, v0 * v0 / (2.0 * mu * g), "m",
      "Coulomb block (Newmark 1965): v0 = J / M = 0.5 m/s, mu = 0.6, d = v0^2 / (2 mu g)");
  // Housner (1963): overturns from rest when omega0 > p sqrt(2 (1 - cos alpha)).
  const double rr = std::hypot(width / 2, height / 2), alpha = std::atan(width / height);
  const double omega_c = std::sqrt(3.0 * g / (4.0 * rr)) * std::sqrt(2.0 * (1.0 - std::cos(alpha)));
  const double y = 0.9 * height, io = 4.0 / 3.0 * b.mass * rr * rr;
  auto overturns = [&](double j) {
    return housner_rocking(b, single_impulse(j, y, 1e-5, 1e-3, 4.0)).overturned;
  };
  double lo = 0.5 * io * omega_c / y, hi = 2.0 * io * omega_c / y;
  for (int it = 0; it < 30; ++it) (overturns(0.5 * (lo + hi)) ? hi : lo) = 0.5 * (lo + hi);
  row("overturning omega0", 0.5 * (lo + hi) * y / io, omega_c, "rad/s",
      "Housner (1963) rocking block: the impulse at 0.9 h that just overturns it, I_O omega0 = J y");
}
namespace {

constexpr double pi = std::numbers::pi;

/// Indices of the bending modes: those whose transverse motion dominates (sum uy^2 > sum ux^2);
/// the lowest axial mode of the pinned-roller beam sits between bending modes 2 and 3.
std::vector<int> bending_modes(const ModalResult& modal) {
  std::vector<int> out;
  for (Eigen::Index k = 0; k < modal.shapes.cols(); ++k) {
    double ux = 0.0, uy = 0.0;
    for (Eigen::Index i = 0; i + 1 < modal.shapes.rows(); i += 2) {
      ux += modal.shapes(i, k) * modal.shapes(i, k);
      uy += modal.shapes(i + 1, k) * modal.shapes(i + 1, k);
    }
    if (uy > ux) out.push_back(static_cast<int>(k));
  }
  return out;
}

std::string fmt(double v, int precision = 4) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(precision);
  s << v;
  return s.str();
}

}  // namespace

double euler_bernoulli_frequency(int n, double length, double depth, double e, double rho) {
  const double inertia = depth * depth * depth / 12.0, area = depth;  // per unit thickness
  return n * n * pi / (2.0 * length * length) * std::sqrt(e * inertia / (rho * area));
}

double timoshenko_frequency(int n, double length, double depth, double e, double nu, double rho,
                            double kappa) {
  const double inertia = depth * depth * depth / 12.0, area = depth;
  const double g = e / (2.0 * (1.0 + nu)), k = n * pi / length;
  // (rho^2 I / (kappa G)) w^4 - (rho A + rho I k^2 + E I rho k^2 / (kappa G)) w^2 + E I k^4 = 0
  const double a = rho * rho * inertia / (kappa * g);
  const double b = rho * area + rho * inertia * k * k + e * inertia * rho * k * k / (kappa * g);
  const double c = e * inertia * std::pow(k, 4);
  const double w2 = (b - std::sqrt(b * b - 4.0 * a * c)) / (2.0 * a);
  return std::sqrt(w2) / (2.0 * pi);
}

double richardson(const std::vector<double>& v, double expected_order, double* order) {
  const std::size_t n = v.size();
  if (n < 3) {
    if (order) *order = expected_order;
    const double r = std::pow(2.0, expected_order);
    return n == 2 ? v[1] + (v[1] - v[0]) / (r - 1.0) : v.back();
  }
  const double d1 = v[n - 2] - v[n - 3], d2 = v[n - 1] - v[n - 2];
  double p = expected_order;
  if (d1 != 0.0 && d2 != 0.0 && d1 / d2 > 1.0) p = std::log2(d1 / d2);
  if (order) *order = p;
  return v[n - 1] + d2 / (std::pow(2.0, p) - 1.0);
}

std::vector<double> spectral_peaks(const std::vector<double>& signal, double dt, double f_min,
                                   double f_max, double threshold) {
  const std::size_t n = signal.size();
  double mean = 0.0;
  for (double s : signal) mean += s;
  mean /= static_cast<double>(n);
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double w = 0.5 - 0.5 * std::cos(2.0 * pi * static_cast<double>(i) / (n - 1.0));
    x[i] = w * (signal[i] - mean);
  }
  auto amplitude = [&](double f) {
    // Goertzel-style recurrence: one real multiply-add per sample.
    const double w = 2.0 * pi * f * dt, coeff = 2.0 * std::cos(w);
    double s1 = 0.0, s2 = 0.0;
    for (double xi : x) {
      const double s0 = xi + coeff * s1 - s2;
      s2 = s1;
      s1 = s0;
    }
    return std::sqrt(std::max(0.0, s1 * s1 + s2 * s2 - coeff * s1 * s2));
  };
  const double resolution = 1.0 / (static_cast<double>(n) * dt);
  const double df = resolution / 8.0;
  std::vector<double> fs, as;
  for (double f = f_min; f <= f_max; f += df) {
    fs.push_back(f);
    as.push_back(amplitude(f));
  }
  const double top = *std::max_element(as.begin(), as.end());
  std::vector<double> peaks;
  for (std::size_t i = 1; i + 1 < as.size(); ++i) {
    if (!(as[i] > as[i - 1] && as[i] >= as[i + 1] && as[i] > threshold * top)) continue;
    // Refine by golden-section search on [f - df, f + df].
    double a = fs[i - 1], b = fs[i + 1];
    const double g = (std::sqrt(5.0) - 1.0) / 2.0;
    for (int it = 0; it < 40; ++it) {
      const double c = b - g * (b - a), d = a + g * (b - a);
      if (amplitude(c) > amplitude(d)) b = d; else a = c;
    }
    peaks.push_back(0.5 * (a + b));
  }
  return peaks;
}

bool ValidationReport::all_pass() const {
  return std::all_of(rows.begin(), rows.end(),
                     [](const ValidationRow& r) { return r.indicative || r.pass; });
}

std::string ValidationReport::table() const {
  std::ostringstream s;
  char line[768];
  // The case and quantity columns as wide as their longest entry.
  int wc = 11, wq = 14;
  for (const auto& r : rows) {
    wc = std::max(wc, static_cast<int>(r.case_name.size()));
    wq = std::max(wq, static_cast<int>(r.quantity.size()));
  }
  const char* format = "%-*s %-*s %-3s %-26s %10s %9s %9s %9s %9s %8s %-9s %s\n";
  std::snprintf(line, sizeof line, format, wc, "case", wq, "quantity", "el", "mesh", "value",
                "EB err%", "Tim err%", "conv err%", "ana err%", "tol%", "result", "note");
  s << line;
  auto err = [](double v, double ref) {
    return ref != 0.0 ? fmt(100.0 * (v - ref) / ref, 3) : std::string("-");
  };
  for (const auto& r : rows) {
    std::snprintf(line, sizeof line, format, wc, r.case_name.c_str(), wq, r.quantity.c_str(),
                  r.element.c_str(), r.mesh.c_str(),
                  (fmt(r.value, 3) + " " + r.unit).c_str(), err(r.value, r.euler_bernoulli).c_str(),
                  err(r.value, r.timoshenko).c_str(), err(r.value, r.converged).c_str(),
                  err(r.value, r.analytic).c_str(),
                  r.indicative ? "-" : fmt(r.tolerance_percent, 2).c_str(),
                  r.indicative ? "info" : r.pass ? "pass" : "FAIL", r.note.c_str());
    s << line;
  }
  const auto failed = std::count_if(rows.begin(), rows.end(),
                                    [](auto& r) { return !r.indicative && !r.pass; });
  const auto info = std::count_if(rows.begin(), rows.end(), [](auto& r) { return r.indicative; });
  s << (rows.size() - static_cast<std::size_t>(failed + info)) << " passed, " << failed
    << " failed, " << info << " for information only (not in the verdict)\n";
  return s.str();
}

std::string ValidationReport::json() const {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& r : rows)
    j.push_back({{"case", r.case_name}, {"quantity", r.quantity}, {"element", r.element},
                 {"mesh", r.mesh}, {"value", r.value}, {"unit", r.unit},
                 {"euler_bernoulli", r.euler_bernoulli}, {"timoshenko", r.timoshenko},
                 {"converged", r.converged}, {"analytic", r.analytic}, {"versus", r.versus},
                 {"error_percent", r.error_percent}, {"tolerance_percent", r.tolerance_percent},
                 {"pass", r.pass}, {"indicative", r.indicative}, {"note", r.note}});
  return nlohmann::json{{"rows", j}, {"all_pass", all_pass()}}.dump(2);
}

namespace {

/// The beam of samples/beam_modes.toml and its closed-form frequencies (modes 1 and 2).
struct Beam {
  std::string path;
  Scene base;
  double eb[2] = {0.0, 0.0}, tim[2] = {0.0, 0.0};   ///< Euler-Bernoulli, Timoshenko [Hz]
  const BodySpec& body() const { return base.bodies.front(); }
};

Beam load_beam(const std::string& samples_dir) {
  Beam b;
  b.path = (std::filesystem::path(samples_dir) / "beam_modes.toml").string();
  b.base = load_scene_file(b.path);
  const BodySpec& body = b.body();
  const MaterialSpec& mat = b.base.material(body.material);
  const double length = body.geometry.width, depth = body.geometry.height;
  const double e = mat.youngs_modulus, nu = mat.poisson_ratio, rho = mat.density;
  for (int k = 0; k < 2; ++k) {
    b.eb[k] = euler_bernoulli_frequency(k + 1, length, depth, e, rho);
    b.tim[k] = timoshenko_frequency(k + 1, length, depth, e, nu, rho, 5.0 / 6.0);
  }
  return b;
}

struct Sequence {
  std::string support;
  int order;
  std::vector<double> sizes;
};

struct Level {
  double h;
  int dofs;
  double f[2];
};

using Log = std::function<void(const std::string&)>;

/// The mesh sequences of each support model and element order.
std::vector<Sequence> beam_sequences(bool quick) {
  // Two support models. "face": u_y = 0 on the whole end faces and u_x = 0 at the left
  // mid-height node; the 2D problem then has the separable solution u_x ~ cos(n pi x / L),
  // u_y ~ sin(n pi x / L), no singularity, and the mesh sequence converges algebraically, so
  // Richardson extrapolation gives the mesh-converged 2D value. "point" (the sample, as in the
  // paper): pin and roller at the mid-height nodes; a concentrated reaction has a logarithmic
  // displacement singularity in 2D, so the frequency keeps falling by a constant amount per
  // halving of h and has no mesh-converged limit: the table shows that drift.
  // (Built with push_back: GCC 12 gives a false maybe-uninitialized warning on a braced list of
  // structs holding strings.)
  std::vector<Sequence> sequences;
  auto add = [&](const char* support, int order, std::vector<double> sizes) {
    Sequence seq;
    seq.support = support;
    seq.order = order;
    seq.sizes = std::move(sizes);
    sequences.push_back(std::move(seq));
  };
  if (quick) {
    add("face", 1, {0.25, 0.125, 0.0625});
    add("face", 2, {0.5, 0.25, 0.125});
    add("point", 2, {0.5, 0.25, 0.125});
  } else {
    add("face", 1, {0.125, 0.0625, 0.03125});
    add("face", 2, {0.5, 0.25, 0.125, 0.0625});
    add("point", 2, {0.5, 0.25, 0.125, 0.0625});
  }
  return sequences;
}

/// The first two bending frequencies of the beam on each mesh of each sequence.
std::vector<std::vector<Level>> beam_levels(const Beam& beam, const std::vector<Sequence>& sequences,
                                            const Log& log) {
  std::vector<std::vector<Level>> levels(sequences.size());
  for (std::size_t s = 0; s < sequences.size(); ++s)
    for (double h : sequences[s].sizes) {
      Scene scene = beam.base;
      scene.transient.enabled = false;
      scene.static_analysis.enabled = false;
      scene.output = OutputSpec{};
      scene.modal.enabled = true;
      scene.modal.n_modes = 4;
      scene.bodies.front().order = sequences[s].order;
      scene.bodies.front().geometry.structured = true;
      scene.bodies.front().geometry.element_size = h;
      scene.bodies.front().geometry.element_count = 0;
      if (sequences[s].support == "face") {
        scene.supports.clear();
        for (const char* set : {"left", "left_mid", "right"}) {
          SupportSpec support;
          support.body = beam.body().name;
          support.set = set;
          support.fix_x = std::string(set) == "left_mid";
          support.fix_y = !support.fix_x;
          scene.supports.push_back(support);
        }
      }
      FeAnalysis analysis(scene, mesh_scene_body(scene));
      const FeRunResult r = analysis.run(nullptr);
      const std::vector<int> bending = bending_modes(*r.modal);
      Level level{h, analysis.model().n_free(), {0.0, 0.0}};
      for (int k = 0; k < 2 && k < static_cast<int>(bending.size()); ++k)
        level.f[k] = r.modal->frequency_hz[bending[k]];
      log("beam_modes: " + sequences[s].support + " supports, T" +
          std::string(sequences[s].order == 1 ? "3" : "6") + " h = " + fmt(h, 5) + " m, " +
          std::to_string(level.dofs) + " DOFs: f1 = " + fmt(level.f[0]) + " Hz, f2 = " +
          fmt(level.f[1]) + " Hz");
      levels[s].push_back(level);
    }

  return levels;
}

/// The modal rows: each mesh of each sequence against the converged 2D value (face
/// supports) or, for information, Timoshenko (point supports).
void append_beam_mode_rows(ValidationReport& report, const Beam& beam,
                           const std::vector<Sequence>& sequences,
                           const std::vector<std::vector<Level>>& levels,
                           const double converged[2]) {
  const double* eb = beam.eb;
  const double* tim = beam.tim;
  for (std::size_t s = 0; s < sequences.size(); ++s) {
    const bool is_t6 = sequences[s].order == 2;
    const bool face = sequences[s].support == "face";
    for (int k = 0; k < 2; ++k) {
      std::vector<double> values;
      for (const auto& l : levels[s]) values.push_back(l.f[k]);
      double observed = 0.0;
      richardson(values, is_t6 ? 4.0 : 2.0, &observed);
      for (std::size_t i = 0; i < levels[s].size(); ++i) {
        const Level& l = levels[s][i];
        ValidationRow row;
        row.case_name = face ? "beam_face" : "beam_point";
        row.quantity = std::string("f").append(std::to_string(k + 1)).append(" modal");
        row.element = is_t6 ? "T6" : "T3";
        row.mesh = "h=" + fmt(l.h, 4) + " m, " + std::to_string(l.dofs) + " DOF";
        row.value = l.f[k];
        row.unit = "Hz";
        row.euler_bernoulli = eb[k];
        row.timoshenko = tim[k];
        const bool finest = i + 1 == levels[s].size();
        if (face) {
          row.converged = converged[k];
          row.versus = "converged";
          row.error_percent = 100.0 * (l.f[k] - converged[k]) / converged[k];
          if (finest) {
            // T6 on its finest mesh within 0.5 % of the converged 2D value; T3 shows its
            // convergence: observed order within 0.5 of the theoretical 2.
            row.tolerance_percent = is_t6 ? 0.5 : 100.0;
            row.pass = is_t6 ? std::abs(row.error_percent) <= 0.5
                             : std::abs(observed - 2.0) <= 0.5;
            row.note = "observed order " + fmt(observed, 2) + " (theory " + (is_t6 ? "4" : "2") +
                       ")";
          } else {
            row.tolerance_percent = 100.0;
            row.pass = std::abs(levels[s][i + 1].f[k] - converged[k]) < std::abs(l.f[k] - converged[k]);
            row.note = "error must shrink on refinement";
          }
        } else {
          // Point supports: compared with Timoshenko for information only (a point support
          // has no mesh-converged limit, so no reference the row could be held to); the
          // drift per halving is reported in the note.
          row.versus = "timoshenko";
          row.error_percent = 100.0 * (l.f[k] - tim[k]) / tim[k];
          row.tolerance_percent = 0.5;
          row.indicative = true;
          if (i > 0) {
            const double drift = 100.0 * (l.f[k] - levels[s][i - 1].f[k]) / levels[s][i - 1].f[k];
            row.pass = std::abs(drift) <= 0.5;
            row.note = "change from h=" + fmt(levels[s][i - 1].h, 4) + ": " + fmt(drift, 3) +
                       " % (log singularity of the point supports)";
          } else {
            row.pass = std::isfinite(l.f[k]) && l.f[k] > 0.0;
            row.note = "point supports have no mesh-converged limit";
          }
        }
        report.rows.push_back(row);
      }
    }
  }

}

  // Transient: the sample's suddenly applied load (at quarter span, so that the antisymmetric
  // mode 2 is excited as well as mode 1), frequencies from the spectrum of the quarter-span
  // displacement, against the modal frequencies of the same mesh.
void append_beam_transient_rows(ValidationReport& report, const Beam& beam, bool quick,
                                const double converged[2], const Log& log) {
  const double* eb = beam.eb;
  const double* tim = beam.tim;
  const Scene& base = beam.base;
  const BodySpec& body = beam.body();
  const std::string& path = beam.path;
  Scene scene = base;
  scene.modal.enabled = true;
  scene.modal.n_modes = 4;
  scene.output.snapshots.clear();
  if (quick) scene.transient.duration = std::min(scene.transient.duration, 0.12);
  FeAnalysis analysis(scene, mesh_scene_body(scene));
  const FeRunResult r = analysis.run(nullptr);
  const std::vector<int> bending = bending_modes(*r.modal);
  const ProbeHistory* probe = nullptr;
  for (const auto& p : r.probes)
    if (p.name == "quarter_span") probe = &p;
  if (!probe) throw InputError(path + ": output.probes: the validation needs a probe 'quarter_span'");
  const std::vector<double> peaks =
      spectral_peaks(probe->uy, scene.transient.dt * scene.output.probe_every, 10.0, 400.0, 0.03);
  log("beam_modes: transient spectrum peaks:" +
      [&] { std::string s; for (double p : peaks) s += " " + fmt(p, 2); return s; }() + " Hz");
  for (int k = 0; k < 2; ++k) {
    ValidationRow row;
    row.case_name = "beam_point";
    row.quantity = "f" + std::to_string(k + 1) + " transient";
    row.element = body.order == 1 ? "T3" : "T6";
    row.mesh = "sample mesh, " + std::to_string(analysis.model().n_free()) + " DOF";
    row.unit = "Hz";
    row.euler_bernoulli = eb[k];
    row.timoshenko = tim[k];
    row.converged = converged[k];
    const double modal_f = r.modal->frequency_hz[bending.at(static_cast<std::size_t>(k))];
    row.versus = "modal";
    row.tolerance_percent = 0.5;
    if (static_cast<int>(peaks.size()) > k) {
      row.value = peaks[static_cast<std::size_t>(k)];
      row.error_percent = 100.0 * (row.value - modal_f) / modal_f;
      row.pass = std::abs(row.error_percent) <= row.tolerance_percent;
    }
    row.note = "vs modal " + fmt(modal_f, 3) + " Hz on the same mesh: " +
               fmt(row.error_percent, 3) + " %";
    report.rows.push_back(row);
  }
}

  // Beam struck by two discs (Teixeira et al., section 5.1, figure 4): the FE-DEM coupled response. The blows are
  // antisymmetric, so mode 2 rings and mode 1 stays quiet; the frequency read off the spectrum
  // of the quarter-span deflection is compared with the modal f2 of the same mesh.
void append_beam_impact_row(ValidationReport& report, const Beam& beam,
                            const std::string& samples_dir, const Log& log) {
  const double* eb = beam.eb;
  const double* tim = beam.tim;
  const BodySpec& body = beam.body();
  const std::string impact_path =
      (std::filesystem::path(samples_dir) / "beam_impact.toml").string();
  log("beam_impact: two discs strike the beam (coupled run)");
  const Scene scene = load_scene_file(impact_path);
  CoupledAnalysis analysis(scene, mesh_scene_body(scene), scene_discs(scene));
  const CoupledRunResult r = analysis.run(nullptr);
  const ProbeHistory* probe = nullptr;
  for (const auto& p : r.fe.probes)
    if (p.name == "quarter_span") probe = &p;
  if (!probe || !r.fe.modal)
    throw InputError(impact_path + ": the validation needs [analysis.modal] and a probe "
                                   "'quarter_span'");
  const std::vector<int> bending = bending_modes(*r.fe.modal);
  const double f1 = r.fe.modal->frequency_hz[bending.at(0)];
  const double f2 = r.fe.modal->frequency_hz[bending.at(1)];
  const std::vector<double> peaks = spectral_peaks(
      probe->uy, scene.transient.dt * scene.output.probe_every, 10.0, 400.0, 0.03);
  log("beam_impact: response spectrum peaks:" +
      [&] { std::string s; for (double p : peaks) s += " " + fmt(p, 2); return s; }() + " Hz");
  ValidationRow row;
  row.case_name = "beam_impact";
  row.quantity = "f2 response";
  row.element = body.order == 1 ? "T3" : "T6";
  row.mesh = "sample mesh, " + std::to_string(analysis.fe().model().n_free()) + " DOF";
  row.unit = "Hz";
  row.euler_bernoulli = eb[1];
  row.timoshenko = tim[1];
  row.versus = "modal";
  row.tolerance_percent = 0.5;
  // The strongest peak near f2, and no peak near f1 (the symmetric mode is not excited).
  double best = 0.0;
  bool mode1 = false;
  for (double p : peaks) {
    if (std::abs(p - f2) < std::abs(best - f2)) best = p;
    if (std::abs(p - f1) < 0.05 * f1) mode1 = true;
  }
  row.value = best;
  row.error_percent = 100.0 * (best - f2) / f2;
  row.pass = best > 0.0 && std::abs(row.error_percent) <= row.tolerance_percent && !mode1;
  row.note = "vs modal " + fmt(f2, 3) + " Hz on the same mesh; mode 1 (" + fmt(f1, 3) +
             " Hz) " + (mode1 ? "excited (should not be)" : "not excited") +
             "; coupled energy error " + fmt(100.0 * r.max_relative_energy_error, 2) + " %";
  report.rows.push_back(row);
}

  // One rock against the paper's wall (samples/one_rock.toml): where the energy the rock loses
  // went (docs/validation.md, "The wall's side"). Parts: the rock's dashpots and sliding (the
  // DEM ledger), the wall's vibration at the end (kinetic + strain) and what the wall itself
  // dissipated (Rayleigh damping, SS22's numerical dissipation), and the interface error (work
  // of the rocks on the wall less the work the wall received). Reference: they add up to the
  // rock's loss; tolerance 1 %.
void append_one_rock_row(ValidationReport& report, const std::string& samples_dir,
                         const Log& log) {
  const std::string path =
      (std::filesystem::path(samples_dir) / "one_rock.toml").string();
  log("one_rock: where the rock's energy goes (coupled run)");
  const Scene scene = load_scene_file(path);
  CoupledAnalysis analysis(scene, mesh_scene_body(scene), scene_discs(scene));
  const CoupledRunResult r = analysis.run(nullptr);
  const DemEnergy& e = r.dem.final_energy;
  const double loss = r.dem.initial_energy - e.kinetic - e.potential - e.spring_normal -
                      e.spring_tangential;
  const double rock = e.damping_normal + e.damping_tangential;
  const double sliding = e.friction + e.rolling + e.drag;
  const FeAnalysis& fe = analysis.fe();
  const double vibration = fe.kinetic_energy() + fe.strain_energy() - fe.initial_strain_energy();
  const double wall_loss = fe.rayleigh_dissipation() + fe.numerical_dissipation();
  const double interface = r.transferred - r.received;
  const double parts = rock + sliding + vibration + wall_loss + interface;
  ValidationRow row;
  row.case_name = "one_rock";
  row.quantity = "energy split";
  row.element = scene.bodies.at(0).order == 2 ? "T6" : "T3";
  row.mesh = "sample mesh";
  row.value = parts / loss;
  row.unit = "-";
  row.versus = "analytic";
  row.analytic = 1.0;
  row.error_percent = 100.0 * (row.value - 1.0);
  row.tolerance_percent = 1.0;
  row.pass = std::abs(row.error_percent) <= row.tolerance_percent;
  auto share = [&](double x) { return fmt(x, 1) + " J (" + fmt(100.0 * x / loss, 1) + " %)"; };
  // The rebound along the impact face's normal (the rock's path is fixed by the scene).
  const Discs& d = analysis.dem().system().discs();
  const Eigen::Vector2d v0 = scene.dem.discs.at(0).velocity;
  // The impact face's outward normal: the batter (base - top) over the height when the back
  // is vertical, half of it each side otherwise.
  const GeometrySpec& g = scene.bodies.at(0).geometry;
  double batter = 0.0;
  if (g.type == GeometryType::trapezoid && g.vertical != VerticalFace::impact)
    batter = (g.base_width - g.top_width) * (g.vertical == VerticalFace::back ? 1.0 : 0.5);
  const Eigen::Vector2d n =
      Eigen::Vector2d(-(g.height > 0.0 ? g.height : 1.0), batter).normalized();
  const double e_n = -(d.vx[0] * n.x() + d.vy[0] * n.y()) / v0.dot(n);
  row.note = "rebound e_n " + fmt(e_n, 3) + " (asked 0.5 against a rigid surface); the rock lost " +
             fmt(loss, 1) + " J: its dashpots " + share(rock) +
             ", sliding " + share(sliding) + ", wall vibration " + share(vibration) +
             ", wall damping " + share(wall_loss) + ", interface error " + share(interface);
  report.rows.push_back(row);
}

}  // namespace

ValidationReport run_validation(const ValidationOptions& options) {
  const Log log = [&](const std::string& s) { if (options.log) options.log(s); };
  const Beam beam = load_beam(options.samples_dir);
  const std::vector<Sequence> sequences = beam_sequences(options.quick);
  const std::vector<std::vector<Level>> levels = beam_levels(beam, sequences, log);
  // The mesh-converged 2D value (face supports): Richardson on the T6 sequence.
  double converged[2];
  for (int k = 0; k < 2; ++k) {
    std::vector<double> values;
    for (const auto& l : levels[1]) values.push_back(l.f[k]);
    converged[k] = richardson(values, 4.0, nullptr);
  }


  ValidationReport report;
  append_beam_mode_rows(report, beam, sequences, levels, converged);
  append_beam_transient_rows(report, beam, options.quick, converged, log);
  append_beam_impact_row(report, beam, options.samples_dir, log);
  append_one_rock_row(report, options.samples_dir, log);
  log("dem: restitution, incline, rolling resistance");
  append_dem_validation(report, options.samples_dir);
  log("stability: the wall as a rigid block");
  append_rigid_block_validation(report);
  return report;
}

}  // namespace iw
