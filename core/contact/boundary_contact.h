// Contacts of discs with rigid polylines (ground, slope profiles, box walls): the contact
// features (segment faces and polyline vertices) a disc touches, chosen so that a disc rolling
// over a joint of the polyline meets one smooth sequence of contacts (face, then the vertex,
// then the next face) and never two overlapping contacts at a convex joint.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace iw {

/// A polyline as segments, with the neighbours of each segment (for joints).
struct RigidPolyline {
  std::vector<Eigen::Vector2d> points;   ///< [m]
  bool closed = false;
  int boundary = 0;                      ///< index of the scene boundary it came from
  int n_segments() const {
    return static_cast<int>(points.size()) - (closed ? 0 : 1);
  }
  Eigen::Vector2d a(int s) const { return points[static_cast<std::size_t>(s)]; }
  Eigen::Vector2d b(int s) const {
    return points[static_cast<std::size_t>((s + 1) % static_cast<int>(points.size()))];
  }
};

/// One disc-polyline contact: the closest point on the chosen feature and the overlap.
struct BoundaryContact {
  int segment;              ///< the segment whose face or end this is (history key)
  bool vertex;              ///< true when the closest point is a polyline vertex
  Eigen::Vector2d point;    ///< closest point on the boundary [m]
  Eigen::Vector2d normal;   ///< unit, from the boundary point towards the disc centre
  double overlap;           ///< r - distance [m], > 0
};

/// Contacts of a disc (centre c, radius r) with `line`, appended to `out`. Rule: a segment face
/// contact (closest point strictly inside the segment) always counts; a vertex contact counts
/// only where the vertex is the closest point of every segment meeting there (the disc lies
/// beyond both faces; so not at a vertex that merely lies within r, inside the chord of a face
/// contact on segments shorter than it), and once per vertex. At a concave joint the disc then touches both faces; at a convex joint it slides from
/// one face to the vertex to the next face with a continuous normal. Two contacts of the line
/// whose points lie closer than the contact's half-width sqrt(2 r delta) (delta the deeper
/// overlap) are one contact, with the deeper overlap and the overlap-weighted normal: at a joint that is nearly flat (a straight face split
/// into mesh edges, dented where a rock presses a node) the two faces' contacts would otherwise
/// both count, doubling the stiffness and the damping there; in a corner the disc touches the
/// two faces about r apart, and both count.
void polyline_contacts(const RigidPolyline& line, const Eigen::Vector2d& c, double r,
                       std::vector<BoundaryContact>& out);

/// The contact of a disc (centre c, radius r) with the segment [a, b], for the rules above:
/// -1 when apart, 0 for a face contact (closest point strictly inside), 1 when the closest
/// point is the start vertex a, 2 when it is the end vertex b. Fills `bc` but its segment.
int segment_contact(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                    double r, BoundaryContact& bc);

/// The merge of polyline_contacts: among out[first..], two contacts whose points lie closer
/// than sqrt(2 r delta) (delta the deeper overlap) become one, with the deeper's segment and
/// overlap and the overlap-weighted normal and point.
void merge_patch_contacts(std::vector<BoundaryContact>& out, std::size_t first, double r);

/// Signed side of p relative to the closed polyline (winding number != 0: inside).
bool inside_closed_polyline(const RigidPolyline& line, const Eigen::Vector2d& p);

}  // namespace iw
