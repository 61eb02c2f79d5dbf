#pragma once
// Meshes built from a few public figures: the models of monuments (the Great Pyramid from its side, height and
// slope) and the analytic scenes the tests and sensor checks render.
#include "mesh/mesh.hpp"

namespace umbra::mesh {

struct PyramidShape {
  double side = 0;         // of the square base (m)
  double height = 0;       // of the top (m)
  double slope_deg = 0;    // of the faces; steeper than side and height give: a platform on top (0: pointed)
  double azimuth_deg = 0;  // turn of the base from the cardinal directions, clockwise
  double ground = 0;       // side of the ground square around it (m), 0 for none
  int ground_cells = 8;    // ground squares per side
};

struct Pyramid {
  TriangleMesh mesh;  // object 0: ground, 1: pyramid; base centre at the origin, z up, y north
  double top_side = 0;  // side of the top platform (0: pointed)
};

// A 2·ground_half square of ground at z = 0 centred on the origin, cells × cells squares of two triangles each
// (object 0, source faces in order).
TriangleMesh ground_grid(double ground_half, int cells);

// A 2·ground_half square of ground at z = 0 (cells × cells squares, object 0) with a 2·box_half square box of
// `height` on it at the origin (object 1). Faces: the ground's, then the box's top (2), sides and bottom.
TriangleMesh box_on_ground(double ground_half, double box_half, double height, int cells = 1);

// Throws umbra::Error when the slope is too shallow to reach the height, the ground does not surround the base,
// or a figure is not positive and finite.
Pyramid make_pyramid(const PyramidShape& shape);

}  // namespace umbra::mesh
