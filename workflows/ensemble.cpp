// `impactwall ensemble` (see ensemble.h).
#include "workflows/ensemble.h"
#include "workflows/csv.h"

#include "workflows/pipeline.h"
#include "workflows/study.h"
#include "core/error.h"
#include "core/io/scene_loader.h"
#include "core/io/scene_writer.h"
#include "core/results/summary.h"
#include "core/parallel.h"
#include "core/sim/accuracy.h"
#include "core/sim/coupled_analysis.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <stdexcept>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <thread>

namespace iw {

namespace {

constexpr const char* kForms =
    "uniform(a,b) with a < b, normal(mu,sigma) with sigma > 0, normal(mu,sigma,lo,hi) (truncated "
    "to [lo, hi]), integer(a,b) (whole numbers a <= b, both included) or choice(v1,v2,...) "
    "(TOML values, equally likely)";

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string four_digits(int n) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%04d", n);
  return buf;
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return {};
  const auto b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

/// splitmix64 (Steele, Lea and Flood 2014): one step of the state, its output.
std::uint64_t splitmix64(std::uint64_t& state) {
  state += 0x9E3779B97F4A7C15ull;
  std::uint64_t z = state;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// A generator seeded by (seed, sample, variable) only.
class SampleRng {
 public:
  SampleRng(std::uint64_t seed, int sample, int variable) {
    std::uint64_t s = seed;
    state_ = splitmix64(s);
    state_ ^= static_cast<std::uint64_t>(sample) * 0xD1B54A32D192ED03ull;
    state_ = splitmix64(state_);
    state_ ^= static_cast<std::uint64_t>(variable) * 0x8CB92BA72F3D8DD7ull;
  }
  /// Uniform in [0, 1): the top 53 bits.
  double uniform() { return static_cast<double>(splitmix64(state_) >> 11) * 0x1.0p-53; }
  /// Standard normal (Box-Muller).
  double normal() {
    const double u1 = 1.0 - uniform();   // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  std::uint64_t state_ = 0;
};

bool parse_number(const std::string& text, double* out) {
  const std::string t = trim(text);
  if (t.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool is_name_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_';
}

/// The first distribution call in `text` at or after `from`: its start, name and the position of
/// its '('; npos when none.
std::size_t find_call(const std::string& text, std::size_t from, std::string* name,
                      std::size_t* open) {
  std::size_t best = std::string::npos;
  for (const char* n : {"uniform", "normal", "integer", "choice"}) {
    std::size_t at = from;
    while ((at = text.find(n, at)) != std::string::npos) {
      std::size_t p = at + std::char_traits<char>::length(n);
      while (p < text.size() && text[p] == ' ') ++p;
      const bool starts = at == 0 || !is_name_char(text[at - 1]);
      if (starts && p < text.size() && text[p] == '(') {
        if (at < best) {
          best = at;
          *name = n;
          *open = p;
        }
        break;
      }
      ++at;
    }
  }
  return best;
}

/// Index of the ')' that closes the '(' at `open`, outside quotes; npos when unclosed.
std::size_t matching_paren(const std::string& s, std::size_t open) {
  int depth = 0;
  char quote = 0;
  for (std::size_t i = open; i < s.size(); ++i) {
    const char c = s[i];
    if (quote != 0) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '(') {
      ++depth;
    } else if (c == ')' && --depth == 0) {
      return i;
    }
  }
  return std::string::npos;
}

/// The CSV column of quantity q: name with its unit, e.g. M_base_Nm.
std::string column(const EnsembleQuantity& q) {
  std::string unit = q.unit;
  unit.erase(std::remove(unit.begin(), unit.end(), ' '), unit.end());
  return unit == "-" ? std::string(q.name) : std::string(q.name).append("_").append(unit);
}

enum Q {
  q_vm_peak, q_tension, q_compression, q_m_base, q_n_at_m, q_v_base, q_n_at_v, q_energy,
  q_height, q_speed95, q_passed, q_retained, q_fs_overturning, q_fs_sliding, q_eccentricity,
  q_q_max, q_slide, q_rotation, q_fs_overturning_impact, q_section_tension,
  q_section_compression, q_count
};

void measure(const Scene& scene, const FeMesh& mesh, const CoupledRunResult& run,
             EnsembleSample& s) {
  // The design step's own reading of the run (geometry, base resultants, corner flag).
  const standards::DesignResults d = design_results(scene, mesh, run);
  s.q.assign(q_count, 0.0);
  s.q[q_vm_peak] = run.critical.empty() ? 0.0 : run.critical.front().max_von_mises;
  s.q[q_tension] = d.max_principal_tension;
  s.q[q_compression] = d.max_principal_compression;
  for (std::size_t k = 0; k < d.base_moment.size() && k < d.base_normal.size(); ++k)
    if (std::abs(d.base_moment[k]) > s.q[q_m_base] || k == 0) {
      s.q[q_m_base] = std::abs(d.base_moment[k]);
      s.q[q_n_at_m] = d.base_normal[k];
    }
  for (std::size_t k = 0; k < d.base_shear.size() && k < d.base_normal.size(); ++k)
    if (std::abs(d.base_shear[k]) > s.q[q_v_base] || k == 0) {
      s.q[q_v_base] = std::abs(d.base_shear[k]);
      s.q[q_n_at_v] = d.base_normal[k];
    }
  s.q[q_energy] = run.max_energy_at_wall;
  s.q[q_height] = std::max(0.0, d.highest_rock_at_wall - d.wall_base_level);
  s.q[q_speed95] = run.speed_95_at_wall;
  s.q[q_passed] = run.passed;
  s.q[q_retained] = run.retained_volume;
  // The rigid-block figures (the governing static case of the sample, its impact response).
  s.q[q_fs_overturning] = s.q[q_fs_sliding] = 1e30;
  for (const standards::StaticCase& c : d.static_cases) {
    s.q[q_fs_overturning] = std::min(s.q[q_fs_overturning], c.fs_overturning);
    s.q[q_fs_sliding] = std::min(s.q[q_fs_sliding], c.fs_sliding);
    s.q[q_eccentricity] = std::max(s.q[q_eccentricity], std::min(1e30, std::abs(c.eccentricity)));
    s.q[q_q_max] = std::max(s.q[q_q_max], std::min(1e30, c.q_max));
  }
  s.q[q_slide] = d.impact.slide_max;
  s.q[q_rotation] = d.impact.rotation_max;
  s.q[q_fs_overturning_impact] = d.impact.fs_overturning;
  s.q[q_section_tension] = d.section_tension;
  s.q[q_section_compression] = d.section_compression;
  s.section_name = d.section_name;
  s.tipping_angle = d.impact.tipping_angle;
  s.impact_computed = d.impact.computed;
  s.tension_at_corner = d.tension_at_corner;
  s.compression_at_corner = d.compression_at_corner;
  s.base_width = d.base_width;
  s.wall_height = d.wall_height;
  s.wall_base_level = d.wall_base_level;
  s.energy_error = run.max_relative_energy_error;
  s.steps = run.fe.steps;
}

std::string describe(const EnsembleOptions& o, const EnsembleSample& s) {
  std::string out;
  for (std::size_t v = 0; v < o.variables.size() && v < s.values.size(); ++v) {
    if (!out.empty()) out += ", ";
    out.append(o.variables[v].key).append("=").append(s.values[v]);
  }
  return out;
}

}  // namespace

const std::vector<EnsembleQuantity>& ensemble_quantities() {
  static const std::vector<EnsembleQuantity> q = {
      {"vm_peak", "Pa", "peak von Mises at the critical nodes (the highest nodal peak)"},
      {"tension_max", "Pa", "largest principal tension sigma_1 over the wall"},
      {"compression_max", "Pa", "largest principal compression -sigma_2 over the wall"},
      {"M_base", "N m", "largest |M| at the base section"},
      {"N_at_M_base", "N", "base normal force at that instant"},
      {"V_base", "N", "largest |V| at the base section"},
      {"N_at_V_base", "N", "base normal force at that instant"},
      {"energy_at_wall", "J", "largest kinetic energy of one rock at the wall line"},
      {"height_at_wall", "m", "passing height: highest rock point at the wall above its base"},
      {"speed_95_at_wall", "m/s", "95th percentile (nearest rank) of the rocks' speed at the wall"},
      {"rocks_passed", "-", "rocks beyond the wall"},
      {"retained_volume", "m3", "rock volume retained (per metre of wall)"},
      {"fs_overturning_static", "-", "overturning factor about the toe, governing static case"},
      {"fs_sliding_static", "-", "sliding factor at the base, governing static case"},
      {"eccentricity_static", "m", "largest |eccentricity| of the base resultant, static cases"},
      {"q_max_static", "Pa", "largest base pressure, static cases"},
      {"slide_impact", "m", "slide of the wall as a rigid block under the rocks' load history"},
      {"rotation_impact", "rad", "largest rocking rotation of the wall as a rigid block"},
      {"fs_overturning_impact", "-", "factor on the impulses that would tip that block over"},
      {"section_tension", "Pa", "largest edge tension of the base section (its N and M)"},
      {"section_compression", "Pa", "largest edge compression of the base section"},
  };
  return q;
}

EnsembleVariable parse_ensemble_variable(const std::string& text) {
  auto bad = [&](const std::string& why) {
    return InputError(std::string("--vary ").append(text).append(": ").append(why));
  };
  const auto eq = text.find('=');
  if (eq == std::string::npos || trim(text.substr(0, eq)).empty())
    throw bad(std::string("expected KEY=DISTRIBUTION, e.g. "
                          "--vary 'dem.materials[0].mu=uniform(0.6,0.9)'; DISTRIBUTION is ")
                  .append(kForms));
  EnsembleVariable v;
  v.key = trim(text.substr(0, eq));
  v.text = trim(text.substr(eq + 1));
  std::string name;
  std::size_t open = 0;
  const std::size_t at = find_call(v.text, 0, &name, &open);
  if (at == std::string::npos)
    throw bad(std::string("no distribution; allowed: ").append(kForms));
  const std::size_t close = matching_paren(v.text, open);
  if (close == std::string::npos) throw bad(name + "( is not closed");
  v.prefix = v.text.substr(0, at);
  v.suffix = v.text.substr(close + 1);
  std::string other;
  std::size_t other_open = 0;
  if (find_call(v.suffix, 0, &other, &other_open) != std::string::npos)
    throw bad("one distribution per --vary (give each key its own --vary)");
  const std::string inside = v.text.substr(open + 1, close - open - 1);
  std::vector<std::string> args;
  if (!trim(inside).empty()) {
    try {
      args = parse_study_axis(std::string("x=").append(inside)).values;
    } catch (const InputError&) {
      throw bad(name + "(): an argument is empty");
    }
  }
  auto numbers = [&](std::size_t n1, std::size_t n2, const char* form) {
    if (args.size() != n1 && args.size() != n2)
      throw bad(std::string(name).append("() takes ").append(form).append(", got ")
                    .append(std::to_string(args.size())).append(" argument(s)"));
    std::vector<double> x(args.size());
    for (std::size_t k = 0; k < args.size(); ++k)
      if (!parse_number(args[k], &x[k]))
        throw bad(std::string(name).append("(): '").append(args[k]).append("' is not a number"));
    return x;
  };
  if (name == "uniform") {
    v.kind = EnsembleVariable::Kind::uniform;
    const auto x = numbers(2, 2, "two numbers: uniform(a,b) with a < b");
    if (!(x[0] < x[1])) throw bad("uniform(a,b) needs a < b");
    v.a = x[0];
    v.b = x[1];
  } else if (name == "normal") {
    v.kind = EnsembleVariable::Kind::normal;
    const auto x = numbers(2, 4, "normal(mu,sigma) or normal(mu,sigma,lo,hi)");
    if (!(x[1] > 0.0)) throw bad("normal(mu,sigma) needs sigma > 0");
    v.a = x[0];
    v.b = x[1];
    if (x.size() == 4) {
      if (!(x[2] < x[3])) throw bad("normal(mu,sigma,lo,hi) needs lo < hi");
      v.lo = x[2];
      v.hi = x[3];
    }
  } else if (name == "integer") {
    v.kind = EnsembleVariable::Kind::integer;
    const auto x = numbers(2, 2, "two whole numbers: integer(a,b) with a <= b");
    for (double y : x)
      if (y != std::floor(y) || std::abs(y) > 9.0e15)
        throw bad("integer(a,b) needs whole numbers (|a|, |b| < 9e15)");
    if (!(x[0] <= x[1])) throw bad("integer(a,b) needs a <= b");
    v.a = x[0];
    v.b = x[1];
  } else {
    v.kind = EnsembleVariable::Kind::choice;
    if (args.empty()) throw bad("choice(v1,v2,...) needs at least one value");
    v.choices = args;
  }
  return v;
}

std::string ensemble_value(const EnsembleVariable& v, std::uint64_t seed, int sample,
                           int variable) {
  SampleRng rng(seed, sample, variable);
  std::string drawn;
  switch (v.kind) {
    case EnsembleVariable::Kind::uniform:
      drawn = toml_number(v.a + (v.b - v.a) * rng.uniform(), 9);
      break;
    case EnsembleVariable::Kind::normal: {
      int tries = 0;
      double x = v.a + v.b * rng.normal();
      while (v.lo && (x < *v.lo || x > *v.hi)) {
        if (++tries == 10000)
          throw InputError(std::string("--vary ").append(v.key).append("=").append(v.text).append(
              ": no value in [lo, hi] in 10000 draws; the interval is too far in the tail"));
        x = v.a + v.b * rng.normal();
      }
      drawn = toml_number(x, 9);
      break;
    }
    case EnsembleVariable::Kind::integer: {
      const double n = v.b - v.a + 1.0;
      const double k = std::min(n - 1.0, std::floor(rng.uniform() * n));
      drawn = fmt("%.0f", v.a + k);
      break;
    }
    case EnsembleVariable::Kind::choice: {
      const auto n = v.choices.size();
      const auto k = std::min(n - 1, static_cast<std::size_t>(rng.uniform() * static_cast<double>(n)));
      drawn = v.choices[k];
      break;
    }
  }
  return v.prefix + drawn + v.suffix;
}

double percentile_nearest_rank(std::vector<double> values, double p) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double n = static_cast<double>(values.size());
  // ceil(p/100 n) with a guard against p/100 n landing a rounding error above a whole number.
  const double exact = p / 100.0 * n;
  double rank = std::ceil(exact - 1e-9 * n);
  rank = std::clamp(rank, 1.0, n);
  return values[static_cast<std::size_t>(rank) - 1];
}

namespace {

// The options and the base scene an ensemble needs: samples and ranks in range, a coupled
// scene with a base section (the design checks read it).
void check_ensemble_inputs(const EnsembleOptions& o) {
  if (o.samples < 1) throw InputError("ensemble: --samples must be at least 1");
  if (o.ranks < 1 || o.rank < 0 || o.rank >= o.ranks)
    throw InputError("ensemble: rank out of range");
  if (o.fe_dt > 0.0 && o.keep_runs)
    throw std::logic_error("ensemble: a set FE step with keep_runs");

  const Scene base = load_scene_file(o.scene_path, o.overrides);
  if (!base.coupling.enabled)
    throw InputError(o.scene_path + ": ensemble needs a scene with an FE wall ([[bodies]]) and "
                     "rocks ([[dem.discs]] or [[dem.sources]])");
  if (base.output.sections.empty())
    throw InputError(o.scene_path + ": ensemble: the base moment needs the base section: add "
                     "[[output.sections]] with set = \"base\"");
}

// This rank's samples: their indices and scenes, each with what it needs to run (the wall's
// mesh and the rocks, unless the runs are kept).
struct RankSamples {
  std::vector<int> mine;
  std::vector<Scene> scenes;
  std::vector<std::shared_ptr<const FeMesh>> meshes;
  std::vector<std::vector<DiscSpec>> discs;
};

// Every sample's values and scene, on every rank: a bad key or value is an input error before
// anything runs, and the same on all ranks. Keeps this rank's.
RankSamples rank_scenes(const EnsembleOptions& o, std::vector<EnsembleSample>& all) {
  RankSamples r;
  for (int i = 0; i < o.samples; ++i) {
    EnsembleSample& s = all[static_cast<std::size_t>(i)];
    s.index = i;
    std::vector<std::string> set = o.overrides;
    for (std::size_t v = 0; v < o.variables.size(); ++v) {
      s.values.push_back(ensemble_value(o.variables[v], o.seed, i, static_cast<int>(v)));
      set.push_back(std::string(o.variables[v].key).append("=").append(s.values.back()));
    }
    Scene scene;
    try {
      scene = load_scene_file(o.scene_path, set);
    } catch (const InputError& e) {
      throw InputError(std::string("sample ").append(std::to_string(i)).append(" (")
                           .append(describe(o, s)).append("): ").append(e.what()));
    }
    if (i % o.ranks != o.rank) continue;
    // The peaks at the critical nodes are recorded only when asked for.
    scene.coupling.critical_nodes = std::max(scene.coupling.critical_nodes, 1);
    r.mine.push_back(i);
    r.scenes.push_back(std::move(scene));
  }
  return r;
}

// Gmsh (global state) and the packer on this thread, before any worker starts. The wall is
// meshed once unless a bodies key is varied; a sample whose wall or rocks cannot be built is
// marked failed.
void build_sample_models(const EnsembleOptions& o, std::vector<EnsembleSample>& all,
                         RankSamples& r) {
  bool bodies_vary = false;
  for (const auto& v : o.variables) bodies_vary = bodies_vary || v.key.rfind("bodies", 0) == 0;
  r.meshes.resize(r.mine.size());
  r.discs.resize(r.mine.size());
  if (o.keep_runs) return;
  std::shared_ptr<const FeMesh> shared;
  for (std::size_t j = 0; j < r.mine.size(); ++j) {
    EnsembleSample& s = all[static_cast<std::size_t>(r.mine[j])];
    try {
      if (!shared || bodies_vary)
        shared = std::make_shared<const FeMesh>(mesh_scene_body(r.scenes[j]));
      r.meshes[j] = shared;
      r.discs[j] = scene_discs(r.scenes[j]);
      if (o.fe_dt > 0.0) {
        r.scenes[j] = resolve_accuracy(r.scenes[j], *r.meshes[j], r.discs[j]);
        r.scenes[j].transient.dt = o.fe_dt;
      }
    } catch (const InputError& e) {
      s.status = "failed";
      s.message = e.what();
    }
  }
}

// One sample's run (a kept `run` output, or the coupled analysis alone) and its measures; any
// failure is kept in its row.
void run_sample(const EnsembleOptions& o, const RankSamples& r, std::size_t j,
                EnsembleSample& s) {
  namespace fs = std::filesystem;
  try {
    if (o.keep_runs) {
      RunOptions ro;
      ro.out_dir =
          (fs::path(o.out_dir) / "runs" / std::string("sample_").append(four_digits(s.index)))
              .string();
      ro.cancel = o.cancel;
      const RunOutcome out = run_scene(r.scenes[j], ro);
      measure(r.scenes[j], out.mesh, *out.coupled, s);
      if (out.cancelled) s.status = "cancelled";
    } else {
      CoupledAnalysis analysis(r.scenes[j], *r.meshes[j], r.discs[j]);
      analysis.set_cancel_flag(o.cancel);
      const CoupledRunResult run = analysis.run(nullptr);
      measure(r.scenes[j], *r.meshes[j], run, s);
      if (run.cancelled) s.status = "cancelled";
    }
  } catch (const SolverError& e) {
    s.status = "failed";
    s.message = e.what();
  } catch (const InputError& e) {
    s.status = "failed";
    s.message = e.what();
  } catch (const std::exception& e) {
    // Kept as a row: a throw here would leave the other MPI ranks waiting at the gather.
    s.status = "failed";
    s.message = std::string("internal error: ").append(e.what());
  } catch (...) {
    s.status = "failed";
    s.message = "internal error: an unknown exception";
  }
}

}  // namespace

std::vector<EnsembleSample> run_ensemble_samples(const EnsembleOptions& o) {
  auto log = [&](const std::string& s) { if (o.log) o.log(s); };
  check_ensemble_inputs(o);
  std::vector<EnsembleSample> all(static_cast<std::size_t>(o.samples));
  RankSamples r = rank_scenes(o, all);
  build_sample_models(o, all, r);

  std::atomic<std::size_t> next{0};
  std::mutex log_mutex;
  auto run_one = [&](std::size_t j) {
    EnsembleSample& s = all[static_cast<std::size_t>(r.mine[j])];
    if (s.status == "failed") return;
    if (cancel_requested(o.cancel)) {
      s.status = "not run";
      return;
    }
    const auto t0 = std::chrono::steady_clock::now();
    run_sample(o, r, j, s);
    if (s.status != "ok") s.q.assign(q_count, 0.0);
    s.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::lock_guard<std::mutex> lock(log_mutex);
    log(std::string("sample ").append(four_digits(s.index)).append("  ").append(s.status)
            .append(fmt(", %.2f s", s.wall_time_s)).append("  ").append(describe(o, s))
            .append(s.message.empty() ? "" : ": ").append(s.message));
  };
  auto worker = [&] {
    for (std::size_t j = next++; j < r.mine.size(); j = next++) run_one(j);
  };
  // Results files are HDF5, which Debian builds without thread safety: kept runs go one by one.
  const int threads =
      o.keep_runs ? 1 : std::max(1, std::min<int>(o.threads, static_cast<int>(r.mine.size())));
  if (threads <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    // Each sample thread runs its analyses' own loops on one thread (the cores are taken by the
    // samples; the numbers are the same bits either way).
    for (int t = 0; t < threads; ++t)
      pool.emplace_back([&worker] {
        set_thread_count(1);
        worker();
      });
    for (auto& t : pool) t.join();
  }

  std::vector<EnsembleSample> out;
  for (int i : r.mine) out.push_back(std::move(all[static_cast<std::size_t>(i)]));
  return out;
}

namespace {

nlohmann::json number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}
double number_of(const nlohmann::json& j) {
  return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>();
}

}  // namespace

std::string ensemble_samples_to_text(const std::vector<EnsembleSample>& samples) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& s : samples) {
    nlohmann::json q = nlohmann::json::array();
    for (double x : s.q) q.push_back(number(x));
    a.push_back({{"index", s.index}, {"values", s.values}, {"status", s.status},
                 {"message", s.message}, {"q", q}, {"corner", s.tension_at_corner},
                 {"corner_compression", s.compression_at_corner},
                 {"geometry", {number(s.base_width), number(s.wall_height), number(s.wall_base_level)}},
                 {"tipping_angle", number(s.tipping_angle)}, {"impact", s.impact_computed},
                 {"section", s.section_name},
                 {"energy_error", number(s.energy_error)}, {"steps", s.steps},
                 {"wall_time_s", number(s.wall_time_s)}});
  }
  return a.dump();
}

std::vector<EnsembleSample> ensemble_samples_from_text(const std::string& text) {
  const nlohmann::json a = nlohmann::json::parse(text);
  std::vector<EnsembleSample> out;
  for (const auto& j : a) {
    EnsembleSample s;
    s.index = j.at("index").get<int>();
    s.values = j.at("values").get<std::vector<std::string>>();
    s.status = j.at("status").get<std::string>();
    s.message = j.at("message").get<std::string>();
    for (const auto& x : j.at("q")) s.q.push_back(number_of(x));
    s.tension_at_corner = j.at("corner").get<bool>();
    s.compression_at_corner = j.at("corner_compression").get<bool>();
    s.base_width = number_of(j.at("geometry")[0]);
    s.wall_height = number_of(j.at("geometry")[1]);
    s.wall_base_level = number_of(j.at("geometry")[2]);
    s.tipping_angle = number_of(j.at("tipping_angle"));
    s.impact_computed = j.at("impact").get<bool>();
    s.section_name = j.at("section").get<std::string>();
    s.energy_error = number_of(j.at("energy_error"));
    s.steps = j.at("steps").get<long>();
    s.wall_time_s = number_of(j.at("wall_time_s"));
    out.push_back(std::move(s));
  }
  return out;
}

std::optional<DesignOutcome> ensemble_design(const Scene& base, const EnsembleResult& r,
                                             double high, double low) {
  // The actions at percentile `high` (what resists at `low`) as one design run.
  const EnsembleSample* first_ok = nullptr;
  for (const auto& s : r.samples)
    if (s.status == "ok" && !first_ok) first_ok = &s;
  if (!first_ok) return std::nullopt;
  // An action at percentile `high`; what resists (a capacity) at `low`.
  auto action = [&](int q) { return percentile_nearest_rank(r.stats[q].values, high); };
  auto resists = [&](int q) { return percentile_nearest_rank(r.stats[q].values, low); };
  DesignOutcome d;
  d.inputs = design_inputs(base);
  const auto code = standards::make_design_code(d.inputs.code);
  d.code_id = d.inputs.code;
  d.code_name = code->name();
  standards::DesignResults a;
  a.max_principal_tension = action(q_tension);
  a.max_principal_compression = action(q_compression);
  a.section_computed = !first_ok->section_name.empty();
  a.section_name = first_ok->section_name;
  a.section_tension = action(q_section_tension);
  a.section_compression = action(q_section_compression);
  for (const auto& s : r.samples)   // the corner flags of the samples that are the percentiles
    if (s.status == "ok" && s.q[q_tension] == a.max_principal_tension) {
      a.tension_at_corner = s.tension_at_corner;
      break;
    }
  for (const auto& s : r.samples)
    if (s.status == "ok" && s.q[q_compression] == a.max_principal_compression) {
      a.compression_at_corner = s.compression_at_corner;
      break;
    }
  // The rigid-block checks: the 5th percentiles of the static factors, the 95th of the
  // eccentricity, the base pressure, the slide and the rotation.
  standards::StaticCase worst;
  worst.name = "5th percentile of the samples' governing static cases";
  worst.fs_overturning = resists(q_fs_overturning);
  worst.fs_sliding = resists(q_fs_sliding);
  worst.eccentricity = action(q_eccentricity);
  worst.q_max = action(q_q_max);
  a.static_cases = {worst};
  a.impact.computed = first_ok->impact_computed;
  a.impact.slide_max = action(q_slide);
  a.impact.rotation_max = action(q_rotation);
  a.impact.tipping_angle = first_ok->tipping_angle;
  a.impact.fs_overturning = resists(q_fs_overturning_impact);
  a.impact.overturned = a.impact.fs_overturning <= 1.0;
  a.impact.note = a.impact.computed ? "95th percentiles over the ensemble"
                                    : "the samples hold no wall load history";
  a.base_width = first_ok->base_width;
  a.wall_height = first_ok->wall_height;
  a.wall_base_level = first_ok->wall_base_level;
  a.highest_rock_at_wall = first_ok->wall_base_level + action(q_height);
  a.rocks_passed = static_cast<int>(std::lround(action(q_passed)));
  a.retained_volume = resists(q_retained);
  a.speed_95 = action(q_speed95);
  d.results = a;
  d.max_tension = a.max_principal_tension;
  d.max_compression = a.max_principal_compression;
  d.checks = code->checks(d.inputs, a);
  const double e95 = action(q_energy);
  if (d.inputs.wall_energy_capacity > 0.0) {
    d.checks.push_back(standards::make_check(
        "rock energy at the wall", e95, d.inputs.wall_energy_capacity, "J",
        "95th percentile over the ensemble (UNI 11211-4 designs for the 95th percentile)", false,
        "largest kinetic energy of one rock at the wall line, per sample"));
  } else {
    standards::Check c = standards::make_check("rock energy at the wall", e95, 0.0, "J",
                                               "95th percentile over the ensemble");
    c.pass = true;
    c.utilization = 0.0;
    c.note = "not checked: no wall energy capacity given ([design] energy_capacity)";
    d.checks.push_back(c);
  }
  set_verdict(d);
  return d;
}

EnsembleResult summarize_ensemble(const Scene& base, std::vector<EnsembleSample> samples) {
  EnsembleResult r;
  std::sort(samples.begin(), samples.end(),
            [](const EnsembleSample& a, const EnsembleSample& b) { return a.index < b.index; });
  r.samples = std::move(samples);
  const EnsembleSample* first_ok = nullptr;
  for (const auto& s : r.samples) {
    if (s.status == "ok") {
      ++r.ok;
      if (!first_ok) first_ok = &s;
    } else if (s.status == "failed") {
      ++r.failed;
    } else {
      ++r.cancelled;
    }
  }
  const auto& names = ensemble_quantities();
  for (std::size_t q = 0; q < names.size(); ++q) {
    EnsemblePercentiles p;
    p.name = names[q].name;
    p.unit = names[q].unit;
    for (const auto& s : r.samples)
      if (s.status == "ok") p.values.push_back(s.q[q]);
    p.n = static_cast<int>(p.values.size());
    if (p.n > 0) {
      p.p50 = percentile_nearest_rank(p.values, 50);
      p.p90 = percentile_nearest_rank(p.values, 90);
      p.p95 = percentile_nearest_rank(p.values, 95);
      p.p99 = percentile_nearest_rank(p.values, 99);
      p.min = *std::min_element(p.values.begin(), p.values.end());
      p.max = *std::max_element(p.values.begin(), p.values.end());
      double sum = 0.0;
      for (double x : p.values) sum += x;
      p.mean = sum / p.n;
    }
    r.stats.push_back(std::move(p));
  }
  if (!first_ok) {
    r.design_note = "no sample finished: no design check";
    return r;
  }

  r.design = ensemble_design(base, r, 95.0, 5.0);
  r.design_note =
      "the design code's checks on the 95th percentiles (nearest rank, over the " +
      std::to_string(r.ok) +
      " finished samples) of the peak principal tension and compression, the wall's rigid-block "
      "slide and rotation under the impacts and its static eccentricity and base pressure (the "
      "5th percentile of its static factors of safety), the passing height, the rocks passed, the rocks' 95th-percentile speed and the rock energy at the "
      "wall; the 5th percentile of the retained volume";
  return r;
}

void write_ensemble_csv(const std::string& path, const EnsembleOptions& o,
                        const EnsembleResult& r) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path);
  f << "sample,status";
  for (const auto& v : o.variables) f << "," << csv_field(v.key);
  for (const auto& q : ensemble_quantities()) f << "," << column(q);
  f << ",energy_balance_error,steps,message\n";
  for (const auto& s : r.samples) {
    f << s.index << "," << s.status;
    for (const auto& v : s.values) f << "," << csv_field(v);
    for (std::size_t q = 0; q < ensemble_quantities().size(); ++q) {
      f << ",";
      if (s.status == "ok" && q < s.q.size()) f << fmt("%.10g", s.q[q]);
    }
    f << "," << (s.status == "ok" ? fmt("%.6e", s.energy_error) : "") << "," << s.steps << ","
      << csv_field(s.message) << "\n";
  }
  if (!f) throw std::runtime_error("cannot write " + path);
}

void write_ensemble_json(const std::string& path, const EnsembleOptions& o,
                         const EnsembleResult& r) {
  using nlohmann::json;
  json vars = json::array();
  for (const auto& v : o.variables) vars.push_back({{"key", v.key}, {"distribution", v.text}});
  json quantities = json::object();
  for (std::size_t q = 0; q < r.stats.size(); ++q) {
    const auto& p = r.stats[q];
    quantities[p.name] = {{"unit", p.unit}, {"what", ensemble_quantities()[q].what},
                          {"n", p.n}};
    if (p.n > 0)
      for (const auto& [k, x] : {std::pair{"p50", p.p50}, {"p90", p.p90}, {"p95", p.p95},
                                 {"p99", p.p99}, {"min", p.min}, {"max", p.max}, {"mean", p.mean}})
        quantities[p.name][k] = number(x);
  }
  json j = {{"program_version", program_version()},
            {"scene", o.scene_path},
            {"overrides", o.overrides},
            {"samples", o.samples},
            {"seed", o.seed},
            {"generator", "splitmix64 seeded by (seed, sample index, variable index) only; "
                          "normal by Box-Muller"},
            {"variables", vars},
            {"percentile_definition", "nearest rank: the value of rank ceil(p/100 n) among the n "
                                      "finished samples sorted ascending (Hyndman and Fan 1996, "
                                      "definition 1)"},
            {"finished", r.ok},
            {"failed", r.failed},
            {"not_finished", r.cancelled},
            {"quantities", quantities}};
  if (r.design) {
    const DesignOutcome& d = *r.design;
    json checks = json::array();
    for (const auto& c : d.checks)
      checks.push_back({{"name", c.name}, {"demand", number(c.demand)},
                        {"capacity", number(c.capacity)}, {"utilization", number(c.utilization)},
                        {"pass", c.pass}, {"unit", c.unit}, {"clause", c.clause},
                        {"unconfirmed", c.unconfirmed}, {"note", c.note}});
    j["design"] = {{"code", d.code_id}, {"code_name", d.code_name},
                   {"verdict", d.pass ? "pass" : "fail"}, {"governing", d.governing},
                   {"governing_utilization", number(d.governing_utilization)},
                   {"actions", r.design_note}, {"checks", checks}};
  } else {
    j["design"] = nullptr;
  }
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path);
  f << j.dump(2) << "\n";
  if (!f) throw std::runtime_error("cannot write " + path);
}

std::string ensemble_table(const EnsembleResult& r) {
  auto right = [](const std::string& t, std::size_t w) {
    return t.size() >= w ? t : std::string(w - t.size(), ' ') + t;
  };
  char head[96];
  std::snprintf(head, sizeof head, "%-18s%-6s%5s", "quantity", "unit", "n");
  std::string out = head;
  for (const char* h : {"p50", "p90", "p95", "p99", "max"}) out += right(h, 13);
  out += "\n";
  for (const auto& p : r.stats) {
    std::snprintf(head, sizeof head, "%-18s%-6s%5d", p.name.c_str(), p.unit.c_str(), p.n);
    out += head;
    for (double x : {p.p50, p.p90, p.p95, p.p99, p.max})
      out += right(p.n > 0 ? fmt("%.5g", x) : "-", 13);
    out += "\n";
  }
  return out;
}

RankInterval quantile_rank_interval(int n, double p, double confidence) {
  RankInterval out;
  if (n < 1 || !(p > 0.0 && p < 1.0) || !(confidence > 0.0 && confidence < 1.0))
    throw std::invalid_argument("quantile_rank_interval: n >= 1, 0 < p < 1, 0 < confidence < 1");
  // pmf of K ~ Bin(n, p), in logs (n up to thousands).
  std::vector<double> pmf(static_cast<std::size_t>(n) + 1);
  for (int k = 0; k <= n; ++k)
    pmf[static_cast<std::size_t>(k)] =
        std::exp(std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0) +
                 k * std::log(p) + (n - k) * std::log1p(-p));
  const double tail = 0.5 * (1.0 - confidence);
  // Lower: the largest lo with P(K < lo) <= tail (X_(lo) > x_p needs fewer than lo below it).
  double below = 0.0;
  out.lo = 0;
  for (int l = 1; l <= n; ++l) {
    below += pmf[static_cast<std::size_t>(l - 1)];   // P(K <= l - 1)
    if (below <= tail) out.lo = l;
    else break;
  }
  // Upper: the smallest hi with P(K >= hi) <= tail (X_(hi) < x_p needs hi or more below it).
  double above = 0.0;
  out.hi = n + 1;
  for (int u = n; u >= 1; --u) {
    above += pmf[static_cast<std::size_t>(u)];   // P(K >= u)
    if (above <= tail) out.hi = u;
    else break;
  }
  double lower_tail = 0.0, upper_tail = 0.0;
  for (int k = 0; k < out.lo; ++k) lower_tail += pmf[static_cast<std::size_t>(k)];
  for (int k = out.hi; k <= n; ++k) upper_tail += pmf[static_cast<std::size_t>(k)];
  out.coverage = 1.0 - lower_tail - upper_tail;
  return out;
}

DesignEnsemble run_design_ensemble(const std::string& scene_path,
                                   const std::vector<std::string>& overrides, int samples,
                                   std::uint64_t seed, int threads, const std::string& out_dir,
                                   const CancelFlag* cancel,
                                   const std::function<void(const std::string&)>& log,
                                   double fe_dt) {
  const Scene base = load_scene_file(scene_path, overrides);
  if (samples < 2)
    throw InputError("--ensemble " + std::to_string(samples) + ": at least 2 samples");
  if (base.dem.sources.empty())
    throw InputError(scene_path + ": --ensemble draws the packing seed of each [[dem.sources]] "
                     "(another rock path per sample), and the scene has none; vary other keys "
                     "with `impactwall ensemble --vary`");
  EnsembleOptions o;
  o.scene_path = scene_path;
  o.overrides = overrides;
  o.samples = samples;
  o.seed = seed;
  o.threads = std::max(1, threads);
  o.out_dir = out_dir;
  o.cancel = cancel;
  o.log = log;
  o.fe_dt = fe_dt;
  DesignEnsemble e;
  for (std::size_t k = 0; k < base.dem.sources.size(); ++k) {
    const std::string key = "dem.sources[" + std::to_string(k) + "].seed";
    o.variables.push_back(parse_ensemble_variable(key + "=integer(1,2147483647)"));
    e.varied.push_back(key);
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw InputError(out_dir + ": cannot create the folder: " + ec.message());
  const EnsembleResult r = summarize_ensemble(base, run_ensemble_samples(o));
  write_ensemble_csv((std::filesystem::path(out_dir) / "ensemble.csv").string(), o, r);
  write_ensemble_json((std::filesystem::path(out_dir) / "ensemble.json").string(), o, r);
  e.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  e.samples = samples;
  e.finished = r.ok;
  e.failed = r.failed;
  e.seed = seed;
  if (!r.design) return e;
  const int n = r.ok;
  e.rank_p95 = static_cast<int>(std::ceil(0.95 * n));
  const RankInterval ci = quantile_rank_interval(n, 0.95, 0.95);
  e.rank_low = ci.lo;
  e.rank_high = ci.hi;
  e.coverage = ci.coverage;
  // An action at rank k (nearest rank of 100 (k - 1/2) / n); what resists at the mirrored rank.
  auto at_rank = [&](int k) {
    return ensemble_design(base, r, 100.0 * (k - 0.5) / n, 100.0 * (n + 1 - k - 0.5) / n);
  };
  const std::optional<DesignOutcome> low = ci.lo >= 1 ? at_rank(ci.lo) : std::nullopt;
  const std::optional<DesignOutcome> high = ci.hi <= n ? at_rank(ci.hi) : std::nullopt;
  const DesignOutcome& d = *r.design;
  e.pass = d.pass;
  e.governing = d.governing;
  e.governing_utilization = d.governing_utilization;
  for (std::size_t i = 0; i < d.checks.size(); ++i) {
    const standards::Check& c = d.checks[i];
    DesignEnsembleCheck k;
    k.name = c.name;
    k.demand = c.demand;
    k.capacity = c.capacity;
    k.utilization = c.utilization;
    k.pass = c.pass;
    if (low && i < low->checks.size()) k.utilization_low = low->checks[i].utilization;
    if (high && i < high->checks.size()) k.utilization_high = high->checks[i].utilization;
    e.checks.push_back(k);
  }
  return e;
}

}  // namespace iw
