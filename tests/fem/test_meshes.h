// Structured triangle meshes built without Gmsh, for unit tests of the FE core: an nx by ny grid
// of rectangles on [0, length] x [y0, y0 + height], each split into two T3 (order 1) or T6.
// Interior nodes can be moved by up to `distortion` of a cell (deterministic pseudo-random).
// Sets: edge sets left, right, bottom, top; node sets of the same names.
#pragma once

#include "core/fem/mesh.h"

namespace iw::test {

FeMesh structured_rectangle(double length, double height, int nx, int ny, int order,
                            double distortion = 0.0, double y0 = 0.0);

}  // namespace iw::test
