// How an FE body is modelled, as the scene states it (bodies[].plane, bodies[].mass): the
// engine's own vocabulary, which the scene (core/scene/scene.h) uses.
#pragma once

namespace iw {

/// Plane stress: a thin plate of thickness t; plane strain: a long body, t its slice
/// (Zienkiewicz & Taylor vol. 1, ch. 6).
enum class PlaneModel { stress, strain };

/// The mass matrix: consistent (the shape functions') or lumped (row sums on the diagonal).
enum class MassModel { consistent, lumped };

}  // namespace iw
