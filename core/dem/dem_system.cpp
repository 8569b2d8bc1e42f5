// DEM engine (see dem_system.h).
#include "core/dem/dem_system.h"

#include "core/contact/contact_laws.h"
#include "core/error.h"
#include "core/parallel.h"

#include <algorithm>
#include <numbers>
#include <initializer_list>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <type_traits>

namespace iw {
namespace {

/// Wall time since t0 [s] (the phase timers of set_phase_timing).
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Runs `f`, adding its wall time to every sum in `sums` when phase timing is on.
template <class F>
void timed_into(bool on, std::initializer_list<double*> sums, F&& f) {
  if (!on) {
    f();
    return;
  }
  const auto t0 = std::chrono::steady_clock::now();
  f();
  const double s = seconds_since(t0);
  for (double* sum : sums) *sum += s;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

// The size of every chunk of a threaded DEM loop: listed pairs, disc sums, the candidate scan.
// Chunks are summed in order and joined in order, so results do not depend on the thread count;
// 1024 splits a 20,000-disc pile evenly over two threads, where a few chunks of 4096 did not
// (bench/README.md, bench_dem_pile).
constexpr std::size_t kChunk = 1024;

// How far ahead of disc i the loops over listed pairs ask for the disc arrays: 512 discs, a
// 4 KiB page of an array of doubles. The pairs of disc i reach discs a little after i in the
// spatial order, so each array is met as a stream with gaps, which the hardware prefetch alone
// does not keep ahead of once the arrays outgrow the caches. The distance, and the hint to write
// the force accumulators, were chosen by measurement on a million-disc strip (bench/README.md,
// "The pair loop's prefetch"); below the cache sizes it changes nothing measurable.
constexpr std::size_t kFetchAhead = 512;

// Asks for element i of each array, to be read (Write = 0) or written (Write = 1): a cache hint,
// no effect on results.
template <int Write, class... A>
void prefetch_at(std::size_t i, const A&... arrays) {
  (__builtin_prefetch(arrays.data() + i, Write), ...);
}

// Sum of f(i) over [0, n) in chunks of a fixed size, each summed in order and the chunks joined
// in order: the same bits on any number of threads.
template <class F>
double chunked_sum(std::size_t n, F&& f) {
  const std::size_t n_chunks = (n + kChunk - 1) / kChunk;
  if (n_chunks <= 1) {
    double s = 0.0;
    for (std::size_t i = 0; i < n; ++i) s += f(i);
    return s;
  }
  std::vector<double> part(n_chunks, 0.0);
  const long chunks = static_cast<long>(n_chunks);
#pragma omp parallel for schedule(static)
  for (long c = 0; c < chunks; ++c) {
    const std::size_t a = static_cast<std::size_t>(c) * kChunk, b = std::min(a + kChunk, n);
    double s = 0.0;
    for (std::size_t i = a; i < b; ++i) s += f(i);
    part[static_cast<std::size_t>(c)] = s;
  }
  double s = 0.0;
  for (double p : part) s += p;
  return s;
}

// Outside the domain box (xmin, ymin, xmax, ymax); NaN counts as outside.
bool outside_domain(const std::array<double, 4>& box, double x, double y) {
  return !(x >= box[0] && x <= box[2] && y >= box[1] && y <= box[3]);
}

// Two sums at once, each as chunked_sum forms it (the same bits), in one pass.
template <class F>
std::pair<double, double> chunked_sum_2(std::size_t n, F&& f) {
  const std::size_t n_chunks = (n + kChunk - 1) / kChunk;
  if (n_chunks <= 1) {
    double s = 0.0, t = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto [a, b] = f(i);
      s += a;
      t += b;
    }
    return {s, t};
  }
  std::vector<std::pair<double, double>> part(n_chunks, {0.0, 0.0});
  const long chunks = static_cast<long>(n_chunks);
#pragma omp parallel for schedule(static)
  for (long c = 0; c < chunks; ++c) {
    const std::size_t a = static_cast<std::size_t>(c) * kChunk, b = std::min(a + kChunk, n);
    double s = 0.0, t = 0.0;
    for (std::size_t i = a; i < b; ++i) {
      const auto [u, v] = f(i);
      s += u;
      t += v;
    }
    part[static_cast<std::size_t>(c)] = {s, t};
  }
  double s = 0.0, t = 0.0;
  for (const auto& [u, v] : part) {
    s += u;
    t += v;
  }
  return {s, t};
}

// A walk along a contact history sorted by key, for a loop that meets its keys in ascending
// order: the lookup is a merge (linear, no hashing). `find(key)` gives the entry's spring, or
// null for a new contact; every entry passed over belongs to a contact that ended, and adds its
// tangential spring energy 0.5 k_t |s|^2 to `released` (spent by sliding as the normal force,
// and with it the Coulomb cap, went to zero), k_t = k_t_of(key), its contact's stiffness.
// `finish()` releases the entries left.
template <class History, class KtOf>
class HistoryWalk {
 public:
  HistoryWalk(const std::vector<History>& history, KtOf k_t_of, double& released)
      : h_(history), k_t_of_(k_t_of), released_(released) {}
  const Eigen::Vector2d* find(std::uint64_t key) {
    while (at_ < h_.size() && h_[at_].key < key) release(h_[at_++]);
    if (at_ < h_.size() && h_[at_].key == key) return &h_[at_++].spring;
    return nullptr;
  }
  Eigen::Vector2d spring_of(std::uint64_t key) {
    const Eigen::Vector2d* s = find(key);
    return s ? *s : Eigen::Vector2d(Eigen::Vector2d::Zero());
  }
  void finish() {
    while (at_ < h_.size()) release(h_[at_++]);
  }

 private:
  void release(const History& e) { released_ += 0.5 * k_t_of_(e.key) * e.spring.squaredNorm(); }
  const std::vector<History>& h_;
  KtOf k_t_of_;
  double& released_;
  std::size_t at_ = 0;
};

std::uint64_t pair_key(std::size_t i, std::size_t j) {
  return (static_cast<std::uint64_t>(i) << 32) | static_cast<std::uint64_t>(j);
}
std::uint64_t boundary_key(std::size_t disc, int line, int segment) {
  return (static_cast<std::uint64_t>(disc) << 32) | (static_cast<std::uint64_t>(line) << 20) |
         static_cast<std::uint64_t>(segment);
}

}  // namespace

DemSystem::DemSystem(Discs discs, std::vector<ContactProperties> materials,
                     std::vector<RigidPolyline> lines, std::vector<ContactProperties> boundaries,
                     DemParameters parameters)
    : DemSystem(std::move(discs), std::move(materials), std::move(lines), std::move(boundaries),
                parameters, FeContacts{}) {}

DemSystem::DemSystem(Discs discs, std::vector<ContactProperties> materials,
                     std::vector<RigidPolyline> lines, std::vector<ContactProperties> boundaries,
                     DemParameters parameters, FeContacts fe)
    : discs_(std::move(discs)), materials_(std::move(materials)), lines_(std::move(lines)),
      boundaries_(std::move(boundaries)), parameters_(parameters),
      pinballs_(std::move(fe.pinballs)), surfaces_(std::move(fe.surfaces)),
      pinball_mass_(std::move(fe.pinball_mass)), edges_(std::move(fe.edges)) {
  const std::size_t n = discs_.size();
  ids_.resize(n);
  for (std::size_t i = 0; i < n; ++i) ids_[i] = static_cast<int>(i);
  if (!(parameters_.dt > 0.0)) throw InputError("dem: dt must be > 0");
  const std::size_t nm = materials_.size(), nb = boundaries_.size();
  for (int m : discs_.material)
    if (m < 0 || static_cast<std::size_t>(m) >= nm)
      throw InputError("dem: a disc refers to material " + std::to_string(m) + " of " +
                       std::to_string(nm));
  for (const auto& line : lines_)
    if (line.boundary < 0 || static_cast<std::size_t>(line.boundary) >= nb)
      throw InputError("dem: a polyline refers to boundary " + std::to_string(line.boundary));
  // The stiffness of each contact kind, where given, for every kind and positive.
  auto check_table = [](const std::vector<double>& table, std::size_t size, const char* what) {
    if (table.empty()) return;
    if (table.size() != size)
      throw InputError(std::string("dem: ") + what + " stiffness table has " +
                       std::to_string(table.size()) + " entries for " + std::to_string(size) +
                       " contact kinds");
    for (double k : table)
      if (!(k > 0.0)) throw InputError(std::string("dem: a ") + what + " stiffness must be > 0");
  };
  check_table(parameters_.pair_stiffness, nm * nm, "rock-rock");
  check_table(parameters_.boundary_stiffness, nm * nb, "rock-boundary");
  check_table(parameters_.surface_stiffness, nm * surfaces_.size(), "rock-FE body");
  pair_laws_.resize(nm * nm);
  for (std::size_t a = 0; a < nm; ++a)
    for (std::size_t b = 0; b < nm; ++b)
      pair_laws_[a * nm + b] = law_for_pair(static_cast<int>(a), static_cast<int>(b));
  boundary_laws_.resize(nm * nb);
  for (std::size_t a = 0; a < nm; ++a)
    for (std::size_t b = 0; b < nb; ++b)
      boundary_laws_[a * nb + b] = law_for_boundary(static_cast<int>(a), static_cast<int>(b));
  for (const auto& l : pair_laws_) {
    friction_on_ |= l.mu > 0.0;
    rolling_on_ |= l.mu_r > 0.0;
  }
  const std::size_t np = pinballs_.size();
  for (auto* v : {&pinballs_.y, &pinballs_.vx, &pinballs_.vy, &pinballs_.omega, &pinballs_.radius})
    if (v->size() != np) throw InputError("dem: the pinball arrays differ in length");
  if (pinballs_.body.size() != np) throw InputError("dem: the pinball arrays differ in length");
  if (pinballs_.polyline()) {
    if (pinballs_.face_ny.size() != np || pinballs_.face_nx.size() != np ||
        pinballs_.left.size() != np || pinballs_.right.size() != np ||
        pinballs_.flat_joint.size() != np)
      throw InputError("dem: the pinball face arrays differ in length");
    for (std::size_t k = 0; k < np; ++k)
      for (int j : {pinballs_.left[k], pinballs_.right[k]})
        if (j >= static_cast<int>(np))
          throw InputError("dem: a pinball's neighbour is out of range");
    for (std::size_t k = 0; k < np; ++k)
      if (((pinballs_.flat_joint[k] & 1) && pinballs_.left[k] < 0) ||
          ((pinballs_.flat_joint[k] & 2) && pinballs_.right[k] < 0))
        throw InputError("dem: a pinball's flat joint has no neighbour");
    for (std::size_t k = 0; k < np; ++k) {
      const int left = pinballs_.left[k], right = pinballs_.right[k];
      if ((left >= 0 && pinballs_.right[static_cast<std::size_t>(left)] != static_cast<int>(k)) ||
          (right >= 0 && pinballs_.left[static_cast<std::size_t>(right)] != static_cast<int>(k)))
        throw InputError("dem: pinball " + std::to_string(k) +
                         "'s neighbours do not name it back (the polyline needs closed chains)");
    }
    // The grid finds a disc touching a segment through the segment's start pinball: its reach
    // is the farther end of its segments (2 % over, for the body's deformation).
    pin_reach_.assign(np, 0.0);
    for (std::size_t k = 0; k < np; ++k)
      for (int seg : {static_cast<int>(2 * k), static_cast<int>(2 * k + 1)}) {
        Eigen::Vector2d a, b;
        std::size_t pa = 0, pb = 0;
        if (!pin_segment(seg, a, b, pa, pb)) continue;
        const Eigen::Vector2d c(pinballs_.x[k], pinballs_.y[k]);
        pin_reach_[k] = std::max({pin_reach_[k], 1.02 * (a - c).norm(), 1.02 * (b - c).norm()});
      }
  }
  for (std::size_t k = 0; k < np; ++k) {
    if (pinballs_.body[k] < 0 || static_cast<std::size_t>(pinballs_.body[k]) >= surfaces_.size())
      throw InputError("dem: a pinball refers to FE body " + std::to_string(pinballs_.body[k]) +
                       " of " + std::to_string(surfaces_.size()));
    if (!(pinballs_.radius[k] > 0.0)) throw InputError("dem: a pinball radius must be > 0");
  }
  for (std::size_t a = 0; a < nm; ++a)
    for (std::size_t b = 0; b < surfaces_.size(); ++b)
      surface_laws_.push_back(law_of_surface(
          surfaces_[b], kind_stiffness(parameters_.surface_stiffness, a * surfaces_.size() + b)));
  for (std::size_t k = 1; k < np && !multi_body_; ++k) multi_body_ = pinballs_.body[k] != pinballs_.body[0];
  if (multi_body_) {
    if (pinball_mass_.size() != np)
      throw InputError("dem: pinballs of several FE bodies need the mass behind each pinball");
    for (double m : pinball_mass_)
      if (!(m > 0.0)) throw InputError("dem: the mass behind a pinball must be > 0");
    // Two surfaces combine as two rock materials do (law_for_pair); no rolling resistance.
    const std::size_t nbody = surfaces_.size();
    body_pair_laws_.resize(nbody * nbody);
    for (std::size_t a = 0; a < nbody; ++a)
      for (std::size_t b = 0; b < nbody; ++b) {
        const ContactProperties& pa = surfaces_[a];
        const ContactProperties& pb = surfaces_[b];
        body_pair_laws_[a * nbody + b] = with_stiffness(
            {clipped_damping_ratio_for_restitution(
                 std::sqrt(pa.restitution_normal * pb.restitution_normal)),
             damping_ratio_from_restitution(
                 std::sqrt(pa.restitution_tangential * pb.restitution_tangential)),
             std::min(pa.friction, pb.friction), 0.0, 0.0, 0.0, false, {}},
            parameters_.normal_stiffness,
            pa.tangential_restitution > 0.0 && pb.tangential_restitution > 0.0
                ? std::sqrt(pa.tangential_restitution * pb.tangential_restitution)
                : 0.0);
        friction_on_ |= body_pair_laws_[a * nbody + b].mu > 0.0;
      }
  }
  if (edges_.velocity.size() != edges_.lines.size())
    throw InputError("dem: driven edges need one velocity list per line");
  for (std::size_t l = 0; l < edges_.size(); ++l) {
    if (edges_.velocity[l].size() != edges_.lines[l].points.size())
      throw InputError("dem: a driven edge needs one velocity per vertex");
    if (edges_.lines[l].boundary < 0 ||
        static_cast<std::size_t>(edges_.lines[l].boundary) >= surfaces_.size())
      throw InputError("dem: a driven edge refers to FE body " +
                       std::to_string(edges_.lines[l].boundary));
  }
  for (const auto& l : boundary_laws_) {
    friction_on_ |= l.mu > 0.0;
    rolling_on_ |= l.mu_r > 0.0;
  }
  if (np > 0 || edges_.size() > 0)
    for (const auto& l : surface_laws_) {
      friction_on_ |= l.mu > 0.0;
      rolling_on_ |= l.mu_r > 0.0;
    }
  double r_min = std::numeric_limits<double>::infinity();
  for (double r : discs_.radius) {
    r_max_ = std::max(r_max_, r);
    r_min = std::min(r_min, r);
  }
  if (n == 0 && multi_body_)
    for (double r : pinballs_.radius) r_min = std::min(r_min, r);
  skin_ = n > 0 || multi_body_ ? 0.25 * r_min : 0.0;
  set_sleep(parameters_.sleep);

  check_initial_overlaps();

  compute_forces();
  energy_.damping_normal = energy_.damping_tangential = energy_.friction = 0.0;
  energy_.rolling = energy_.drag = 0.0;
  update_energy_after_step();
  initial_energy_ = energy_.total();
  // Scale of the balance error: the largest energy in motion seen so far, but never below the
  // work of lifting every disc by its radius, so that a scene starting at rest is not judged by
  // round-off against nothing.
  double lift = 0.0;
  if (parameters_.gravity)
    for (std::size_t i = 0; i < n; ++i) lift += discs_.mass[i] * parameters_.gravity->norm() * discs_.radius[i];
  energy_scale_ = std::max(lift, energy_.kinetic + energy_.spring_normal + energy_.spring_tangential);
}

void DemSystem::check_initial_overlaps() {
  // Initial overlaps are an input error: a spring loaded at t = 0 releases energy the scene
  // never meant to put in.
  const std::size_t n = discs_.size();
  find_neighbours(0.0);
  std::ostringstream msg;
  int reported = 0, total = 0;
  for (const auto& p : pairs_) {
    const double d = std::hypot(discs_.x[p.j] - discs_.x[p.i], discs_.y[p.j] - discs_.y[p.i]);
    const double overlap = discs_.radius[p.i] + discs_.radius[p.j] - d;
    if (overlap <= 1e-9 * std::min(discs_.radius[p.i], discs_.radius[p.j])) continue;
    ++total;
    if (reported++ < 5)
      msg << " discs " << p.i << " and " << p.j << " overlap by " << overlap << " m;";
  }
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t l = 0; l < lines_.size(); ++l) {
      boundary_contacts_.clear();
      polyline_contacts(lines_[l], {discs_.x[i], discs_.y[i]}, discs_.radius[i], boundary_contacts_);
      for (const auto& c : boundary_contacts_) {
        if (c.overlap <= 1e-9 * discs_.radius[i]) continue;
        ++total;
        if (reported++ < 5)
          msg << " disc " << i << " overlaps boundary " << lines_[l].boundary << " by "
              << c.overlap << " m;";
      }
    }
  for (std::size_t l = 0; l < edges_.size(); ++l)
    for (std::size_t i = 0; i < n; ++i) {
      boundary_contacts_.clear();
      polyline_contacts(edges_.lines[l], {discs_.x[i], discs_.y[i]}, discs_.radius[i],
                        boundary_contacts_);
      const bool inside = inside_closed_polyline(edges_.lines[l], {discs_.x[i], discs_.y[i]});
      if (boundary_contacts_.empty() && !inside) continue;
      ++total;
      if (reported++ < 5)
        msg << " disc " << i << (inside ? " starts inside" : " overlaps") << " FE body "
            << edges_.lines[l].boundary << ";";
    }
  for (std::size_t q0 = 0; q0 < pin_pairs_.size();) {
    const std::size_t i = pin_pairs_[q0].i;
    std::size_t q1 = q0 + 1;
    while (q1 < pin_pairs_.size() && pin_pairs_[q1].i == i) ++q1;
    const Eigen::Vector2d c(discs_.x[i], discs_.y[i]);
    auto report = [&](std::size_t k, double by) {
      ++total;
      if (reported++ < 5)
        msg << " disc " << i << " overlaps FE body " << pinballs_.body[k] << " (pinball " << k
            << ") by " << by << " m;";
    };
    if (pinballs_.polyline()) {
      pin_found_.clear();
      pin_polyline_contacts(i, q0, q1, pin_found_);
      for (const BoundaryContact& bc : pin_found_)
        if (bc.overlap > 1e-9 * discs_.radius[i])
          report(static_cast<std::size_t>(bc.segment / 2), bc.overlap);
    } else {
      for (std::size_t q = q0; q < q1; ++q) {
        const std::size_t k = pin_pairs_[q].j;
        const double gap = (c - Eigen::Vector2d(pinballs_.x[k], pinballs_.y[k])).norm() -
                           discs_.radius[i] - pinballs_.radius[k];
        if (gap < -1e-9 * discs_.radius[i]) report(k, -gap);
      }
    }
    q0 = q1;
  }
  for (const auto& [a, b] : pin_pin_pairs_) {
    const double gap = std::hypot(pinballs_.x[a] - pinballs_.x[b], pinballs_.y[a] - pinballs_.y[b]) -
                       pinballs_.radius[a] - pinballs_.radius[b];
    if (gap >= -1e-9 * std::min(pinballs_.radius[a], pinballs_.radius[b])) continue;
    ++total;
    if (reported++ < 5)
      msg << " FE bodies " << pinballs_.body[a] << " and " << pinballs_.body[b]
          << " overlap (pinballs " << a << " and " << b << ", by " << -gap << " m);";
  }
  if (total > 0)
    throw InputError("dem: " + std::to_string(total) +
                     " initial overlaps (discs must start apart and clear of the boundaries):" +
                     msg.str() + " move or shrink the discs");

}

DemSystem::PairLaw DemSystem::law_for_pair(int a, int b) const {
  const ContactProperties& pa = materials_[static_cast<std::size_t>(a)];
  const ContactProperties& pb = materials_[static_cast<std::size_t>(b)];
  const double e_n = std::sqrt(pa.restitution_normal * pb.restitution_normal);
  const double e_t = std::sqrt(pa.restitution_tangential * pb.restitution_tangential);
  // R_t where both materials give it (their geometric mean), else e_t's dashpot.
  const bool r_t = pa.tangential_restitution > 0.0 && pb.tangential_restitution > 0.0;
  return with_stiffness({clipped_damping_ratio_for_restitution(e_n),
                         damping_ratio_from_restitution(e_t), std::min(pa.friction, pb.friction),
                         std::min(pa.rolling_resistance, pb.rolling_resistance), 0.0, 0.0, true,
                         discrete_damping_for_restitution(e_n)},
                        kind_stiffness(parameters_.pair_stiffness,
                                       static_cast<std::size_t>(a) * materials_.size() +
                                           static_cast<std::size_t>(b)),
                        r_t ? std::sqrt(pa.tangential_restitution * pb.tangential_restitution)
                            : 0.0);
}

double DemSystem::kind_stiffness(const std::vector<double>& table, std::size_t index) const {
  return table.empty() ? parameters_.normal_stiffness : table.at(index);
}

DemSystem::PairLaw DemSystem::with_stiffness(PairLaw law, double k_n, double r_t) const {
  law.k_n = k_n;
  // k_t in the scene's ratio to k_n (bit for bit the scene's k_t where k_n is the scene's).
  law.k_t = k_n == parameters_.normal_stiffness
                ? parameters_.tangential_stiffness
                : k_n * (parameters_.tangential_stiffness / parameters_.normal_stiffness);
  if (r_t > 0.0) {
    // The practitioners' R_t (docs/design.md, "Tangential restitution R_t"): an undamped
    // tangential spring whose stiffness returns R_t over the normal contact's duration.
    law.k_t = law.k_n * tangential_stiffness_ratio_for_restitution(r_t, law.zeta_n);
    law.zeta_t = 0.0;
  }
  return law;
}

DemSystem::PairLaw DemSystem::law_for_boundary(int a, int b) const {
  // Against a boundary the boundary's own properties govern (it is the surface the rock meets);
  // the stiffness is the pair's.
  return law_of_surface(boundaries_[static_cast<std::size_t>(b)],
                        kind_stiffness(parameters_.boundary_stiffness,
                                       static_cast<std::size_t>(a) * boundaries_.size() +
                                           static_cast<std::size_t>(b)));
}

DemSystem::PairLaw DemSystem::law_of_surface(const ContactProperties& pb, double k_n) const {
  return with_stiffness({clipped_damping_ratio_for_restitution(pb.restitution_normal),
                         damping_ratio_from_restitution(pb.restitution_tangential), pb.friction,
                         pb.rolling_resistance, 0.0, 0.0, true,
                         discrete_damping_for_restitution(pb.restitution_normal)},
                        k_n, pb.tangential_restitution);
}

bool DemSystem::pin_segment(int s, Eigen::Vector2d& a, Eigen::Vector2d& b, std::size_t& pa,
                            std::size_t& pb) const {
  const Pinballs& p = pinballs_;
  const std::size_t k = static_cast<std::size_t>(s / 2);
  const int right = p.right[k];
  const bool corner = (p.flat_joint[k] & 2) == 0;
  if (right < 0 || (s % 2 == 1 && !corner)) return false;
  auto face_point = [&](std::size_t j) {
    return Eigen::Vector2d(p.x[j] + p.radius[j] * p.face_nx[j],
                           p.y[j] + p.radius[j] * p.face_ny[j]);
  };
  const std::size_t r = static_cast<std::size_t>(right);
  const Eigen::Vector2d pk = face_point(k);
  const Eigen::Vector2d vk = pk + p.radius[k] * Eigen::Vector2d(-p.face_ny[k], p.face_nx[k]);
  pa = k;
  pb = r;
  if (!corner) {
    a = pk;
    b = face_point(r);
  } else if (s % 2 == 0) {
    a = pk;
    b = vk;
    pb = k;
  } else {
    a = vk;
    b = face_point(r);
  }
  return true;
}

int DemSystem::pin_previous_segment(int s) const {
  if (s % 2 == 1) return s - 1;
  const int left = pinballs_.left[static_cast<std::size_t>(s / 2)];
  if (left < 0) return -1;
  return (pinballs_.flat_joint[static_cast<std::size_t>(left)] & 2) == 0 ? 2 * left + 1 : 2 * left;
}

void DemSystem::pin_polyline_contacts(std::size_t i, std::size_t q0, std::size_t q1,
                                      std::vector<BoundaryContact>& out) const {
  // Each segment is met through its start pinball (the grid's reach covers it), so a disc's
  // candidates give each of their segments once. A vertex contact counts from the segment
  // that starts there, where the one ending there also has the vertex as its closest point
  // (polyline_contacts).
  const Eigen::Vector2d c(discs_.x[i], discs_.y[i]);
  const double r = discs_.radius[i];
  const std::size_t first = out.size();
  for (std::size_t q = q0; q < q1; ++q) {
    const std::size_t k = pin_pairs_[q].j;
    for (int seg : {static_cast<int>(2 * k), static_cast<int>(2 * k + 1)}) {
      Eigen::Vector2d a, b;
      std::size_t pa = 0, pb = 0;
      if (!pin_segment(seg, a, b, pa, pb)) continue;
      BoundaryContact bc;
      const int kind = segment_contact(a, b, c, r, bc);
      if (kind < 0 || kind == 2) continue;
      if (kind == 1) {
        const int prev = pin_previous_segment(seg);
        BoundaryContact other;
        if (prev >= 0 && pin_segment(prev, a, b, pa, pb) && segment_contact(a, b, c, r, other) != 2)
          continue;
      }
      bc.segment = seg;
      out.push_back(bc);
    }
  }
  if (out.size() - first < 2) return;
  auto by_segment = [](const BoundaryContact& x, const BoundaryContact& y) {
    return x.segment < y.segment;
  };
  if (!multi_body_) {
    merge_patch_contacts(out, first, r);
    std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(), by_segment);
    return;
  }
  // Several bodies: the patches of one body merge, then the segment order is restored.
  thread_local std::vector<BoundaryContact> merged, group;
  merged.clear();
  std::vector<char> done(out.size() - first, 0);
  for (std::size_t u = first; u < out.size(); ++u) {
    if (done[u - first] != 0) continue;
    const int body = pinballs_.body[static_cast<std::size_t>(out[u].segment / 2)];
    group.clear();
    for (std::size_t w = u; w < out.size(); ++w)
      if (done[w - first] == 0 && pinballs_.body[static_cast<std::size_t>(out[w].segment / 2)] == body) {
        group.push_back(out[w]);
        done[w - first] = 1;
      }
    merge_patch_contacts(group, 0, r);
    merged.insert(merged.end(), group.begin(), group.end());
  }
  std::sort(merged.begin(), merged.end(), by_segment);
  out.resize(first);
  out.insert(out.end(), merged.begin(), merged.end());
}

double DemSystem::critical_time_step(const Discs& discs,
                                     const std::vector<ContactProperties>& materials,
                                     const std::vector<ContactProperties>& boundaries,
                                     bool has_boundaries, double k_n, double k_t,
                                     const std::vector<ContactProperties>& surfaces,
                                     double node_mass) {
  if (discs.size() == 0) return kInf;
  const double m_min = *std::min_element(discs.mass.begin(), discs.mass.end());
  double zn_pair = 0.0, zt_pair = 0.0, zn_boundary = 0.0, zt_boundary = 0.0;
  for (const auto& a : materials)
    for (const auto& b : materials) {
      zn_pair = std::max(zn_pair, clipped_damping_ratio_for_restitution(
                                      std::sqrt(a.restitution_normal * b.restitution_normal)));
      zt_pair = std::max(zt_pair, damping_ratio_from_restitution(std::sqrt(
                                      a.restitution_tangential * b.restitution_tangential)));
    }
  for (const auto& b : boundaries) {
    zn_boundary = std::max(zn_boundary, clipped_damping_ratio_for_restitution(b.restitution_normal));
    zt_boundary = std::max(zt_boundary, damping_ratio_from_restitution(b.restitution_tangential));
  }
  double dt = kInf;
  // Two of the lightest discs: m_eff = m/2, tangential m_t = m_eff/3 (solid discs).
  if (discs.size() > 1) {
    dt = std::min(dt, iw::critical_time_step(k_n, 0.5 * m_min, zn_pair));
    dt = std::min(dt, iw::critical_time_step(k_t, 0.5 * m_min / 3.0, zt_pair));
  }
  if (has_boundaries) {
    dt = std::min(dt, iw::critical_time_step(k_n, m_min, zn_boundary));
    dt = std::min(dt, iw::critical_time_step(k_t, m_min / 3.0, zt_boundary));
  }
  const double m_surface = node_mass > 0.0 ? m_min * node_mass / (m_min + node_mass) : m_min;
  for (const auto& s : surfaces) {
    dt = std::min(dt, iw::critical_time_step(
                          k_n, m_surface, clipped_damping_ratio_for_restitution(s.restitution_normal)));
    dt = std::min(dt, iw::critical_time_step(k_t, m_surface / 3.0,
                                             damping_ratio_from_restitution(s.restitution_tangential)));
  }
  return dt;
}

template <class Law>
auto DemSystem::driven_contact(const Law& law, bool commit, const PairLaw& pl,
                               const DiscPairKinematics& kin, std::size_t i, double r1,
                               double omega_surface, const Eigen::Vector2d& prev,
                               Eigen::Vector2d& next, ContactRecord& rec, double& spring_normal,
                               double& spring_tangential, double& slope, double& slope_t) {
  const Discs& d = discs_;
  const double dt = parameters_.dt;
  const double k_n = pl.k_n, k_t = pl.k_t;
  // As against a boundary, the dashpots are sized on the rock's mass (the body is far heavier).
  const double m = d.mass[i];
  const double m_t = tangential_effective_mass(kInf, m, 0.0, d.radius[i], kInf, d.inertia[i]);
  rec.i = i;
  rec.j = kNoDisc;
  double s_n = 0.0, s_t = 0.0, fr = 0.0, fixed = 0.0;
  const auto c = law(true, pl, kin, m, m_t, r1, d.radius[i], d.inertia[i], d.omega[i] - omega_surface,
                     prev, next, rec, s_n, s_t, fr, fixed);
  if (commit) {
    spring_normal += s_n;
    spring_tangential += s_t;
    records_friction_ += fr;
    records_fixed_ += fixed;
  }
  // The slopes of the normal and (while it sticks) tangential force on the body against the
  // surface's end-of-step position (spring, and the dashpot through the path velocity), for the
  // coupled interface solve; 0 where the dashpot clip holds the force at 0.
  const double f_n = rec.damping_normal + k_n * kin.overlap;
  const bool sticks = k_t > 0.0 && f_n > 0.0 &&
                      rec.tangential_force.squaredNorm() < pl.mu * pl.mu * f_n * f_n * (1.0 - 1e-9);
  slope = f_n > 0.0 ? k_n + damping_coefficient(pl.zeta_n, m, k_n) / dt : 0.0;
  slope_t = sticks ? k_t + damping_coefficient(pl.zeta_t, m_t, k_t) / dt : 0.0;
  return c;
}

template <class Law>
void DemSystem::pinball_contacts(const Law& law, bool commit, double& spring_normal,
                                 double& spring_tangential) {
  if (commit) {
    next_pin_history_.clear();
    pinball_forces_.clear();
  }
  pin_trial_.clear();
  if (pinballs_.polyline()) {
    polyline_pinball_contacts(law, commit, spring_normal, spring_tangential);
  } else {
    Discs& d = discs_;
    // Disc-pinball contacts, the pinball as its sphere: the pinball is disc 1, driven with the
    // FE body; as against a boundary, the dashpots are sized on the rock's mass. A rock
    // pressing on several pinballs of one body meets one surface: its dashpots share the
    // damping of one contact whose stiffness is the sum of theirs (docs/design.md, "FE-DEM
    // coupling"): pinball k takes the damping ratio zeta w_k with w_k = delta_k / sqrt(sum_j
    // delta_j^2) over the rock's pinballs of that body. One pinball: w = 1; N equal overlaps:
    // N dashpots of c / sqrt(N), the damping ratio zeta of the N springs together, so the
    // restitution does not depend on how finely the pinballs are laid; a pinball entering
    // contact enters with weight 0.
    const Pinballs& pb = pinballs_;
    // Pass 1: the overlaps, and per (rock, body) the sum of their squares. pin_pairs_ is in
    // ascending (rock, pinball) order, so a rock's pairs are consecutive.
    pin_overlap_.resize(pin_pairs_.size());
    pin_share_.resize(pin_pairs_.size());
    for (std::size_t q = 0; q < pin_pairs_.size(); ++q) {
      const auto [i, k] = pin_pairs_[q];
      const double dx = d.x[i] - pb.x[k], dy = d.y[i] - pb.y[k], reach = d.radius[i] + pb.radius[k];
      const double r2 = dx * dx + dy * dy;
      pin_overlap_[q] = r2 >= reach * reach ? 0.0 : reach - std::sqrt(r2);
    }
    for (std::uint64_t key : pin_excluded_)
      for (std::size_t q = 0; q < pin_pairs_.size(); ++q)
        if (pair_key(pin_pairs_[q].i, pin_pairs_[q].j) == key) pin_overlap_[q] = 0.0;
    for (std::size_t q0 = 0; q0 < pin_pairs_.size();) {
      std::size_t q1 = q0 + 1;
      while (q1 < pin_pairs_.size() && pin_pairs_[q1].i == pin_pairs_[q0].i) ++q1;
      for (std::size_t q = q0; q < q1; ++q) {
        if (!(pin_overlap_[q] > 0.0)) continue;
        const int body = pb.body[pin_pairs_[q].j];
        double sum2 = 0.0;
        for (std::size_t p = q0; p < q1; ++p)
          if (pb.body[pin_pairs_[p].j] == body) sum2 += pin_overlap_[p] * pin_overlap_[p];
        pin_share_[q] = pin_overlap_[q] / std::sqrt(sum2);
      }
      q0 = q1;
    }
    // A trial reads the springs without passing the walk's end (which would release those of
    // the contacts it did not meet): released energy is booked by the committed evaluation.
    double released_unused = 0.0;
    // A key is (disc, pinball): the pinball's body gives the stiffness.
    auto k_t_of = [this](std::uint64_t key) {
      return surface_law(static_cast<std::size_t>(key >> 32), pinballs_.body[key & 0xffffffffu]).k_t;
    };
    HistoryWalk walk(pin_history_, k_t_of, commit ? released_spring_energy_ : released_unused);
    for (std::size_t q = 0; q < pin_pairs_.size(); ++q) {
      if (!(pin_overlap_[q] > 0.0)) continue;
      const auto [i, k] = pin_pairs_[q];
      const Eigen::Vector2d centre(pb.x[k], pb.y[k]);
      const DiscPairKinematics kin =
          disc_pair_kinematics(centre, {pb.vx[k], pb.vy[k]}, pb.omega[k], pb.radius[k],
                               {d.x[i], d.y[i]}, {d.vx[i], d.vy[i]}, d.omega[i], d.radius[i]);
      if (kin.overlap <= 0.0) continue;
      const std::uint64_t key = pair_key(i, k);
      const Eigen::Vector2d prev = walk.spring_of(key);
      PairLaw pl = surface_law(i, pb.body[k]);
      pl.zeta_n *= pin_share_[q];
      pl.zeta_t *= pin_share_[q];
      pl.discrete = false;
      Eigen::Vector2d next = Eigen::Vector2d::Zero();
      ContactRecord rec;
      double slope = 0.0, slope_t = 0.0;
      const auto c = driven_contact(law, commit, pl, kin, i, pb.radius[k], pb.omega[k], prev, next,
                                    rec, spring_normal, spring_tangential, slope, slope_t);
      const Eigen::Vector2d arm = pb.radius[k] * kin.normal;
      const Eigen::Vector2d on_body = -c.force;
      const double moment = arm.x() * on_body.y() - arm.y() * on_body.x() - rec.rolling_torque;
      pin_trial_.push_back({k, i, on_body, moment, kin.normal, slope, slope_t,
                            static_cast<int>(pin_trial_.size()), key, 1.0, arm});
      if (!commit) continue;
      d.fx[i] += c.force.x();
      d.fy[i] += c.force.y();
      d.torque[i] += c.torque_2;
      rec.driven = true;
      rec.surface_velocity = Eigen::Vector2d(pb.vx[k] - pb.omega[k] * arm.y(),
                                             pb.vy[k] + pb.omega[k] * arm.x());
      rec.surface_omega = pb.omega[k];
      records_.push_back(rec);
      pinball_forces_.push_back({k, centre + arm, on_body, moment});
      next_pin_history_.push_back({key, next});
    }
    if (commit) walk.finish();
  }
  if (commit) std::swap(pin_history_, next_pin_history_);
}

template <class Law>
void DemSystem::polyline_pinball_contacts(const Law& law, bool commit, double& spring_normal,
                                          double& spring_tangential) {
  // Disc-pinball contacts on the polyline through the pinballs' face points (Pinballs): one
  // contact per patch, as against a rigid polyline whose vertices move with the pinballs, its
  // force shared between the two end vertices' pinballs. The dashpots are sized on the rock's
  // mass, as against a boundary.
  Discs& d = discs_;
  const Pinballs& pb = pinballs_;
  // The tangential springs: a contact keeps the spring of its segment's contact at the last
  // step, or else of a contact of the same disc on a segment next to it (a rock sliding along
  // the face passes from segment to segment: at 8 pinballs per edge a 30 degree impact crosses
  // several, and restarting the spring at each made v_t' 7 % high). A trial only reads them:
  // the springs released (of contacts that ended) are booked by the committed evaluation.
  double released_unused = 0.0;
  double& released = commit ? released_spring_energy_ : released_unused;
  const std::vector<History>& h = pin_history_;
  std::size_t at = 0;
  // A key is (disc, segment): the segment's pinball's body gives the stiffness.
  auto release = [&](const History& e) {
    const std::size_t k = static_cast<std::size_t>((e.key & 0xffffffffu) / 2);
    released += 0.5 * surface_law(static_cast<std::size_t>(e.key >> 32), pb.body[k]).k_t *
                e.spring.squaredNorm();
  };
  int contact = 0;
  auto vertex_velocity = [&](std::size_t k, const Eigen::Vector2d& at) {
    const Eigen::Vector2d arm = at - Eigen::Vector2d(pb.x[k], pb.y[k]);
    return Eigen::Vector2d(pb.vx[k] - pb.omega[k] * arm.y(), pb.vy[k] + pb.omega[k] * arm.x());
  };
  for (std::size_t q0 = 0; q0 < pin_pairs_.size();) {
    const std::size_t i = pin_pairs_[q0].i;
    std::size_t q1 = q0 + 1;
    while (q1 < pin_pairs_.size() && pin_pairs_[q1].i == i) ++q1;
    pin_found_.clear();
    pin_polyline_contacts(i, q0, q1, pin_found_);
    q0 = q1;
    // Disc i's springs at the last step: h[h0, at).
    while (at < h.size() && h[at].key < pair_key(i, 0)) release(h[at++]);
    const std::size_t h0 = at;
    while (at < h.size() && h[at].key < pair_key(i + 1, 0)) ++at;
    pin_spring_.assign(pin_found_.size(), Eigen::Vector2d::Zero());
    pin_spring_used_.assign(at - h0, 0);
    pin_matched_.assign(pin_found_.size(), 0);
    auto segment_of = [&](std::size_t e) { return static_cast<int>(h[e].key & 0xffffffffu); };
    for (int pass = 0; pass < 2; ++pass)
      for (std::size_t u = 0; u < pin_found_.size(); ++u) {
        const int seg = pin_found_[u].segment;
        for (std::size_t e = h0; e < at && pin_matched_[u] == 0; ++e) {
          if (pin_spring_used_[e - h0] != 0) continue;
          const int was = segment_of(e);
          if (pass == 0 ? was != seg
                        : pin_previous_segment(seg) != was && pin_previous_segment(was) != seg)
            continue;
          pin_spring_[u] = h[e].spring;
          pin_spring_used_[e - h0] = 1;
          pin_matched_[u] = 1;
        }
      }
    for (std::size_t e = h0; e < at; ++e)
      if (pin_spring_used_[e - h0] == 0) release(h[e]);
    const Eigen::Vector2d centre(d.x[i], d.y[i]);
    for (std::size_t u = 0; u < pin_found_.size(); ++u) {
      const BoundaryContact& bc = pin_found_[u];
      const std::uint64_t key = pair_key(i, static_cast<std::size_t>(bc.segment));
      if (std::any_of(pin_excluded_.begin(), pin_excluded_.end(),
                      [&](std::uint64_t e) { return same_pinball_contact(e, key); })) {
        release({key, pin_spring_[u]});
        continue;
      }
      Eigen::Vector2d a, b;
      std::size_t pa = 0, pbk = 0;
      (void)pin_segment(bc.segment, a, b, pa, pbk);
      // The share of the end vertex: the contact point's place along the segment (0 at a
      // vertex contact, which is always the segment's start).
      const double t =
          bc.vertex ? 0.0 : std::clamp((bc.point - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      const Eigen::Vector2d on_segment = (1.0 - t) * a + t * b;
      const Eigen::Vector2d v_surface =
          (1.0 - t) * vertex_velocity(pa, a) + t * vertex_velocity(pbk, b);
      const double omega_surface = (1.0 - t) * pb.omega[pa] + t * pb.omega[pbk];
      const DiscPairKinematics kin =
          disc_pair_kinematics(bc.point, v_surface, omega_surface, 0.0, centre,
                               {d.vx[i], d.vy[i]}, d.omega[i], d.radius[i]);
      const Eigen::Vector2d prev = pin_spring_[u];
      if (kin.overlap <= 0.0) {
        release({key, prev});
        continue;
      }
      PairLaw pl = surface_law(i, pb.body[pa]);
      pl.discrete = false;
      Eigen::Vector2d next = Eigen::Vector2d::Zero();
      ContactRecord rec;
      double slope = 0.0, slope_t = 0.0;
      const auto c = driven_contact(law, commit, pl, kin, i, 0.0, omega_surface, prev, next, rec,
                                    spring_normal, spring_tangential, slope, slope_t);
      const Eigen::Vector2d on_body = -c.force;
      // Each vertex's share with the moment of the vertex's arm from its pinball's centre, the
      // transpose of v_surface above: the shares do the work the DEM books on the surface.
      auto share = [&](std::size_t k, const Eigen::Vector2d& at, double w) {
        const Eigen::Vector2d arm = at - Eigen::Vector2d(pb.x[k], pb.y[k]);
        const Eigen::Vector2d f = w * on_body;
        const double moment = arm.x() * f.y() - arm.y() * f.x() - w * rec.rolling_torque;
        pin_trial_.push_back({k, i, f, moment, kin.normal, slope, slope_t, contact, key, w, arm});
        if (commit) pinball_forces_.push_back({k, bc.point, f, moment});
      };
      if (pa == pbk || t == 0.0) {
        share(pa, pa == pbk ? on_segment : a, 1.0);
      } else if (t == 1.0) {
        share(pbk, b, 1.0);
      } else {
        share(pa, a, 1.0 - t);
        share(pbk, b, t);
      }
      ++contact;
      if (!commit) continue;
      d.fx[i] += c.force.x();
      d.fy[i] += c.force.y();
      d.torque[i] += c.torque_2;
      rec.driven = true;
      rec.surface_velocity = v_surface;
      rec.surface_omega = omega_surface;
      records_.push_back(rec);
      next_pin_history_.push_back({key, next});
    }
  }
  while (at < h.size()) release(h[at++]);
}

void DemSystem::compute_forces(bool trial) {
  Discs& d = discs_;
  const std::size_t n = d.size();
  const double dt = parameters_.dt;
  // Spring energies summed in locals (kept in registers across the contact loops), stored at
  // the end.
  double spring_normal = 0.0, spring_tangential = 0.0;
  const std::size_t nm = materials_.size();

  // One contact: force on disc 2, torques on both, rolling resistance, energy terms, history.
  // It writes only its arguments, so the disc-disc chunks can call it in parallel.
  struct Contact {
    Eigen::Vector2d force;   // on disc 2 (the disc, for a boundary, edge or pinball contact)
    double torque_1, torque_2;
  };
  auto law = [dt](bool surface_contact, const PairLaw& pl, const DiscPairKinematics& kin,
                            double m_eff, double m_t, double r1, double r2, double i_eff,
                            double omega_rel, const Eigen::Vector2d& spring_prev,
                            Eigen::Vector2d& spring_next, auto& rec, double& spring_n,
                            double& spring_t, double& friction, double& tangential_fixed)
                            __attribute__((always_inline)) -> Contact {
    // A boundary, edge or pinball contact fills a ContactRecord, a disc-disc one a PairRecord.
    constexpr bool full = std::is_same_v<std::remove_cvref_t<decltype(rec)>, ContactRecord>;
    const double k_n = pl.k_n, k_t = pl.k_t;
    double c_n = damping_coefficient(pl.zeta_n, m_eff, k_n);
    if (pl.discrete && c_n > 0.0) {
      // omega dt = dt sqrt(k / m) = 2 zeta k dt / c.
      c_n *= pl.damping.ratio(2.0 * pl.zeta_n * k_n * dt / c_n) *
             onset_damping_share(kin.overlap, kin.overlap_rate, dt);
    }
    const double c_t = damping_coefficient(pl.zeta_t, m_t, k_t);
    const double f_n = normal_force(k_n, c_n, kin.overlap, kin.overlap_rate);
    spring_n += 0.5 * k_n * kin.overlap * kin.overlap;
    if constexpr (full) {
      rec.normal = kin.normal;
      rec.r1 = r1;
      rec.r2 = r2;
    } else {
      rec.nx = kin.normal.x();
      rec.ny = kin.normal.y();
    }
    rec.damping_normal = f_n - k_n * kin.overlap;
    Eigen::Vector2d force = f_n * kin.normal;
    if (pl.mu > 0.0 || k_t > 0.0) {
      const TangentialResult t =
          tangential_force(spring_prev, kin.normal, kin.tangential_velocity, dt, k_t, c_t,
                           pl.mu, f_n);
      spring_next = t.spring;
      if constexpr (full) {
        rec.tangential_force = t.force;
      } else {
        rec.tx = t.force.x();
        rec.ty = t.force.y();
      }
      // The parts of the tangential ledger that do not need the full-step velocities are
      // summed here (the record keeps only what account_dissipation needs).
      const double spring_change =
          0.5 * k_t * (t.spring.squaredNorm() - spring_prev.squaredNorm());
      friction += t.friction_dissipation;
      tangential_fixed -= spring_change + t.friction_dissipation;
      spring_t += 0.5 * k_t * t.spring.squaredNorm();
      force += t.force;
    }
    const PairTorques tq = contact_torques(kin.normal, r1, r2, force);
    double roll_on_2 = 0.0;
    if (pl.mu_r > 0.0 && omega_rel != 0.0) {
      const double r_eff = surface_contact ? r2 : r1 * r2 / (r1 + r2);
      const double cap = std::abs(omega_rel) * i_eff / dt;   // do not reverse the spin
      const double m_r = std::min(pl.mu_r * r_eff * f_n, cap);
      roll_on_2 = -std::copysign(m_r, omega_rel);
    }
    rec.rolling_torque = roll_on_2;
    if constexpr (full) rec.force = force;
    return {force, tq.on_1 - roll_on_2, tq.on_2 + roll_on_2};
  };
  // A boundary, edge or pinball contact (serial): the law, its record, the force on the disc.
  auto apply = [&](std::size_t i, const PairLaw& pl, const DiscPairKinematics& kin, double m_eff,
                   double m_t, double r1, double r2, double i_eff, double omega_rel,
                   const Eigen::Vector2d& spring_prev,
                   Eigen::Vector2d& spring_next) -> Eigen::Vector2d {
    ContactRecord rec;
    rec.i = i;
    rec.j = kNoDisc;
    const Contact c = law(true, pl, kin, m_eff, m_t, r1, r2, i_eff, omega_rel, spring_prev,
                          spring_next, rec, spring_normal, spring_tangential, records_friction_,
                          records_fixed_);
    records_.push_back(rec);
    d.fx[i] += c.force.x();
    d.fy[i] += c.force.y();
    d.torque[i] += c.torque_2;
    return c.force;
  };

  // The energy of the tangential springs of contacts that ended (booked as friction by
  // account_dissipation); a list rebuild adds that of pairs it drops (a rebuild made by a
  // trial evaluation of this step included).
  released_spring_energy_ = trial ? 0.0 : trial_released_;
  trial_released_ = 0.0;
  if (time_phases_) {
    const auto t0 = std::chrono::steady_clock::now();
    refresh_neighbours();
    detection_s_ += seconds_since(t0);
  } else {
    refresh_neighbours();
  }
  if (trial) {
    // Only the disc-pinball contacts, into pin_trial_: nothing else is changed (the list
    // refreshed above serves the evaluation that follows).
    trial_released_ = released_spring_energy_;
    released_spring_energy_ = 0.0;
    pinball_contacts(law, false, spring_normal, spring_tangential);
    return;
  }

  // The accumulators start from zero, plus the weight under gravity, in one pass over the discs
  // (on threads above kParallelDiscs). "0.0 +" keeps the bits of zeroing and then adding. On
  // threads without air drag the pass is folded into the per-disc gather of the pair forces
  // below (the same values, one parallel loop fewer).
  const std::optional<Eigen::Vector2d> gravity = parameters_.gravity;
  auto init_forces = [&] {
    const long nd = static_cast<long>(n);
    if (gravity) {
      const Eigen::Vector2d g = *gravity;
      for_range(nd, nd > kParallelDiscs, [&](long k) {
        const std::size_t i = static_cast<std::size_t>(k);
        d.fx[i] = 0.0 + d.mass[i] * g.x();
        d.fy[i] = 0.0 + d.mass[i] * g.y();
        d.torque[i] = 0.0;
      });
    } else {
      for_range(nd, nd > kParallelDiscs, [&](long k) {
        const std::size_t i = static_cast<std::size_t>(k);
        d.fx[i] = d.fy[i] = d.torque[i] = 0.0;
      });
    }
    if (parameters_.air_drag > 0.0) {
      const double c = parameters_.air_drag;
      for (std::size_t i = 0; i < n; ++i) {
        d.fx[i] -= c * d.mass[i] * d.vx[i];
        d.fy[i] -= c * d.mass[i] * d.vy[i];
      }
    }
  };

  // Contact history of the boundary, edge and pinball contacts: the previous step's list is sorted
  // by key and each loop below meets its keys in ascending order (HistoryWalk). (The disc-disc
  // springs are kept in place along the Verlet list instead.)

  // Disc-disc contacts from the NBS grid. The listed pairs are cut into chunks of kChunk, a
  // split fixed by the list and not by the threads; each chunk reads and writes the tangential
  // springs of its own pairs in place (pair_spring_, in list order), and sums its own energy
  // terms, and the chunks are joined in order. On one thread (or one chunk) each contact adds
  // its force to its two discs at once, in pair order; on threads each chunk writes its pairs'
  // forces to pair_force_ and then each disc gathers its pairs' forces in pair order, the same
  // additions in the same order. Either way the result is the same bits.
  records_.clear();
  records_friction_ = records_fixed_ = 0.0;
  pair_records_.clear();
  const std::size_t n_pairs = pairs_.size();
  const std::size_t n_chunks = (n_pairs + kChunk - 1) / kChunk;
  const bool threaded = n_chunks > 1 && thread_count() > 1;
  const bool fold_init = threaded && !(parameters_.air_drag > 0.0);
  if (!fold_init) init_forces();
  if (chunks_.size() < n_chunks) chunks_.resize(n_chunks);
  record_groups_.clear();
  {
    // One chunk: `emit(p, contact, record)` takes each contact evaluated. A pair of two
    // sleeping discs is not evaluated: its spring stays as it is.
    const bool sleep_on = !asleep_.empty();
    Eigen::Vector2d* const spring = pair_spring_.data();
    std::uint8_t* const touching = pair_touching_.data();
    auto run_chunk = [&](std::size_t c, PairChunk& out, auto&& emit)
                         __attribute__((always_inline)) {
      // Sums in locals (registers across the loop), stored at the end.
      double s_normal = 0.0, s_tangential = 0.0, released = 0.0, friction = 0.0, fixed = 0.0;
      std::size_t contacts = 0;
      const std::size_t p0 = c * kChunk, p1 = std::min(p0 + kChunk, n_pairs);
      // A contact that ended takes its tangential spring energy with it: released by sliding as
      // the normal force (and so the Coulomb cap) went to zero.
      auto law_of_pair = [&](std::size_t p) -> const PairLaw& {
        return pair_laws_[static_cast<std::size_t>(d.material[pairs_[p].i]) * nm +
                          static_cast<std::size_t>(d.material[pairs_[p].j])];
      };
      auto end_contact = [&](std::size_t p) {
        if (touching[p] == 0) return;   // its spring is zero
        released += 0.5 * law_of_pair(p).k_t * spring[p].squaredNorm();
        spring[p].setZero();
        touching[p] = 0;
      };
      std::size_t fetched = 0;   // disc arrays asked for up to disc fetched + kFetchAhead
      for (std::size_t p = p0; p < p1; ++p) {
        const std::size_t i = pairs_[p].i, j = pairs_[p].j;
        if (i >= fetched) {   // once per half cache line of doubles
          const std::size_t f = std::min(i + kFetchAhead, n - 1);
          prefetch_at<0>(f, d.x, d.y, d.vx, d.vy, d.omega, d.radius, d.mass, d.inertia,
                         d.material);
          prefetch_at<1>(f, d.fx, d.fy, d.torque);
          fetched = i + 4;
        }
        // Most listed pairs of a settled pile are in contact, but not all (the list has a
        // skin): reject on the squared distance before any square root.
        const double dx = d.x[j] - d.x[i], dy = d.y[j] - d.y[i], reach = d.radius[i] + d.radius[j];
        if (dx * dx + dy * dy >= reach * reach) {
          end_contact(p);
          continue;
        }
        if (sleep_on && asleep_[i] != 0 && asleep_[j] != 0) {
          // Both frozen: the spring energies stay in the ledger, the spring as it is.
          const double overlap = reach - std::sqrt(dx * dx + dy * dy);
          if (overlap <= 0.0) {
            end_contact(p);
            continue;
          }
          const PairLaw& frozen = law_of_pair(p);
          s_normal += 0.5 * frozen.k_n * overlap * overlap;
          s_tangential += 0.5 * frozen.k_t * spring[p].squaredNorm();
          touching[p] = 1;
          ++contacts;
          continue;
        }
        const DiscPairKinematics kin = disc_pair_kinematics(
            {d.x[i], d.y[i]}, {d.vx[i], d.vy[i]}, d.omega[i], d.radius[i], {d.x[j], d.y[j]},
            {d.vx[j], d.vy[j]}, d.omega[j], d.radius[j]);
        if (kin.overlap <= 0.0) {
          end_contact(p);
          continue;
        }
        const Eigen::Vector2d prev = spring[p];   // zero for a new contact
        const PairLaw& pl = pair_laws_[static_cast<std::size_t>(d.material[i]) * nm +
                                       static_cast<std::size_t>(d.material[j])];
        const double m_eff = effective_mass(d.mass[i], d.mass[j]);
        const double m_t = tangential_effective_mass(d.mass[i], d.mass[j], d.radius[i],
                                                     d.radius[j], d.inertia[i], d.inertia[j]);
        const double i_eff = d.inertia[i] * d.inertia[j] / (d.inertia[i] + d.inertia[j]);
        Eigen::Vector2d next = Eigen::Vector2d::Zero();
        PairRecord rec;
        rec.i = static_cast<std::uint32_t>(i);
        rec.j = static_cast<std::uint32_t>(j);
        const Contact ct = law(false, pl, kin, m_eff, m_t, d.radius[i], d.radius[j], i_eff,
                               d.omega[j] - d.omega[i], prev, next, rec, s_normal,
                               s_tangential, friction, fixed);
        spring[p] = next;
        touching[p] = 1;
        ++contacts;
        emit(p, ct, rec);
      }
      out.spring_normal = s_normal;
      out.spring_tangential = s_tangential;
      out.released = released;
      out.friction = friction;
      out.tangential_fixed = fixed;
      out.contacts = contacts;
    };
    if (!threaded) {
      std::size_t from = 0;
      for (std::size_t c = 0; c < n_chunks; ++c) {
        run_chunk(c, chunks_[c], [&](std::size_t p, const Contact& ct, const PairRecord& rec) {
          const std::size_t i = pairs_[p].i, j = pairs_[p].j;
          d.fx[j] += ct.force.x();
          d.fy[j] += ct.force.y();
          d.torque[j] += ct.torque_2;
          d.fx[i] -= ct.force.x();
          d.fy[i] -= ct.force.y();
          d.torque[i] += ct.torque_1;
          pair_records_.push_back(rec);
        });
        record_groups_.push_back({from, pair_records_.size()});
        from = pair_records_.size();
      }
    } else {
      pair_force_.resize(n_pairs);
      const long chunks = static_cast<long>(n_chunks);
      const long nd = static_cast<long>(n);
      // One parallel region: the chunks, then the per-disc gather.
#pragma omp parallel
      {
#pragma omp for schedule(static)
      for (long c = 0; c < chunks; ++c) {
        PairChunk& out = chunks_[static_cast<std::size_t>(c)];
        out.records.clear();
        // Pairs apart (or both asleep) get a zero force, so that the gather below adds every
        // listed pair without a branch: adding +0 leaves a sum as it is (it is never -0: it
        // starts at +0 or a weight, and exact cancellation gives +0), so the bits are those
        // of the one-thread path, which skips them.
        const std::size_t p0 = static_cast<std::size_t>(c) * kChunk;
        const std::size_t p1 = std::min(p0 + kChunk, n_pairs);
        std::size_t zeroed = p0;   // pairs [p0, zeroed) written
        run_chunk(static_cast<std::size_t>(c), out,
                  [&](std::size_t p, const Contact& ct, const PairRecord& rec) {
                    std::fill(pair_force_.begin() + static_cast<std::ptrdiff_t>(zeroed),
                              pair_force_.begin() + static_cast<std::ptrdiff_t>(p), PairForce{});
                    pair_force_[p] = {ct.force.x(), ct.force.y(), {ct.torque_1, ct.torque_2}};
                    zeroed = p + 1;
                    out.records.push_back(rec);
                  });
        std::fill(pair_force_.begin() + static_cast<std::ptrdiff_t>(zeroed),
                  pair_force_.begin() + static_cast<std::ptrdiff_t>(p1), PairForce{});
      }
      // Each disc gathers its pairs' forces (disc_pairs_: pair index x 2, + 1 where it is j):
      // + the force where it is j, - where it is i (x + (-1) f is x - f exactly).
#pragma omp for schedule(static)
      for (long k = 0; k < nd; ++k) {
        const std::size_t i = static_cast<std::size_t>(k);
        double fx, fy, t;
        if (!fold_init) {
          fx = d.fx[i];
          fy = d.fy[i];
          t = d.torque[i];
        } else if (gravity) {   // as init_forces() sets them
          fx = 0.0 + d.mass[i] * gravity->x();
          fy = 0.0 + d.mass[i] * gravity->y();
          t = 0.0;
        } else {
          fx = fy = t = 0.0;
        }
        for (std::uint32_t q = disc_pairs_start_[i]; q < disc_pairs_start_[i + 1]; ++q) {
          const std::uint32_t e = disc_pairs_[q];
          const PairForce& pf = pair_force_[e >> 1];
          const double sign = 2.0 * static_cast<double>(e & 1u) - 1.0;
          fx += sign * pf.fx;
          fy += sign * pf.fy;
          t += pf.torque[e & 1u];
        }
        d.fx[i] = fx;
        d.fy[i] = fy;
        d.torque[i] = t;
      }
      }   // omp parallel
    }
    pair_contacts_ = 0;
    for (std::size_t c = 0; c < n_chunks; ++c) {
      spring_normal += chunks_[c].spring_normal;
      spring_tangential += chunks_[c].spring_tangential;
      released_spring_energy_ += chunks_[c].released;
      pair_contacts_ += chunks_[c].contacts;
    }
  }
  records_threaded_ = threaded;

  // Disc-polyline contacts: rigid boundaries (at rest) and, in the smooth coupling mode, the
  // driven edges of an FE body (each vertex with its velocity, interpolated along a segment).
  // The surface is far heavier than a rock, so the dashpots are sized on the rock's mass.
  auto polyline_loop = [&](const std::vector<RigidPolyline>& lines,
                           const std::vector<std::pair<std::size_t, std::size_t>>& candidates,
                           const std::vector<std::vector<Eigen::Vector2d>>* velocity,
                           std::vector<History>& history, std::vector<History>& next_history,
                           auto&& law_of, std::vector<EdgeForce>* forces) {
    next_history.clear();
    // A key is (disc, line, segment): the disc and the line give the law and its stiffness.
    auto k_t_of = [&](std::uint64_t key) {
      return law_of(static_cast<std::size_t>(key >> 32),
                    lines[static_cast<std::size_t>((key >> 20) & 0xfffu)])
          .k_t;
    };
    HistoryWalk walk(history, k_t_of, released_spring_energy_);
    for (const auto& [i, l] : candidates) {
      const RigidPolyline& line = lines[l];
      const Eigen::Vector2d c(d.x[i], d.y[i]);
      boundary_contacts_.clear();
      polyline_contacts(line, c, d.radius[i], boundary_contacts_);
      for (const auto& bc : boundary_contacts_) {
        double s = 0.0;
        Eigen::Vector2d v_surface = Eigen::Vector2d::Zero();
        if (velocity) {
          const Eigen::Vector2d a = line.a(bc.segment), b = line.b(bc.segment);
          s = std::clamp((bc.point - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
          const std::size_t va = static_cast<std::size_t>(bc.segment);
          const std::size_t vb = (va + 1) % line.points.size();
          v_surface = (1.0 - s) * (*velocity)[l][va] + s * (*velocity)[l][vb];
        }
        const DiscPairKinematics kin = disc_pair_kinematics(
            bc.point, v_surface, 0.0, 0.0, c, {d.vx[i], d.vy[i]}, d.omega[i], d.radius[i]);
        if (kin.overlap <= 0.0) continue;
        const std::uint64_t key = boundary_key(i, static_cast<int>(l), bc.segment);
        const Eigen::Vector2d prev = walk.spring_of(key);
        const double m = d.mass[i];
        const double m_t = tangential_effective_mass(kInf, m, 0.0, d.radius[i], kInf, d.inertia[i]);
        Eigen::Vector2d next = Eigen::Vector2d::Zero();
        const Eigen::Vector2d force = apply(i, law_of(i, line), kin, m, m_t, 0.0, d.radius[i],
                                            d.inertia[i], d.omega[i], prev, next);
        if (forces) {
          ContactRecord& rec = records_.back();
          rec.driven = true;
          rec.surface_velocity = v_surface;
          forces->push_back({l, bc.segment, s, bc.point, -force});
        }
        next_history.push_back({key, next});
      }
    }
    walk.finish();
    std::swap(history, next_history);
  };
  const std::size_t nb = boundaries_.size();
  polyline_loop(lines_, boundary_candidates_, nullptr, boundary_history_, next_boundary_history_,
                [&](std::size_t i, const RigidPolyline& line) -> const PairLaw& {
                  return boundary_laws_[static_cast<std::size_t>(d.material[i]) * nb +
                                    static_cast<std::size_t>(line.boundary)];
                },
                nullptr);
  edge_forces_.clear();
  polyline_loop(edges_.lines, edge_candidates_, &edges_.velocity, edge_history_,
                next_edge_history_,
                [&](std::size_t i, const RigidPolyline& line) -> const PairLaw& {
                  return surface_law(i, line.boundary);
                },
                &edge_forces_);

  pinball_contacts(law, true, spring_normal, spring_tangential);

  // Pinball-pinball contacts between two FE bodies (a function of its own: inlined here it
  // made the compiler stop inlining the disc-disc laws, 40 % slower on a pile).
  if (multi_body_) body_contacts(spring_normal, spring_tangential);
  energy_.spring_normal = spring_normal;
  energy_.spring_tangential = spring_tangential;
}

void DemSystem::body_contacts(double& spring_normal, double& spring_tangential) {
  const double dt = parameters_.dt;
  // Pinball-pinball contacts between two FE bodies: both pinballs are driven, no disc takes a
  // force; each pinball's force and moment about its centre go to its body.
    next_pin_pin_history_.clear();
    const Pinballs& pb = pinballs_;
    const std::size_t nbody = surfaces_.size();
    // A key is (pinball, pinball): their bodies give the law and its stiffness.
    auto law_of_pins = [&](std::size_t a, std::size_t b) -> const PairLaw& {
      return body_pair_laws_[static_cast<std::size_t>(pb.body[a]) * nbody +
                             static_cast<std::size_t>(pb.body[b])];
    };
    auto k_t_of = [&](std::uint64_t key) {
      return law_of_pins(static_cast<std::size_t>(key >> 32), key & 0xffffffffu).k_t;
    };
    HistoryWalk walk(pin_pin_history_, k_t_of, released_spring_energy_);
    for (const auto& [a, b] : pin_pin_pairs_) {
      const double dx = pb.x[b] - pb.x[a], dy = pb.y[b] - pb.y[a], reach = pb.radius[a] + pb.radius[b];
      if (dx * dx + dy * dy >= reach * reach) continue;
      const DiscPairKinematics kin = disc_pair_kinematics(
          {pb.x[a], pb.y[a]}, {pb.vx[a], pb.vy[a]}, pb.omega[a], pb.radius[a], {pb.x[b], pb.y[b]},
          {pb.vx[b], pb.vy[b]}, pb.omega[b], pb.radius[b]);
      if (kin.overlap <= 0.0) continue;
      const std::uint64_t key = pair_key(a, b);
      const Eigen::Vector2d prev = walk.spring_of(key);
      const PairLaw& pl = law_of_pins(a, b);
      const double k_n = pl.k_n, k_t = pl.k_t;
      // The pinballs' spin is their elements' rigid rotation, not a degree of freedom of its
      // own: the dashpots see the two masses behind them as translating.
      const double m_eff = effective_mass(pinball_mass_[a], pinball_mass_[b]);
      const double f_n = normal_force(k_n, damping_coefficient(pl.zeta_n, m_eff, k_n),
                                      kin.overlap, kin.overlap_rate);
      spring_normal += 0.5 * k_n * kin.overlap * kin.overlap;
      ContactRecord rec;
      rec.i = a;
      rec.j = b;
      rec.both_driven = true;
      rec.normal = kin.normal;
      rec.r1 = pb.radius[a];
      rec.r2 = pb.radius[b];
      rec.damping_normal = f_n - k_n * kin.overlap;
      Eigen::Vector2d force = f_n * kin.normal;   // on pinball b
      Eigen::Vector2d next = Eigen::Vector2d::Zero();
      if (pl.mu > 0.0 || k_t > 0.0) {
        const TangentialResult t =
            tangential_force(prev, kin.normal, kin.tangential_velocity, dt, k_t,
                             damping_coefficient(pl.zeta_t, m_eff, k_t), pl.mu, f_n);
        next = t.spring;
        rec.tangential_force = t.force;
        const double spring_change =
            0.5 * k_t * (t.spring.squaredNorm() - prev.squaredNorm());
        records_friction_ += t.friction_dissipation;
        records_fixed_ -= spring_change + t.friction_dissipation;
        spring_tangential += 0.5 * k_t * t.spring.squaredNorm();
        force += t.force;
      }
      rec.force = force;
      const Eigen::Vector2d arm_a = rec.r1 * kin.normal, arm_b = -rec.r2 * kin.normal;
      rec.surface_velocity = Eigen::Vector2d(pb.vx[b] - pb.omega[b] * arm_b.y(),
                                             pb.vy[b] + pb.omega[b] * arm_b.x()) -
                             Eigen::Vector2d(pb.vx[a] - pb.omega[a] * arm_a.y(),
                                             pb.vy[a] + pb.omega[a] * arm_a.x());
      records_.push_back(rec);
      const PairTorques tq = contact_torques(kin.normal, rec.r1, rec.r2, force);
      pinball_forces_.push_back({a, Eigen::Vector2d(pb.x[a], pb.y[a]) + arm_a, -force, tq.on_1});
      pinball_forces_.push_back({b, Eigen::Vector2d(pb.x[b], pb.y[b]) + arm_b, force, tq.on_2});
      next_pin_pin_history_.push_back({key, next});
    }
    walk.finish();
    std::swap(pin_pin_history_, next_pin_pin_history_);
  }

void DemSystem::find_neighbours(double margin) {
  // Pinballs join the discs in the same grid (indices n.. are pinballs); pairs of two pinballs
  // are kept only when they belong to two bodies (those of one body never touch each other).
  const Discs& d = discs_;
  const Pinballs& pb = pinballs_;
  const std::size_t n = d.size();
  pin_pairs_.clear();
  pin_pin_pairs_.clear();
  if (pb.size() > 0 && (n > 0 || multi_body_)) {
    cx_.assign(d.x.begin(), d.x.end());
    cx_.insert(cx_.end(), pb.x.begin(), pb.x.end());
    cy_.assign(d.y.begin(), d.y.end());
    cy_.insert(cy_.end(), pb.y.begin(), pb.y.end());
    cr_.assign(d.radius.begin(), d.radius.end());
    if (pb.polyline()) {
      // A disc touching a segment is met through the segment's start pinball (pin_reach_).
      cr_.insert(cr_.end(), pin_reach_.begin(), pin_reach_.end());
    } else {
      cr_.insert(cr_.end(), pb.radius.begin(), pb.radius.end());
    }
    grid_.find_pairs(cx_, cy_, cr_, margin, all_pairs_);
    pairs_.clear();
    for (const auto& p : all_pairs_) {
      if (p.j < n) pairs_.push_back(p);
      else if (p.i < n) pin_pairs_.push_back({p.i, p.j - n});
      else if (multi_body_ && pb.body[p.i - n] != pb.body[p.j - n])
        pin_pin_pairs_.push_back({p.i - n, p.j - n});
    }
  } else if (n > 1) {
    grid_.find_pairs(d.x, d.y, d.radius, margin, pairs_);
  } else {
    pairs_.clear();
  }
  index_pairs_by_disc();
}

void DemSystem::index_pairs_by_disc() {
  const std::size_t n = discs_.size();
  if (2 * pairs_.size() >= std::numeric_limits<std::uint32_t>::max())
    throw SolverError("dem: more than 2^31 listed disc pairs");
  disc_pairs_start_.assign(n + 1, 0);
  for (const auto& p : pairs_) {
    ++disc_pairs_start_[p.i + 1];
    ++disc_pairs_start_[p.j + 1];
  }
  for (std::size_t i = 0; i < n; ++i) disc_pairs_start_[i + 1] += disc_pairs_start_[i];
  disc_pairs_.resize(2 * pairs_.size());
  std::vector<std::uint32_t>& at = cursor_scratch_;
  at.assign(disc_pairs_start_.begin(), disc_pairs_start_.end() - 1);
  for (std::size_t q = 0; q < pairs_.size(); ++q) {
    const auto e = static_cast<std::uint32_t>(2 * q);
    disc_pairs_[at[pairs_[q].i]++] = e;
    disc_pairs_[at[pairs_[q].j]++] = e + 1u;
  }
}

void DemSystem::keyed_pair_history(std::vector<History>& out) const {
  out.clear();
  for (std::size_t p = 0; p < pairs_.size(); ++p)
    if (pair_touching_[p] != 0) out.push_back({pair_key(pairs_[p].i, pairs_[p].j), pair_spring_[p]});
}

void DemSystem::place_pair_history() {
  // pairs_ and pair_history_ are both in ascending (i, j) order: a merge (HistoryWalk).
  const std::size_t n_pairs = pairs_.size();
  pair_spring_.assign(n_pairs, Eigen::Vector2d::Zero());
  pair_touching_.assign(n_pairs, 0);
  pair_contacts_ = 0;
  const std::size_t nm = materials_.size();
  auto k_t_of = [&](std::uint64_t key) {
    return pair_laws_[static_cast<std::size_t>(discs_.material[key >> 32]) * nm +
                      static_cast<std::size_t>(discs_.material[key & 0xffffffffu])]
        .k_t;
  };
  HistoryWalk walk(pair_history_, k_t_of, released_spring_energy_);
  for (std::size_t p = 0; p < n_pairs; ++p) {
    if (const Eigen::Vector2d* spring = walk.find(pair_key(pairs_[p].i, pairs_[p].j))) {
      pair_spring_[p] = *spring;
      pair_touching_[p] = 1;
      ++pair_contacts_;
    }
  }
  walk.finish();
  pair_history_.clear();
  history_keyed_ = false;
}

void DemSystem::refresh_neighbours() {
  // Verlet list on top of the NBS grid: the grid finds every pair (and every disc-boundary
  // couple) closer than the skin, and the list serves until some disc has moved by half the
  // skin, since then no pair outside it can touch. Most steps thus skip the grid.
  const Discs& d = discs_;
  const std::size_t n = d.size();
  const Pinballs& pb = pinballs_;
  const std::size_t np = pb.size();
  bool rebuild = neighbours_stale_ || x_ref_.size() != n;
  const int hint = moved_hint_;
  moved_hint_ = -1;
  if (!rebuild) {
    const double limit = 0.25 * skin_ * skin_;
    const long nd = static_cast<long>(n);
    if (hint >= 0) {
      rebuild = hint != 0;   // asked in step()'s drift pass
    } else if (nd > kParallelDiscs) {
      int moved = 0;
#pragma omp parallel for schedule(static) reduction(| : moved)
      for (long k = 0; k < nd; ++k) {
        const std::size_t i = static_cast<std::size_t>(k);
        const double dx = d.x[i] - x_ref_[i], dy = d.y[i] - y_ref_[i];
        moved |= dx * dx + dy * dy > limit ? 1 : 0;
      }
      rebuild = moved != 0;
    } else {
      for (std::size_t i = 0; i < n && !rebuild; ++i) {
        const double dx = d.x[i] - x_ref_[i], dy = d.y[i] - y_ref_[i];
        rebuild = dx * dx + dy * dy > limit;
      }
    }
    for (std::size_t k = 0; k < np && !rebuild; ++k) {
      const double dx = pb.x[k] - px_ref_[k], dy = pb.y[k] - py_ref_[k];
      rebuild = dx * dx + dy * dy > limit;
    }
    for (std::size_t l = 0; l < edges_.size() && !rebuild; ++l)
      for (std::size_t v = 0; v < edges_.lines[l].points.size() && !rebuild; ++v)
        rebuild = (edges_.lines[l].points[v] - edge_ref_[l][v]).squaredNorm() > limit;
  }
  if (!rebuild) {
    if (history_keyed_) place_pair_history();   // springs by key on a list still valid
    return;
  }
  // The disc-disc springs follow their pairs into the new list (by key; a dropped pair's
  // spring energy is released).
  if (!history_keyed_) keyed_pair_history(pair_history_);
  find_neighbours(skin_);
  place_pair_history();
  px_ref_ = pb.x;
  py_ref_ = pb.y;
  // Disc-polyline couples within the skin, rigid boundaries and driven edges alike, in (disc,
  // line) order. Above kParallelDiscs discs on threads: the discs in chunks of kChunk, each
  // chunk's couples in a list of its own, the lists joined in chunk order (the same list on any
  // number of threads).
  auto candidates = [&](const std::vector<RigidPolyline>& lines,
                        std::vector<std::pair<std::size_t, std::size_t>>& out) {
    out.clear();
    if (lines.empty()) return;
    auto scan = [&](std::size_t first, std::size_t last, std::vector<BoundaryContact>& scratch,
                    std::vector<std::pair<std::size_t, std::size_t>>& to) {
      for (std::size_t i = first; i < last; ++i)
        for (std::size_t l = 0; l < lines.size(); ++l) {
          scratch.clear();
          polyline_contacts(lines[l], {d.x[i], d.y[i]}, d.radius[i] + skin_, scratch);
          if (!scratch.empty()) to.emplace_back(i, l);
        }
    };
    const std::size_t n_chunks = (n + kChunk - 1) / kChunk;
    if (static_cast<long>(n) <= kParallelDiscs || thread_count() <= 1) {
      scan(0, n, boundary_contacts_, out);
      return;
    }
    if (candidate_chunks_.size() < n_chunks) candidate_chunks_.resize(n_chunks);
    const long chunks = static_cast<long>(n_chunks);
#pragma omp parallel for schedule(static)
    for (long c = 0; c < chunks; ++c) {
      const auto k = static_cast<std::size_t>(c);
      std::vector<BoundaryContact> scratch;
      candidate_chunks_[k].clear();
      scan(k * kChunk, std::min((k + 1) * kChunk, n), scratch, candidate_chunks_[k]);
    }
    for (std::size_t k = 0; k < n_chunks; ++k)
      out.insert(out.end(), candidate_chunks_[k].begin(), candidate_chunks_[k].end());
  };
  candidates(lines_, boundary_candidates_);
  candidates(edges_.lines, edge_candidates_);
  edge_ref_.resize(edges_.size());
  for (std::size_t l = 0; l < edges_.size(); ++l) edge_ref_[l] = edges_.lines[l].points;
  x_ref_.assign(d.x.begin(), d.x.end());
  y_ref_.assign(d.y.begin(), d.y.end());
  neighbours_stale_ = false;
  ++neighbour_rebuilds_;
}

void DemSystem::remove_escaped() {
  Discs& d = discs_;
  const auto& box = parameters_.domain;
  std::vector<std::size_t> gone;
  for (std::size_t i = 0; i < d.size(); ++i)
    if (outside_domain(box, d.x[i], d.y[i])) gone.push_back(i);
  if (gone.empty()) return;
  neighbours_stale_ = true;   // indices change
  // The disc-disc springs by key, renamed below and placed in the list at its rebuild.
  if (!history_keyed_) {
    keyed_pair_history(pair_history_);
    history_keyed_ = true;
  }
  const Eigen::Vector2d g = parameters_.gravity.value_or(Eigen::Vector2d::Zero());
  // Remove from the highest index down, moving the last disc into the hole; rename its
  // history entries and drop those of the removed disc.
  for (auto it = gone.rbegin(); it != gone.rend(); ++it) {
    const std::size_t i = *it, last = d.size() - 1;
    // The disc leaves between two ledger updates: take out exactly the energy the ledger held
    // for it at the end of the previous step (x_n, v_n, from the half-step state and its force).
    const double half = 0.5 * parameters_.dt;
    const double vx = d.vx[i] - half * d.fx[i] / d.mass[i];
    const double vy = d.vy[i] - half * d.fy[i] / d.mass[i];
    const double w = d.omega[i] - half * d.torque[i] / d.inertia[i];
    const double x = d.x[i] - parameters_.dt * d.vx[i], y = d.y[i] - parameters_.dt * d.vy[i];
    energy_.removed += 0.5 * d.mass[i] * (vx * vx + vy * vy) + 0.5 * d.inertia[i] * w * w -
                       d.mass[i] * (g.x() * x + g.y() * y);
    auto rename_pairs = [&](std::vector<History>& h, bool one_disc) {
      std::vector<History> kept;
      for (const auto& e : h) {
        std::size_t a = static_cast<std::size_t>(e.key >> 32);
        std::size_t b = static_cast<std::size_t>(e.key & 0xffffffffu);
        if (a == i || (!one_disc && b == i)) continue;
        if (a == last) a = i;
        if (!one_disc && b == last) b = i;
        if (!one_disc && a > b) std::swap(a, b);
        kept.push_back({one_disc ? ((static_cast<std::uint64_t>(a) << 32) | b) : pair_key(a, b),
                        e.spring});
      }
      std::sort(kept.begin(), kept.end(), [](auto& x, auto& y) { return x.key < y.key; });
      h = std::move(kept);
    };
    rename_pairs(pair_history_, false);
    rename_pairs(boundary_history_, true);
    rename_pairs(pin_history_, true);
    rename_pairs(edge_history_, true);
    auto move_last = [&](auto& v) {
      v[i] = v[last];
      v.pop_back();
    };
    move_last(d.x); move_last(d.y); move_last(d.vx); move_last(d.vy); move_last(d.theta);
    move_last(d.omega); move_last(d.fx); move_last(d.fy); move_last(d.torque);
    move_last(d.radius); move_last(d.mass); move_last(d.inertia); move_last(d.material);
    move_last(ids_);
    if (!asleep_.empty()) {
      move_last(asleep_);
      move_last(still_);
    }
    ++removed_count_;
  }
}

void DemSystem::step() { timed_into(time_phases_, {&step_s_}, [&] { step_parts(); }); }

void DemSystem::begin_step() { timed_into(time_phases_, {&step_s_}, [&] { step_begin_parts(); }); }

void DemSystem::end_step() {
  timed_into(time_phases_, {&step_s_}, [&] { step_end_parts(); });
  pin_excluded_.clear();
}

void DemSystem::exclude_pinball_contact(std::uint64_t key) { pin_excluded_.push_back(key); }

bool DemSystem::same_pinball_contact(std::uint64_t a, std::uint64_t b) const {
  if (a == b) return true;
  if (!pinballs_.polyline() || (a >> 32) != (b >> 32)) return false;
  const int sa = static_cast<int>(a & 0xffffffffu), sb = static_cast<int>(b & 0xffffffffu);
  return pin_previous_segment(sa) == sb || pin_previous_segment(sb) == sa;
}

const std::vector<DemSystem::PinballTrial>& DemSystem::trial_pinball_forces() {
  timed_into(time_phases_, {&forces_s_, &step_s_}, [&] { compute_forces(true); });
  return pin_trial_;
}

void DemSystem::step_parts() {
  step_begin_parts();
  step_end_parts();
}

void DemSystem::step_begin_parts() {
  Discs& d = discs_;
  const double dt = parameters_.dt, half = 0.5 * dt;
  const long nd = static_cast<long>(d.size());
  // Sleeping discs are frozen: neither kicked nor drifted (their loops are separate, so that
  // the loops without the rule stay as they are).
  const bool sleep_on = !asleep_.empty();
  auto first_half = [&](long k) {
    const std::size_t i = static_cast<std::size_t>(k);
    d.vx[i] += half * d.fx[i] / d.mass[i];
    d.vy[i] += half * d.fy[i] / d.mass[i];
    d.omega[i] += half * d.torque[i] / d.inertia[i];
    d.x[i] += dt * d.vx[i];
    d.y[i] += dt * d.vy[i];
    d.theta[i] += dt * d.omega[i];
  };
  // The drift and, in the same pass over the discs, the two questions asked of the new
  // positions: did a disc leave the domain (remove_escaped), and did one move by more than half
  // the skin since the list was built (refresh_neighbours). One parallel region, one pass.
  const auto& box = parameters_.domain;
  const double limit = 0.25 * skin_ * skin_;
  const bool check_moved = !neighbours_stale_ && x_ref_.size() == d.size();
  auto drift = [&](long k, int& escaped, int& moved) __attribute__((always_inline)) {
    const std::size_t i = static_cast<std::size_t>(k);
    if (!sleep_on || asleep_[i] == 0) first_half(k);
    escaped |= outside_domain(box, d.x[i], d.y[i]) ? 1 : 0;
    if (check_moved) {
      const double dx = d.x[i] - x_ref_[i], dy = d.y[i] - y_ref_[i];
      moved |= dx * dx + dy * dy > limit ? 1 : 0;
    }
  };
  int escaped = 0, moved = 0;
  if (nd > kParallelDiscs) {
#pragma omp parallel for schedule(static) reduction(| : escaped, moved)
    for (long k = 0; k < nd; ++k) drift(k, escaped, moved);
  } else {
    for (long k = 0; k < nd; ++k) drift(k, escaped, moved);
  }
  if (escaped != 0) remove_escaped();
  moved_hint_ = check_moved && escaped == 0 ? moved : -1;
}

void DemSystem::step_end_parts() {
  Discs& d = discs_;
  const double dt = parameters_.dt, half = 0.5 * dt;
  const bool sleep_on = !asleep_.empty();
  auto second_half = [&](long k) {
    const std::size_t i = static_cast<std::size_t>(k);
    d.vx[i] += half * d.fx[i] / d.mass[i];
    d.vy[i] += half * d.fy[i] / d.mass[i];
    d.omega[i] += half * d.torque[i] / d.inertia[i];
  };
  if (time_phases_) {
    const auto t0 = std::chrono::steady_clock::now();
    compute_forces();
    forces_s_ += seconds_since(t0);
  } else {
    compute_forces();
  }
  const long nk = static_cast<long>(d.size());
  if (!sleep_on) {
    // Without the sleep rule nothing changes the velocities and positions after the second
    // kick, so the kick and the kinetic and potential sums share one pass over the discs.
    const std::pair<double, double> sums =
        kick_and_sum([&](std::size_t i) { second_half(static_cast<long>(i)); });
    account_dissipation();
    time_ += dt;
    ++steps_;
    update_energy_after_step(&sums);
    return;
  }
  for_range(nk, nk > kParallelDiscs, [&](long k) {
    if (asleep_[static_cast<std::size_t>(k)] == 0) second_half(k);
  });
  account_dissipation();
  update_sleep();
  time_ += dt;
  ++steps_;
  update_energy_after_step();
}

void DemSystem::set_sleep(const SleepParameters& sleep) {
  if (sleep.enabled &&
      !(sleep.speed > 0.0 && sleep.time > 0.0 && sleep.wake_speed >= sleep.speed &&
        std::isfinite(sleep.speed) && std::isfinite(sleep.time) && std::isfinite(sleep.wake_speed)))
    throw InputError("dem: the sleep thresholds must be positive and wake_speed >= speed");
  // Whatever sleeps wakes first, from rest with its full force (as update_sleep wakes a disc).
  waking_.clear();
  for (std::size_t i = 0; i < asleep_.size(); ++i)
    if (asleep_[i] != 0) {
      asleep_[i] = 2;
      waking_.push_back(i);
    }
  wake_marked();
  parameters_.sleep = sleep;
  if (sleep.enabled) {
    asleep_.assign(discs_.size(), 0);
    still_.assign(discs_.size(), 0.0);
  } else {
    asleep_.clear();
    still_.clear();
  }
}

std::size_t DemSystem::sleeping_count() const {
  return static_cast<std::size_t>(std::count_if(asleep_.begin(), asleep_.end(),
                                                [](std::uint8_t a) { return a != 0; }));
}

void DemSystem::wake_marked() {
  // A waking disc starts from rest where it was, with the force of the state it is in: the
  // force evaluation skipped its contacts with other sleepers (waking ones included), so they
  // are added now (at rest the dashpots carry nothing: spring forces, Coulomb-capped). Its next
  // step is then the velocity-Verlet step from rest, with no impulse the frozen state did not
  // hold. Only the waking disc takes them (each waking disc adds its own).
  Discs& d = discs_;
  const double dt = parameters_.dt;
  const std::size_t nm = materials_.size();
  std::sort(waking_.begin(), waking_.end());
  for (std::size_t i : waking_) {
    for (std::uint32_t q = disc_pairs_start_[i]; q < disc_pairs_start_[i + 1]; ++q) {
      const std::uint32_t e = disc_pairs_[q];
      const DiscPair& p = pairs_[e >> 1];
      const std::size_t a = p.i, b = p.j;
      if (asleep_[a] == 0 || asleep_[b] == 0) continue;   // evaluated by compute_forces
      const DiscPairKinematics kin = disc_pair_kinematics(
          {d.x[a], d.y[a]}, {0.0, 0.0}, 0.0, d.radius[a], {d.x[b], d.y[b]}, {0.0, 0.0}, 0.0,
          d.radius[b]);
      if (kin.overlap <= 0.0) continue;
      const Eigen::Vector2d prev = pair_spring_[e >> 1];   // zero when not in contact
      const PairLaw& pl = pair_laws_[static_cast<std::size_t>(d.material[a]) * nm +
                                     static_cast<std::size_t>(d.material[b])];
      const double k_n = pl.k_n, k_t = pl.k_t;
      const double f_n = k_n * kin.overlap;
      Eigen::Vector2d force = f_n * kin.normal;   // on b
      if (pl.mu > 0.0 || k_t > 0.0) {
        const double m_t = tangential_effective_mass(d.mass[a], d.mass[b], d.radius[a],
                                                     d.radius[b], d.inertia[a], d.inertia[b]);
        force += tangential_force(prev, kin.normal, Eigen::Vector2d::Zero(), dt, k_t,
                                  damping_coefficient(pl.zeta_t, m_t, k_t), pl.mu, f_n)
                     .force;
      }
      const PairTorques tq = contact_torques(kin.normal, d.radius[a], d.radius[b], force);
      if (e & 1u) {
        d.fx[i] += force.x();
        d.fy[i] += force.y();
        d.torque[i] += tq.on_2;
      } else {
        d.fx[i] -= force.x();
        d.fy[i] -= force.y();
        d.torque[i] += tq.on_1;
      }
    }
  }
  for (std::size_t i : waking_) {
    asleep_[i] = 0;
    still_[i] = 0.0;
  }
}

void DemSystem::update_sleep() {
  // Runs after the second kick, on one thread, in disc order (the same bits on any thread
  // count). 1. Wake: every listed neighbour of a fast mover (an awake disc, a pinball, a driven
  // edge's vertex faster than v_w) wakes if asleep, and is not still if awake.
  Discs& d = discs_;
  const SleepParameters& sp = parameters_.sleep;
  const double dt = parameters_.dt;
  const double vw2 = sp.wake_speed * sp.wake_speed, vs2 = sp.speed * sp.speed;
  const std::size_t n = d.size();
  auto fast = [&](double vx, double vy, double w, double r, double limit2) {
    const double rim = w * r;
    return vx * vx + vy * vy >= limit2 || rim * rim >= limit2;
  };
  waking_.clear();
  auto disturb = [&](std::size_t o) {
    if (asleep_[o] == 1) {
      asleep_[o] = 2;
      waking_.push_back(o);
    } else if (asleep_[o] == 0) {
      still_[o] = 0.0;
    }
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (asleep_[i] != 0 || !fast(d.vx[i], d.vy[i], d.omega[i], d.radius[i], vw2)) continue;
    for (std::uint32_t q = disc_pairs_start_[i]; q < disc_pairs_start_[i + 1]; ++q) {
      const DiscPair& p = pairs_[disc_pairs_[q] >> 1];
      disturb(p.i == i ? p.j : p.i);
    }
  }
  const Pinballs& pb = pinballs_;
  for (const auto& [i, k] : pin_pairs_)
    if (fast(pb.vx[k], pb.vy[k], pb.omega[k], pb.radius[k], vw2)) disturb(i);
  for (const auto& [i, l] : edge_candidates_) {
    bool moving = false;
    for (const Eigen::Vector2d& v : edges_.velocity[l]) moving |= v.squaredNorm() >= vw2;
    if (moving) disturb(i);
  }
  wake_marked();
  // 3. Fall asleep: still for T_s. Still: the speed and the rim speed below v_s and, under
  // gravity, the net force below half the weight and the net torque's rim acceleration
  // |M| r / I below g/2 (a disc at the top of its flight is slow but not at rest). The kinetic
  // energy left is booked as `slept`.
  const double a2 = parameters_.gravity ? 0.25 * parameters_.gravity->squaredNorm() : kInf;
  for (std::size_t i = 0; i < n; ++i) {
    if (asleep_[i] != 0) continue;
    if (fast(d.vx[i], d.vy[i], d.omega[i], d.radius[i], vs2) ||
        fast(d.fx[i] / d.mass[i], d.fy[i] / d.mass[i], d.torque[i] / d.inertia[i], d.radius[i],
             a2)) {
      still_[i] = 0.0;
      continue;
    }
    still_[i] += dt;
    if (still_[i] < sp.time) continue;
    energy_.slept += 0.5 * d.mass[i] * (d.vx[i] * d.vx[i] + d.vy[i] * d.vy[i]) +
                     0.5 * d.inertia[i] * d.omega[i] * d.omega[i];
    d.vx[i] = d.vy[i] = d.omega[i] = 0.0;
    asleep_[i] = 1;
  }
}

void DemSystem::account_dissipation() {
  // Velocity Verlet applies the force evaluated at x_{n+1} over [t_{n+1/2}, t_{n+3/2}], whose
  // displacement is dt v_{n+1} to second order: so the power of each non-conservative force is
  // taken with the full-step velocities. (With the half-step velocity the ledger would close
  // only to first order in dt.)
  const Discs& d = discs_;
  const double dt = parameters_.dt;
  auto contact_velocity = [&](std::size_t k, const Eigen::Vector2d& arm) {
    return Eigen::Vector2d(d.vx[k] - d.omega[k] * arm.y(), d.vy[k] + d.omega[k] * arm.x());
  };
  // The records in groups: one per chunk of listed pairs (in pair_records_, or in the chunks
  // when they ran on threads), then the boundary, edge and pinball contacts (records_). Each group
  // is summed in order and the groups joined in order.
  const std::size_t n_pair_groups = records_threaded_ ? (pairs_.size() + kChunk - 1) / kChunk
                                                      : record_groups_.size();
  auto pair_group = [&](std::size_t g) -> std::pair<const PairRecord*, std::size_t> {
    if (records_threaded_) return {chunks_[g].records.data(), chunks_[g].records.size()};
    return {pair_records_.data() + record_groups_[g].first,
            record_groups_[g].second - record_groups_[g].first};
  };
  ledger_chunks_.assign(n_pair_groups + 1, LedgerSums{});
  const long groups = static_cast<long>(n_pair_groups + 1);
  for_range(groups, records_threaded_, [&](long c) {
    LedgerSums& e = ledger_chunks_[static_cast<std::size_t>(c)];
    if (static_cast<std::size_t>(c) < n_pair_groups) {
      // Disc-disc: disc 2 is j, the arms are the radii.
      const auto [first, count] = pair_group(static_cast<std::size_t>(c));
      for (std::size_t r = 0; r < count; ++r) {
        const PairRecord& rec = first[r];
        const Eigen::Vector2d normal(rec.nx, rec.ny);
        Eigen::Vector2d v_rel = contact_velocity(rec.j, -d.radius[rec.j] * normal);
        double omega_rel = d.omega[rec.j];
        v_rel -= contact_velocity(rec.i, d.radius[rec.i] * normal);
        omega_rel -= d.omega[rec.i];
        const double overlap_rate = -v_rel.dot(normal);
        e.damping_normal += rec.damping_normal * overlap_rate * dt;
        e.damping_tangential -= Eigen::Vector2d(rec.tx, rec.ty).dot(v_rel) * dt;
        e.rolling -= rec.rolling_torque * omega_rel * dt;
      }
      // What the chunk summed as it ran: sliding, and the change of the tangential springs.
      const PairChunk& chunk = chunks_[static_cast<std::size_t>(c)];
      e.friction += chunk.friction;
      e.damping_tangential += chunk.tangential_fixed;
      return;
    }
    for (const ContactRecord& rec : records_) {
      if (rec.both_driven) {
        // Pinball-pinball: the contact's points move with their bodies; the work the pair of
        // forces does on the two bodies leaves the DEM for the FE.
        const Eigen::Vector2d& v_rel = rec.surface_velocity;
        e.transferred += rec.force.dot(v_rel) * dt;
        e.damping_normal += rec.damping_normal * -v_rel.dot(rec.normal) * dt;
        e.damping_tangential -= rec.tangential_force.dot(v_rel) * dt;
        continue;
      }
      const bool surface = rec.j == kNoDisc;
      const std::size_t disc2 = surface ? rec.i : rec.j;
      Eigen::Vector2d v_rel = contact_velocity(disc2, -rec.r2 * rec.normal);
      double omega_rel = d.omega[disc2];
      if (!surface) {
        v_rel -= contact_velocity(rec.i, rec.r1 * rec.normal);
        omega_rel -= d.omega[rec.i];
      } else if (rec.driven) {
        // The body's contact point (pinball or edge) moves with the FE body; the work of the
        // contact force on it leaves the DEM for the FE.
        v_rel -= rec.surface_velocity;
        omega_rel -= rec.surface_omega;
        e.transferred -= rec.force.dot(rec.surface_velocity) * dt +
                         rec.rolling_torque * rec.surface_omega * dt;
      }
      const double overlap_rate = -v_rel.dot(rec.normal);
      e.damping_normal += rec.damping_normal * overlap_rate * dt;
      e.damping_tangential -= rec.tangential_force.dot(v_rel) * dt;
      e.rolling -= rec.rolling_torque * omega_rel * dt;
    }
    // What the evaluation summed as it went: sliding, and the change of the tangential springs.
    e.friction += records_friction_;
    e.damping_tangential += records_fixed_;
  });
  double damping_normal = 0.0;
  for (const LedgerSums& e : ledger_chunks_) {
    energy_.transferred += e.transferred;
    damping_normal += e.damping_normal;
    energy_.friction += e.friction;
    energy_.damping_tangential += e.damping_tangential;
    energy_.rolling += e.rolling;
  }
  // The normal dashpot by the trapezoid rule in its power: the force of this evaluation acts
  // over the half kick that ends the step and the half kick that starts the next, so the
  // kinetic energy at the end of the step holds only the first half of its work. Booked whole
  // now, its jump at a contact's first touch (c v) showed in the ledger as a spike of
  // c dt / m = 2 zeta omega dt of the energy in motion (16 % at the default step) until the
  // next step; booked by halves the ledger follows the kinetic energy through the contact.
  energy_.damping_normal += 0.5 * (damping_normal_last_ + damping_normal);
  damping_normal_last_ = damping_normal;
  energy_.friction += released_spring_energy_;
  released_spring_energy_ = 0.0;
  if (parameters_.air_drag > 0.0) {
    const double c = parameters_.air_drag;
    energy_.drag += chunked_sum(d.size(), [&](std::size_t i) {
      return c * d.mass[i] * (d.vx[i] * d.vx[i] + d.vy[i] * d.vy[i]) * dt;
    });
  }
}

std::pair<double, double> DemSystem::energy_terms(std::size_t i, const Eigen::Vector2d& g) const {
  const Discs& d = discs_;
  return {0.5 * d.mass[i] * (d.vx[i] * d.vx[i] + d.vy[i] * d.vy[i]) +
              0.5 * d.inertia[i] * d.omega[i] * d.omega[i],
          -d.mass[i] * (g.x() * d.x[i] + g.y() * d.y[i])};
}

template <class Kick>
std::pair<double, double> DemSystem::kick_and_sum(Kick&& kick) {
  const Eigen::Vector2d g = parameters_.gravity.value_or(Eigen::Vector2d::Zero());
  return chunked_sum_2(discs_.size(), [&](std::size_t i) {
    kick(i);
    return energy_terms(i, g);
  });
}

void DemSystem::update_energy_after_step(const std::pair<double, double>* sums) {
  const Eigen::Vector2d g = parameters_.gravity.value_or(Eigen::Vector2d::Zero());
  const auto [kinetic, potential] =
      sums ? *sums
           : chunked_sum_2(discs_.size(), [&](std::size_t i) { return energy_terms(i, g); });
  if (steps_ == 0) initial_potential_ = potential;
  energy_.kinetic = kinetic;
  energy_.potential = potential - initial_potential_;
  energy_scale_ = std::max(energy_scale_, kinetic + energy_.spring_normal +
                                              energy_.spring_tangential + energy_.dissipated());
}

double DemSystem::relative_balance_error() const {
  // removed holds the absolute potential of what left; put it on the same footing as potential.
  const double total = energy_.total();
  return std::abs(total - initial_energy_) / std::max(energy_scale_, 1e-300);
}

double DemSystem::max_speed() const {
  // The fastest by its squared speed (no root per disc: this runs every step), then its hypot.
  double v2 = -1.0;
  std::size_t fastest = 0;
  for (std::size_t i = 0; i < discs_.size(); ++i) {
    const double s2 = discs_.vx[i] * discs_.vx[i] + discs_.vy[i] * discs_.vy[i];
    if (s2 > v2) {
      v2 = s2;
      fastest = i;
    }
  }
  return v2 < 0.0 ? 0.0 : std::hypot(discs_.vx[fastest], discs_.vy[fastest]);
}

std::vector<std::string> DemSystem::effects() const {
  std::vector<std::string> e;
  if (discs_.size() > 1) e.push_back("dem_contacts");
  if (!lines_.empty()) e.push_back("rigid_boundaries");
  if (pinballs_.size() > 0) e.push_back("fe_coupling_pinballs");
  if (multi_body_) e.push_back("fe_body_contacts");
  if (edges_.size() > 0) e.push_back("fe_coupling_edges");
  if (parameters_.gravity) e.push_back("gravity");
  const bool contacts =
      discs_.size() > 1 || !lines_.empty() || pinballs_.size() > 0 || edges_.size() > 0;
  if (contacts && friction_on_) e.push_back("friction");
  if (contacts && rolling_on_) e.push_back("rolling_resistance");
  if (parameters_.air_drag > 0.0) e.push_back("air_drag");
  if (parameters_.sleep.enabled) e.push_back("sleeping");
  return e;
}

}  // namespace iw
