// pack_discs: a seeded gravity-deposit packing of discs into a polygon.
//
// Each disc (drawn from the radius distribution in turn) goes to the lowest position where it
// touches two "objects" (placed discs, polygon edges, reflex corners) without overlapping
// anything. Candidate places are kept as "sites", each with an upper bound rho on the radius it
// can still take, in radius bins; each bin is a min-heap on the height of the site. A disc of
// radius R takes the lowest site among the bins that can hold R, so the query is local and the
// whole packing is near-linear in the number of discs.
//
// Where CGAL earns its place:
//  - the Apollonius graph (the dual of the additively weighted Voronoi diagram) of the placed
//    discs gives the gaps between discs exactly: each finite face is a circle tangent to three
//    discs and empty of all others, so its radius is the largest disc that fits there, and the
//    positions tangent to two of its discs are the candidates. After each insertion the new
//    gaps are precisely the faces around the new vertex, so no global search is ever needed.
//    Infinite faces give the hull pairs where the packing is still open.
//  - exact predicates (Epick) decide whether the polygon is simple.
// Everything the graph does not know (the polygon boundary) is checked here: every candidate is
// re-validated against the edges and, through a uniform grid, against nearby discs.
//
// Clearances: every disc is inflated by gap/2 + delta and the polygon edges by gap/2, so that
// "no overlap of inflated discs" means "clearance >= gap" with a margin delta that swallows
// round-off (delta = 1e-9 r_max); the tests then check the clearances with no tolerance.

#include "meshing/packing.h"

#include "core/error.h"

#include <CGAL/Apollonius_graph_2.h>
#include <CGAL/Apollonius_graph_filtered_traits_2.h>
#include <CGAL/Apollonius_graph_vertex_base_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Triangulation_data_structure_2.h>
#include <CGAL/Triangulation_face_base_2.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>
#include <queue>
#include <random>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

namespace iw {
namespace {

using Vec = Eigen::Vector2d;

// The Apollonius graph: double coordinates, filtered predicates with an exact fallback (the
// discs touch each other exactly, so the predicates meet degenerate cases all the time).
using AgKernel = CGAL::Simple_cartesian<double>;
using AgTraits = CGAL::Apollonius_graph_filtered_traits_2<AgKernel>;
using AgVertexBase = CGAL::Apollonius_graph_vertex_base_2<AgTraits, false>;  // no hidden sites
using AgTds =
    CGAL::Triangulation_data_structure_2<AgVertexBase, CGAL::Triangulation_face_base_2<AgTraits>>;
using Apollonius = CGAL::Apollonius_graph_2<AgTraits, AgTds>;

using Epick = CGAL::Exact_predicates_inexact_constructions_kernel;

constexpr double kPi = std::numbers::pi;
constexpr int kMaxDiscs = 5'000'000;   // beyond this the caller has a unit mistake
constexpr int kBins = 32;              // radius bins of the site queues
constexpr int kBisections = 8;         // resolution of a site's radius bound: 1/256 of the range
constexpr int kMaxMisses = 2000;       // target mode: consecutive discs that found no place

std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

[[noreturn]] void fail(const std::string& message) { throw InputError("packing: " + message); }

double cross(const Vec& a, const Vec& b) { return a.x() * b.y() - a.y() * b.x(); }

// ---------------------------------------------------------------------------------------------
// Polygon

struct Polygon {
  std::vector<Vec> v;       // counter-clockwise
  std::vector<Vec> dir;     // unit direction of edge i (v[i] -> v[i+1])
  std::vector<Vec> normal;  // inward unit normal of edge i
  std::vector<double> len;  // edge lengths
  std::vector<int> reflex;  // vertices with an interior angle above 180 degrees
  double area = 0;
  Vec lo, hi;               // bounding box
  int size() const { return static_cast<int>(v.size()); }
};

Polygon make_polygon(const std::vector<Vec>& input) {
  const int n = static_cast<int>(input.size());
  if (n < 3) fail("polygon needs at least 3 vertices (got " + std::to_string(n) + ")");
  for (int i = 0; i < n; ++i) {
    if (!input[i].allFinite()) fail("polygon vertex " + std::to_string(i) + " is not finite");
  }
  Polygon p;
  p.v = input;
  p.lo = p.hi = input[0];
  for (const Vec& x : input) {
    p.lo = p.lo.cwiseMin(x);
    p.hi = p.hi.cwiseMax(x);
  }
  const double diag = (p.hi - p.lo).norm();
  for (int i = 0; i < n; ++i) {
    if ((input[(i + 1) % n] - input[i]).norm() <= 1e-12 * diag) {
      fail("polygon vertices " + std::to_string(i) + " and " + std::to_string((i + 1) % n) +
           " coincide");
    }
  }
  // Shoelace about the first vertex, which keeps the cancellation small far from the origin.
  double twice = 0;
  for (int i = 1; i + 1 < n; ++i) twice += cross(input[i] - input[0], input[i + 1] - input[0]);
  if (std::abs(twice) <= 1e-12 * diag * diag) fail("polygon has zero area");

  // Simple polygon: non-adjacent edges share no point, adjacent edges do not fold back onto
  // each other. Exact predicates, because a near-miss decided by round-off would let a bow-tie
  // through.
  std::vector<Epick::Point_2> q;
  q.reserve(n);
  for (const Vec& x : input) q.emplace_back(x.x(), x.y());
  for (int i = 0; i < n; ++i) {
    const int i1 = (i + 1) % n;
    const int i2 = (i + 2) % n;
    if (CGAL::orientation(q[i], q[i1], q[i2]) == CGAL::COLLINEAR &&
        (q[i1] - q[i]) * (q[i2] - q[i1]) < 0) {
      fail("polygon folds back on itself at vertex " + std::to_string(i1));
    }
    for (int j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // adjacent through the closing edge
      const Epick::Segment_2 a(q[i], q[i1]);
      const Epick::Segment_2 b(q[j], q[(j + 1) % n]);
      if (CGAL::do_intersect(a, b)) {
        fail("polygon is self-intersecting: edge " + std::to_string(i) + " (vertices " +
             std::to_string(i) + "-" + std::to_string(i1) + ") meets edge " + std::to_string(j) +
             " (vertices " + std::to_string(j) + "-" + std::to_string((j + 1) % n) + ")");
      }
    }
  }
  if (twice < 0) std::reverse(p.v.begin(), p.v.end());
  p.area = std::abs(twice) / 2;
  for (int i = 0; i < n; ++i) {
    const Vec e = p.v[(i + 1) % n] - p.v[i];
    p.len.push_back(e.norm());
    p.dir.push_back(e / e.norm());
    p.normal.emplace_back(-p.dir.back().y(), p.dir.back().x());  // left of a ccw edge = inside
  }
  for (int i = 0; i < n; ++i) {
    if (cross(p.dir[(i + n - 1) % n], p.dir[i]) < 0) p.reflex.push_back(i);
  }
  return p;
}

// ---------------------------------------------------------------------------------------------
// Radius distribution

class RadiusSampler {
 public:
  explicit RadiusSampler(const RadiusDistribution& d) {
    const bool has_table = !d.table_radius.empty() || !d.table_passing.empty();
    const bool has_uniform = d.r_min != 0 || d.r_max != 0;
    if (has_table && has_uniform) fail("give either r_min/r_max or a grading table, not both");
    if (!has_table && !has_uniform) {
      fail("no radius distribution: give r_min and r_max, or table_radius and table_passing");
    }
    if (has_uniform) {
      if (!std::isfinite(d.r_min) || !std::isfinite(d.r_max) || d.r_min <= 0 || d.r_max <= 0) {
        fail("radii must be > 0 (got r_min " + num(d.r_min) + ", r_max " + num(d.r_max) + " m)");
      }
      if (d.r_min > d.r_max) {
        fail("r_min must be <= r_max (got " + num(d.r_min) + " > " + num(d.r_max) + " m)");
      }
      lo_ = d.r_min;
      hi_ = d.r_max;
      return;
    }
    table_ = true;
    r_ = d.table_radius;
    p_ = d.table_passing;
    if (r_.size() != p_.size()) {
      fail("grading table: table_radius and table_passing differ in length (" +
           std::to_string(r_.size()) + " and " + std::to_string(p_.size()) + ")");
    }
    if (r_.size() < 2) fail("grading table needs at least 2 points");
    for (size_t k = 0; k < r_.size(); ++k) {
      if (!std::isfinite(r_[k]) || r_[k] <= 0) {
        fail("grading table: radius " + num(r_[k]) + " m at point " + std::to_string(k) +
             " must be > 0");
      }
      if (!std::isfinite(p_[k]) || p_[k] < 0 || p_[k] > 1) {
        fail("grading table: passing " + num(p_[k]) + " at point " + std::to_string(k) +
             " must be in [0, 1]");
      }
      if (k > 0 && r_[k] <= r_[k - 1]) fail("grading table: radii must be strictly ascending");
      if (k > 0 && p_[k] < p_[k - 1]) fail("grading table: passing must be ascending");
    }
    if (std::abs(p_.back() - 1) > 1e-9) {
      fail("grading table: passing must end at 1 (got " + num(p_.back()) + ")");
    }
    p_.back() = 1;
    lo_ = r_.front();
    // The largest radius that can be drawn: the end of the last segment that holds any discs.
    hi_ = r_.front();
    for (size_t k = 1; k < r_.size(); ++k) {
      if (p_[k] > p_[k - 1]) hi_ = r_[k];
    }
  }

  double min() const { return lo_; }
  double max() const { return hi_; }

  // One radius. The uniform variate is built from the raw 64-bit draw rather than
  // std::uniform_real_distribution, whose algorithm differs between standard libraries: the
  // same seed gives the same packing everywhere.
  double draw(std::mt19937_64& rng) const {
    const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;  // [0, 1)
    if (!table_) return lo_ + (hi_ - lo_) * u;
    if (u < p_.front()) return r_.front();
    const size_t k = static_cast<size_t>(std::upper_bound(p_.begin(), p_.end(), u) - p_.begin());
    // p_[k-1] <= u < p_[k], so the segment k-1..k has p_[k] > p_[k-1].
    return r_[k - 1] + (r_[k] - r_[k - 1]) * (u - p_[k - 1]) / (p_[k] - p_[k - 1]);
  }

  // Expected disc area pi E[r^2]: sizes the grid and bounds the work in target mode.
  double mean_area() const {
    auto segment = [](double a, double b) { return (a * a + a * b + b * b) / 3; };
    if (!table_) return kPi * segment(lo_, hi_);
    double m = p_.front() * r_.front() * r_.front();
    for (size_t k = 1; k < r_.size(); ++k) m += (p_[k] - p_[k - 1]) * segment(r_[k - 1], r_[k]);
    return kPi * m;
  }

 private:
  bool table_ = false;
  double lo_ = 0, hi_ = 0;
  std::vector<double> r_, p_;
};

// ---------------------------------------------------------------------------------------------
// Tangent positions

// Points at distance d1 from c1 and d2 from c2 (0, 1 or 2 of them).
int circle_circle(const Vec& c1, double d1, const Vec& c2, double d2, Vec* out) {
  const Vec e = c2 - c1;
  const double dist = e.norm();
  if (dist == 0 || dist > d1 + d2 || dist < std::abs(d1 - d2)) return 0;
  const double a = (d1 * d1 - d2 * d2 + dist * dist) / (2 * dist);
  const double h = std::sqrt(std::max(0.0, d1 * d1 - a * a));
  const Vec u = e / dist;
  const Vec base = c1 + a * u;
  const Vec perp(-u.y(), u.x());
  out[0] = base + h * perp;
  out[1] = base - h * perp;
  return h > 0 ? 2 : 1;
}

// Points on the line {x : (x - a).n = offset} (dir along it) at distance d from c.
int line_circle(const Vec& a, const Vec& dir, const Vec& n, double offset, const Vec& c, double d,
                Vec* out) {
  const double s = (c - a).dot(n) - offset;  // signed distance of c from the line
  if (std::abs(s) > d) return 0;
  const Vec foot = c - s * n;
  const double h = std::sqrt(std::max(0.0, d * d - s * s));
  out[0] = foot + h * dir;
  out[1] = foot - h * dir;
  return h > 0 ? 2 : 1;
}

double distance_to_segment(const Vec& p, const Vec& a, const Vec& dir, double len) {
  const double t = std::clamp((p - a).dot(dir), 0.0, len);
  return (p - (a + t * dir)).norm();
}

// ---------------------------------------------------------------------------------------------
// The packer

enum class Kind : std::uint8_t { disc, edge, vertex };
struct Obj {
  Kind kind;
  int i;  // disc index, edge index or polygon vertex index
};

// A place a disc may go: up to three pairs of objects it would touch. A face site is an
// Apollonius gap (three discs); its circle (q, rho_dual) lets a stale gap be recognised.
struct Site {
  std::array<std::array<Obj, 2>, 3> pairs;
  int n_pairs = 0;
  bool face = false;
  std::array<int, 3> discs{};
  Vec q = Vec::Zero();
  double rho_dual = 0;
};

struct Entry {
  double y, x;  // the lowest position at the radius bound
  double rho;   // an upper bound of the (inflated) radius the site still takes
  int site;
};
struct EntryAbove {  // min-heap order: lowest first, then leftmost, then oldest site
  bool operator()(const Entry& a, const Entry& b) const {
    if (a.y != b.y) return a.y > b.y;
    if (a.x != b.x) return a.x > b.x;
    return a.site > b.site;
  }
};
using SiteQueue = std::priority_queue<Entry, std::vector<Entry>, EntryAbove>;

class Packer {
 public:
  Packer(const Polygon& polygon, double r_min, double r_max, double gap, double mean_area)
      : poly_(polygon), off_(gap / 2), delta_(1e-9 * r_max), tol_(delta_ / 2),
        big_r_min_(r_min + gap / 2 + delta_), big_r_max_(r_max + gap / 2 + delta_),
        bins_(big_r_max_ > big_r_min_ ? kBins : 1) {
    // Grid cells of twice the largest radius: every contact of a disc is in the 3 x 3 cells
    // around it. Cells are enlarged if the polygon is huge compared with the discs.
    cell_ = 2 * big_r_max_;
    const Vec size = poly_.hi - poly_.lo;
    const double max_cells = std::max(1e4, 4.0 * polygon.area / mean_area);
    while ((size.x() / cell_ + 1) * (size.y() / cell_ + 1) > std::min(max_cells, 4e6)) cell_ *= 1.5;
    nx_ = static_cast<int>(size.x() / cell_) + 1;
    ny_ = static_cast<int>(size.y() / cell_) + 1;
    head_.assign(static_cast<size_t>(nx_) * ny_, -1);

    // Sites that need no disc: corners between two edges, reflex corners against an edge.
    const int n = poly_.size();
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        const bool adjacent = j == i + 1 || (i == 0 && j == n - 1);
        if (adjacent || n <= 64) add_site(pair_site({Kind::edge, i}, {Kind::edge, j}), big_r_max_);
      }
    }
    for (int v : poly_.reflex) {
      for (int e = 0; e < n; ++e) {
        // A disc can touch both only if they are at most one diameter (plus gap) apart.
        if (distance_to_segment(poly_.v[v], poly_.v[e], poly_.dir[e], poly_.len[e]) <=
            2 * (big_r_max_ + off_)) {
          add_site(pair_site({Kind::vertex, v}, {Kind::edge, e}), big_r_max_);
        }
      }
    }
  }

  // Whether a disc of true radius r fits into the empty polygon (call before any place()).
  bool fits_empty(double r) const {
    const double big = r + off_ + delta_;
    for (const Site& s : sites_) {
      if (best_position(s, big)) return true;
    }
    return false;
  }

  bool place(double r) {
    const double big = r + off_ + delta_;
    for (;;) {
      const std::optional<Entry> e = take(big);
      if (!e) return false;
      const Site& s = sites_[e->site];
      if (s.face && stale(s)) continue;  // its replacements were queued when it was destroyed
      const std::optional<Vec> p = best_position(s, big);
      if (!p) {
        // The bound was too high (the boundary cuts the gap, or discs arrived since): tighten
        // it and keep the site for smaller discs.
        requeue(e->site, big, true);
        continue;
      }
      const int site = e->site;
      insert_disc(*p, r, big, site);
      // A boundary or hull site may take another disc; a gap is consumed (the new disc sits in
      // its circle, and the graph has replaced it by the faces around the new disc).
      if (!sites_[site].face) requeue(site, e->rho, false);
      return true;
    }
  }

  bool saturated() const {
    return std::all_of(queues_.begin(), queues_.end(), [](const SiteQueue& q) { return q.empty(); });
  }
  const std::vector<Vec>& centres() const { return centre_; }
  const std::vector<double>& radii() const { return radius_; }

 private:
  static Site pair_site(Obj a, Obj b) {
    Site s;
    s.pairs[0] = {a, b};
    s.n_pairs = 1;
    return s;
  }

  int bin(double rho) const {
    if (bins_ == 1) return 0;
    const int b = static_cast<int>((rho - big_r_min_) / (big_r_max_ - big_r_min_) * bins_);
    return std::clamp(b, 0, bins_ - 1);
  }

  // The lowest site that can hold radius big, removed from its queue.
  std::optional<Entry> take(double big) {
    const int b0 = bin(big);
    int best_bin = -1;
    for (int b = b0 + 1; b < bins_; ++b) {  // every site in these bins holds big
      if (queues_[b].empty()) continue;
      if (best_bin < 0 || EntryAbove()(queues_[best_bin].top(), queues_[b].top())) best_bin = b;
    }
    // The bin of big itself mixes sites above and below it: look through it in height order.
    std::optional<Entry> found;
    std::vector<Entry> below;
    SiteQueue& q0 = queues_[b0];
    while (!q0.empty()) {
      const Entry e = q0.top();
      q0.pop();
      if (e.rho >= big) {
        found = e;
        break;
      }
      below.push_back(e);
      if (best_bin >= 0 && EntryAbove()(e, queues_[best_bin].top())) break;  // can't win
    }
    for (const Entry& e : below) q0.push(e);
    if (found && (best_bin < 0 || !EntryAbove()(*found, queues_[best_bin].top()))) return found;
    if (found) q0.push(*found);
    if (best_bin < 0) return std::nullopt;
    const Entry e = queues_[best_bin].top();
    queues_[best_bin].pop();
    return e;
  }

  bool valid(const Vec& p, double big) const {
    // Inside the polygon (crossing number) and clear of every edge.
    bool inside = false;
    const int n = poly_.size();
    for (int i = 0, j = n - 1; i < n; j = i++) {
      const Vec& a = poly_.v[i];
      const Vec& b = poly_.v[j];
      if ((a.y() > p.y()) != (b.y() > p.y()) &&
          p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
        inside = !inside;
      }
    }
    if (!inside) return false;
    for (int e = 0; e < n; ++e) {
      if (distance_to_segment(p, poly_.v[e], poly_.dir[e], poly_.len[e]) < big + off_ - tol_) {
        return false;
      }
    }
    bool clear = true;
    for_near(p, [&](int j) {
      const double d = big + big_radius_[j] - tol_;
      if ((centre_[j] - p).squaredNorm() < d * d) clear = false;
    });
    return clear;
  }

  template <class F>
  void for_near(const Vec& p, F&& f) const {
    const int cx = std::clamp(static_cast<int>((p.x() - poly_.lo.x()) / cell_), 0, nx_ - 1);
    const int cy = std::clamp(static_cast<int>((p.y() - poly_.lo.y()) / cell_), 0, ny_ - 1);
    for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, ny_ - 1); ++y) {
      for (int x = std::max(cx - 1, 0); x <= std::min(cx + 1, nx_ - 1); ++x) {
        for (int j = head_[static_cast<size_t>(y) * nx_ + x]; j >= 0; j = next_[j]) f(j);
      }
    }
  }

  // A gap is stale once a disc cuts its circle: the Apollonius graph no longer has that face.
  bool stale(const Site& s) const {
    if (s.rho_dual > big_r_max_) return false;  // only small circles are in grid reach
    bool cut = false;
    for_near(s.q, [&](int j) {
      if (j == s.discs[0] || j == s.discs[1] || j == s.discs[2]) return;
      const double d = s.rho_dual + big_radius_[j] - tol_;
      if ((centre_[j] - s.q).squaredNorm() < d * d) cut = true;
    });
    return cut;
  }

  // Where a disc of (inflated) radius big touches both objects of a pair.
  int positions(const Obj& a, const Obj& b, double big, Vec* out) const {
    auto circle = [&](const Obj& o, Vec& c, double& d) {
      if (o.kind == Kind::disc) {
        c = centre_[o.i];
        d = big + big_radius_[o.i];
      } else {
        c = poly_.v[o.i];
        d = big + off_;
      }
    };
    if (a.kind != Kind::edge && b.kind != Kind::edge) {
      Vec ca, cb;
      double da = 0, db = 0;
      circle(a, ca, da);
      circle(b, cb, db);
      return circle_circle(ca, da, cb, db, out);
    }
    if (a.kind == Kind::edge && b.kind == Kind::edge) {
      // Intersection of the two edge lines moved inwards by big + off.
      const Vec& na = poly_.normal[a.i];
      const Vec& nb = poly_.normal[b.i];
      const double det = cross(na, nb);
      if (std::abs(det) < 1e-12) return 0;  // parallel
      const double d = big + off_;
      const double ra = d + na.dot(poly_.v[a.i]);
      const double rb = d + nb.dot(poly_.v[b.i]);
      out[0] = Vec(ra * nb.y() - rb * na.y(), na.x() * rb - nb.x() * ra) / det;
      return 1;
    }
    const Obj& e = a.kind == Kind::edge ? a : b;
    const Obj& o = a.kind == Kind::edge ? b : a;
    Vec c;
    double d = 0;
    circle(o, c, d);
    return line_circle(poly_.v[e.i], poly_.dir[e.i], poly_.normal[e.i], big + off_, c, d, out);
  }

  // The lowest valid position of a site for radius big, if any.
  std::optional<Vec> best_position(const Site& s, double big) const {
    std::optional<Vec> best;
    for (int k = 0; k < s.n_pairs; ++k) {
      Vec cand[2];
      const int m = positions(s.pairs[k][0], s.pairs[k][1], big, cand);
      for (int c = 0; c < m; ++c) {
        if (best && (cand[c].y() > best->y() ||
                     (cand[c].y() == best->y() && cand[c].x() >= best->x()))) {
          continue;
        }
        if (valid(cand[c], big)) best = cand[c];
      }
    }
    return best;
  }

  // Queues the site with the largest radius up to hi that it still takes (bisected; hi itself
  // is skipped when it is already known to fail), or drops it if even the smallest disc fails:
  // it is then dead for good, since discs are only ever added.
  void requeue(int site, double hi, bool hi_fails) {
    const Site& s = sites_[site];
    if (!hi_fails) {
      if (std::optional<Vec> p = best_position(s, hi)) {
        queues_[bin(hi)].push({p->y(), p->x(), hi, site});
        return;
      }
    }
    if (hi <= big_r_min_) return;
    std::optional<Vec> p = best_position(s, big_r_min_);
    if (!p) return;
    double lo = big_r_min_;
    for (int k = 0; k < kBisections; ++k) {
      const double mid = (lo + hi) / 2;
      if (std::optional<Vec> m = best_position(s, mid)) {
        lo = mid;
        p = m;
      } else {
        hi = mid;
      }
    }
    queues_[bin(lo)].push({p->y(), p->x(), lo, site});
  }

  // Queues a new site with its radius bound.
  void add_site(const Site& s, double bound) {
    bound = std::min(bound, big_r_max_);
    if (bound < big_r_min_) return;
    sites_.push_back(s);
    requeue(static_cast<int>(sites_.size()) - 1, bound, false);
  }

  void insert_disc(const Vec& p, double r, double big, int from_site) {
    const int id = static_cast<int>(centre_.size());
    centre_.push_back(p);
    radius_.push_back(r);
    big_radius_.push_back(big);
    const int cx = std::clamp(static_cast<int>((p.x() - poly_.lo.x()) / cell_), 0, nx_ - 1);
    const int cy = std::clamp(static_cast<int>((p.y() - poly_.lo.y()) / cell_), 0, ny_ - 1);
    const size_t cell = static_cast<size_t>(cy) * nx_ + cx;
    next_.push_back(head_[cell]);
    head_[cell] = id;

    // Into the Apollonius graph, starting the point location at a disc the new one touches.
    Apollonius::Vertex_handle hint;
    const Site& from = sites_[from_site];
    for (int k = 0; k < from.n_pairs && hint == Apollonius::Vertex_handle(); ++k) {
      for (const Obj& o : from.pairs[k]) {
        if (o.kind == Kind::disc) hint = vertex_[o.i];
      }
    }
    const AgTraits::Site_2 site(AgTraits::Point_2(p.x(), p.y()), big);
    const Apollonius::Vertex_handle v =
        hint == Apollonius::Vertex_handle() ? ag_.insert(site) : ag_.insert(site, hint);
    vertex_.push_back(v);
    if (v != Apollonius::Vertex_handle()) id_of_[&*v] = id;

    // New boundary sites: the new disc against nearby edges and reflex corners.
    const double reach = big + off_ + 2 * big_r_max_;
    for (int e = 0; e < poly_.size(); ++e) {
      if (distance_to_segment(p, poly_.v[e], poly_.dir[e], poly_.len[e]) <= reach) {
        add_site(pair_site({Kind::disc, id}, {Kind::edge, e}), big_r_max_);
      }
    }
    for (int c : poly_.reflex) {
      if ((poly_.v[c] - p).norm() <= reach) {
        add_site(pair_site({Kind::disc, id}, {Kind::vertex, c}), big_r_max_);
      }
    }

    if (ag_.dimension() < 2) {
      // No faces yet (all centres on one line, e.g. the first row of equal discs): pair the
      // new disc with every disc within reach.
      for_near(p, [&](int j) {
        if (j != id && (centre_[j] - p).norm() <= big + big_radius_[j] + 2 * big_r_max_) {
          add_site(pair_site({Kind::disc, j}, {Kind::disc, id}), big_r_max_);
        }
      });
      return;
    }
    // The new gaps are exactly the faces around the new vertex.
    Apollonius::Face_circulator f = ag_.incident_faces(v), end = f;
    do {
      if (ag_.is_infinite(f)) {
        // A hull edge: the packing is open beyond the two finite discs.
        std::array<int, 2> ends{};
        int k = 0;
        for (int i = 0; i < 3; ++i) {
          if (!ag_.is_infinite(f->vertex(i))) ends[k++] = id_of_.at(&*f->vertex(i));
        }
        add_site(pair_site({Kind::disc, ends[0]}, {Kind::disc, ends[1]}), big_r_max_);
      } else {
        Site s;
        s.face = true;
        for (int i = 0; i < 3; ++i) s.discs[i] = id_of_.at(&*f->vertex(i));
        for (int i = 0; i < 3; ++i) {
          s.pairs[i] = {Obj{Kind::disc, s.discs[i]}, Obj{Kind::disc, s.discs[(i + 1) % 3]}};
        }
        s.n_pairs = 3;
        AgTraits::Site_2 circle;
        if (CGAL::assign(circle, ag_.dual(Apollonius::Face_handle(f)))) {
          s.q = Vec(CGAL::to_double(circle.point().x()), CGAL::to_double(circle.point().y()));
          s.rho_dual = CGAL::to_double(circle.weight());
          add_site(s, s.rho_dual + tol_);
        }
      }
    } while (++f != end);
  }

  const Polygon& poly_;
  double off_, delta_, tol_;
  double big_r_min_, big_r_max_;  // inflated radius range
  int bins_;
  std::vector<SiteQueue> queues_ = std::vector<SiteQueue>(kBins);

  double cell_ = 0;
  int nx_ = 0, ny_ = 0;
  std::vector<int> head_, next_;  // grid as linked lists of disc indices

  std::vector<Vec> centre_;
  std::vector<double> radius_, big_radius_;
  std::vector<Site> sites_;

  Apollonius ag_;
  std::vector<Apollonius::Vertex_handle> vertex_;
  std::unordered_map<const void*, int> id_of_;
};

// Spatial order: the discs sorted by the Morton (Z-order) index of their cell, cells square of
// side 2 r_max from the lower left corner of the centres' box (the cell of the DEM's contact
// grid); within a cell by placement (a stable sort), so the order is a function of the
// placement alone. Morton order keeps both directions local: the discs of a block of 2^k x 2^k
// cells have consecutive indices.
std::vector<int> spatial_order(const std::vector<Vec>& centre, const std::vector<double>& radius) {
  const size_t n = centre.size();
  std::vector<int> order(n);
  for (size_t k = 0; k < n; ++k) order[k] = static_cast<int>(k);
  if (n < 2) return order;
  double xmin = centre[0].x(), ymin = centre[0].y(), rmax = 0;
  for (size_t k = 0; k < n; ++k) {
    xmin = std::min(xmin, centre[k].x());
    ymin = std::min(ymin, centre[k].y());
    rmax = std::max(rmax, radius[k]);
  }
  const double cell = rmax > 0 ? 2.0 * rmax : 1.0;
  // Spread the low 32 bits of v over the even bits of a 64-bit word.
  auto spread = [](std::uint64_t v) {
    v &= 0xffffffffULL;
    v = (v | (v << 16)) & 0x0000ffff0000ffffULL;
    v = (v | (v << 8)) & 0x00ff00ff00ff00ffULL;
    v = (v | (v << 4)) & 0x0f0f0f0f0f0f0f0fULL;
    v = (v | (v << 2)) & 0x3333333333333333ULL;
    v = (v | (v << 1)) & 0x5555555555555555ULL;
    return v;
  };
  std::vector<std::uint64_t> key(n);
  for (size_t k = 0; k < n; ++k) {
    // The clamp only guards the conversion (a box over 2^32 cells wide): any key gives a
    // valid permutation.
    const double fx = std::min(std::floor((centre[k].x() - xmin) / cell), 4294967295.0);
    const double fy = std::min(std::floor((centre[k].y() - ymin) / cell), 4294967295.0);
    key[k] = spread(static_cast<std::uint64_t>(fx)) | (spread(static_cast<std::uint64_t>(fy)) << 1);
  }
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return key[static_cast<size_t>(a)] < key[static_cast<size_t>(b)];
  });
  return order;
}

}  // namespace

PackingResult pack_discs(const PackingSpec& spec) {
  if (spec.count < 0) fail("count must be >= 0 (got " + std::to_string(spec.count) + ")");
  if (!std::isfinite(spec.target_fraction)) fail("target_fraction must be finite");
  if (spec.count > 0 && spec.target_fraction != 0) {
    fail("give either count or target_fraction, not both");
  }
  if (spec.count == 0 && spec.target_fraction == 0) {
    fail("give count (> 0) or target_fraction (in (0, 0.9])");
  }
  if (spec.count == 0 && (spec.target_fraction <= 0 || spec.target_fraction > 0.9)) {
    fail("target_fraction must be in (0, 0.9] (got " + num(spec.target_fraction) + ")");
  }
  if (!std::isfinite(spec.gap) || spec.gap < 0) {
    fail("gap must be >= 0 (got " + num(spec.gap) + " m)");
  }
  const Polygon poly = make_polygon(spec.polygon);
  const RadiusSampler sampler(spec.radius);

  const double expected = spec.count > 0
                              ? spec.count
                              : spec.target_fraction * poly.area / sampler.mean_area();
  if (expected > kMaxDiscs) {
    fail("about " + num(expected) + " discs needed, more than the limit of " +
         std::to_string(kMaxDiscs) + " (check the units of the polygon and radii)");
  }

  Packer packer(poly, sampler.min(), sampler.max(), spec.gap, sampler.mean_area());
  if (!packer.fits_empty(sampler.max())) {
    fail("the largest disc (radius " + num(sampler.max()) + " m, gap " + num(spec.gap) +
         " m) does not fit into the polygon");
  }

  std::mt19937_64 rng(spec.seed);
  double disc_area = 0;
  if (spec.count > 0) {
    // Draw all radii first, so that the radii do not depend on where discs happen to fit.
    std::vector<double> radii(static_cast<size_t>(spec.count));
    for (double& r : radii) r = sampler.draw(rng);
    int placed = 0;
    for (double r : radii) {
      if (packer.place(r)) {
        ++placed;
        disc_area += kPi * r * r;
      }
    }
    if (placed < spec.count) {
      fail("only " + std::to_string(placed) + " of " + std::to_string(spec.count) +
           " discs fit into the polygon (solid fraction " + num(disc_area / poly.area) +
           "); use fewer or smaller discs, or a larger polygon");
    }
  } else {
    const double target_area = spec.target_fraction * poly.area;
    int misses = 0;
    while (disc_area < target_area && misses < kMaxMisses && !packer.saturated()) {
      const double r = sampler.draw(rng);
      if (packer.place(r)) {
        disc_area += kPi * r * r;
        misses = 0;
      } else {
        ++misses;
      }
    }
  }

  PackingResult result;
  const int n = static_cast<int>(packer.centres().size());
  const bool spatial = spec.order == PackingOrder::spatial ||
                       (spec.order == PackingOrder::automatic && n >= kSpatialOrderMin);
  const std::vector<int> order = spatial ? spatial_order(packer.centres(), packer.radii())
                                         : std::vector<int>();
  result.centres.resize(n, 2);
  result.radii.resize(n);
  for (int k = 0; k < n; ++k) {
    const int i = spatial ? order[static_cast<size_t>(k)] : k;
    result.centres.row(k) = packer.centres()[static_cast<size_t>(i)].transpose();
    result.radii[k] = packer.radii()[static_cast<size_t>(i)];
  }
  result.polygon_area = poly.area;
  result.solid_fraction = disc_area / poly.area;
  return result;
}

}  // namespace iw
