#pragma once
// Edge maps on both sides of the model/photo comparison: the model's visible boundaries from an item buffer,
// and the photo's gradient magnitude.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/image.hpp"
#include "mesh/mesh.hpp"

namespace umbra::registration {

struct BoundaryOptions {
  double crease_deg = 25;       // faces meeting at a larger angle draw a line; 0 draws every face boundary
  double depth_jump = 0.02;     // relative depth step between neighbours that counts as an occlusion boundary
  // Which kinds of boundary count (residuals are reported per kind: an object's outline against unmodelled
  // ground is a weaker edge in a photo than a crease between two of its own faces).
  bool silhouettes = true;      // model against nothing, and occlusion steps
  // Faces at the mesh's open border (mesh::faces_at_open_border), when known: a silhouette or occlusion step
  // whose near face is one of them is where the mesh ends, and counts only with mesh_ends.
  const std::vector<bool>* border_faces = nullptr;
  bool mesh_ends = false;
  bool object_changes = true;   // faces of different objects side by side
  bool creases = true;          // folds between faces of one object
  // Creases by the faces either side: next to a face turned down (n·up < -0.5, the underside of a ledge or a
  // cornice, in its own shadow under any sun above the horizon; normals from the faces' outward winding), or
  // not. Any: all creases.
  enum class CreaseSide { Any, NextToUnderside, AwayFromUnderside };
  CreaseSide crease_side = CreaseSide::Any;
  Eigen::Vector3d up{0, 0, 1};
};

// Edge strength of the model seen through a camera: 1 on silhouettes and occlusion steps, else the chord |n_a - n_b| between the
// neighbouring faces' normals relative to the chord at crease_deg, clamped to 1. Every fold of the surface
// counts in proportion to how much it would change the shading, so noisy meshes give no hard threshold effects.
Image<float> model_edge_strength(const Image<std::uint32_t>& ids, const Image<float>& depth,
                                     const mesh::TriangleMesh& mesh, const BoundaryOptions& options = {});

// The hard boundaries drawn on overlays: silhouettes, occlusion steps, object changes and creases sharper than
// crease_deg (strength 1). Both pixels either side of a change are marked, so lines are centred on the edge.
Image<float> model_boundaries(const Image<float>& strength);

// Sobel gradient magnitude of a grey image.
Image<float> gradient_magnitude(const Image<float>& gray);

// Separable binomial blur [1 4 6 4 1]/16, `passes` times.
Image<float> blur(const Image<float>& image, int passes = 1);

}  // namespace umbra::registration
