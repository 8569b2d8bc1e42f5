// Disc-polyline contact features (see boundary_contact.h).
#include "core/contact/boundary_contact.h"

#include <algorithm>
#include <cmath>

namespace iw {

int segment_contact(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                    double r, BoundaryContact& bc) {
  // Cheap reject on the segment's box grown by r.
  if (c.x() + r < std::min(a.x(), b.x()) || c.x() - r > std::max(a.x(), b.x()) ||
      c.y() + r < std::min(a.y(), b.y()) || c.y() - r > std::max(a.y(), b.y()))
    return -1;
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = std::clamp((c - a).dot(ab) / len2, 0.0, 1.0);
  const Eigen::Vector2d q = a + t * ab;
  const Eigen::Vector2d d = c - q;
  const double dist = d.norm();
  if (dist >= r) return -1;
  bc.point = q;
  bc.overlap = r - dist;
  // A centre exactly on the segment: take the left normal of the segment.
  bc.normal = dist > 1e-14 * std::sqrt(len2) ? Eigen::Vector2d(d / dist)
                                             : Eigen::Vector2d(-ab.y(), ab.x()).normalized();
  bc.vertex = t <= 0.0 || t >= 1.0;
  return !bc.vertex ? 0 : (t <= 0.0 ? 1 : 2);
}

void merge_patch_contacts(std::vector<BoundaryContact>& out, std::size_t first, double r) {
  // One contact patch, one contact: two contacts closer than the patch's half-width merge
  // into one with the deeper overlap (the segment, for the history, of the deeper), the
  // overlap-weighted normal and point. The weights keep the merged contact continuous as the
  // second one appears (overlap 0), and a disc pressing a node dented symmetrically keeps a
  // symmetric force.
  for (std::size_t a = first; a < out.size(); ++a)
    for (std::size_t b = a + 1; b < out.size();) {
      const BoundaryContact& p = out[a];
      const BoundaryContact& q = out[b];
      const double deeper = std::max(p.overlap, q.overlap);
      if ((p.point - q.point).squaredNorm() < 2.0 * r * deeper) {
        BoundaryContact m = p.overlap >= q.overlap ? p : q;
        const double w = p.overlap + q.overlap;
        m.normal = (p.overlap * p.normal + q.overlap * q.normal).normalized();
        m.point = (p.overlap * p.point + q.overlap * q.point) / w;
        out[a] = m;
        out.erase(out.begin() + static_cast<std::ptrdiff_t>(b));
      } else {
        ++b;
      }
    }
}

void polyline_contacts(const RigidPolyline& line, const Eigen::Vector2d& c, double r,
                       std::vector<BoundaryContact>& out) {
  const int n_seg = line.n_segments();
  // Per segment: -1 no contact, 0 face contact, 1 touches its start vertex, 2 its end vertex.
  thread_local std::vector<int> kind;
  thread_local std::vector<BoundaryContact> found;
  kind.assign(static_cast<std::size_t>(n_seg), -1);
  found.resize(static_cast<std::size_t>(n_seg));
  for (int s = 0; s < n_seg; ++s) {
    BoundaryContact& bc = found[static_cast<std::size_t>(s)];
    kind[static_cast<std::size_t>(s)] = segment_contact(line.a(s), line.b(s), c, r, bc);
    bc.segment = s;
  }
  const std::size_t first = out.size();
  auto prev = [&](int s) { return s > 0 ? s - 1 : (line.closed ? n_seg - 1 : -1); };
  auto next = [&](int s) { return s + 1 < n_seg ? s + 1 : (line.closed ? 0 : -1); };
  for (int s = 0; s < n_seg; ++s) {
    const int k = kind[static_cast<std::size_t>(s)];
    if (k < 0) continue;
    if (k == 0) {
      out.push_back(found[static_cast<std::size_t>(s)]);
      continue;
    }
    // Vertex contact: the vertex is the start of s (shared with prev(s)) or its end (shared with
    // next(s)). It is a contact of its own only where the neighbour's closest point is the same
    // vertex (the disc lies beyond both faces) or no neighbour exists; counted once, from the
    // segment that ends there. Not where the neighbour has a face contact, nor where the
    // neighbour's closest point is its far end: on segments shorter than the contact's chord
    // 2 sqrt(2 r delta) the vertices inside the chord are within r of the centre but are no
    // contact of their own.
    const int neighbour = k == 1 ? prev(s) : next(s);
    if (neighbour >= 0 && (k == 1 || kind[static_cast<std::size_t>(neighbour)] != 1)) continue;
    out.push_back(found[static_cast<std::size_t>(s)]);
  }
  merge_patch_contacts(out, first, r);
}

bool inside_closed_polyline(const RigidPolyline& line, const Eigen::Vector2d& p) {
  int winding = 0;
  const int n = static_cast<int>(line.points.size());
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d a = line.points[static_cast<std::size_t>(i)];
    const Eigen::Vector2d b = line.points[static_cast<std::size_t>((i + 1) % n)];
    const double cross = (b - a).x() * (p - a).y() - (b - a).y() * (p - a).x();
    if (a.y() <= p.y()) {
      if (b.y() > p.y() && cross > 0) ++winding;
    } else if (b.y() <= p.y() && cross < 0) {
      --winding;
    }
  }
  return winding != 0;
}

}  // namespace iw
