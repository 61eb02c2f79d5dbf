#pragma once
// Up for a scene that is not georeferenced (Sceaux): from the cameras (people hold cameras level, so the mean of
// their image-up directions points up) and from the mesh (the normal of the dominant near-horizontal surface,
// the ground), each with how well it is determined, and the angle between the two.
#include <Eigen/Core>
#include <vector>

#include "core/rigid.hpp"
#include "mesh/mesh.hpp"

namespace umbra::geo {

struct UpFromCameras {
  Eigen::Vector3d up;
  double spread_deg;  // RMS angle of the cameras' up directions from the mean (their roll and tilt)
};
UpFromCameras up_from_cameras(const std::vector<Rigid3>& cam_from_world);

struct UpFromGround {
  Eigen::Vector3d up;
  double area_fraction;  // of the mesh's area within max_tilt_deg of the result
  int iterations;
};
// Area-weighted mean normal of the faces within max_tilt_deg of `initial`, iterated (at most 20 times) until it
// moves less than 1e-6 rad; faces are taken with whichever side faces `initial`.
UpFromGround up_from_ground(const mesh::TriangleMesh& mesh, const Eigen::Vector3d& initial, double max_tilt_deg = 15);

struct UpFromWalls {
  Eigen::Vector3d up;    // turned toward `initial`
  double area_fraction;  // of the mesh's area within max_tilt_deg of vertical
  double rms_deg;        // area-weighted RMS of the walls' normals' tilt from horizontal
  // Area-weighted mean of (n·h)² for the best horizontal h ⟂ up's other axis: small when the walls face one way
  // only (one facade), which leaves up free to turn about the facade's normal.
  double second_spread;
  int iterations;
};
// Walls are plumb: the direction most nearly perpendicular to the normals of the faces within max_tilt_deg of
// vertical (smallest eigenvector of their area-weighted normal scatter), iterated (at most 20 times) until it
// moves less than 1e-6 rad. Independent of how the ground slopes.
UpFromWalls up_from_walls(const mesh::TriangleMesh& mesh, const Eigen::Vector3d& initial, double max_tilt_deg = 15);

}  // namespace umbra::geo
