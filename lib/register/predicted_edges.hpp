#pragma once
// The model's edges as the image will show them: where its predicted shading (an ambient term and the sun's
// δ·cosθ, cast shadows included) changes by at least a contrast, plus its outlines. Geometric creases put an
// edge at every slope break, but under a sun an image's edge at a break is where the shading changes: on a
// terraced surface the foot of a riser in its own shadow shows where the cast shadow ends, offset from the
// break by the sun, and a break both of whose faces the sun lights alike shows nothing. Registering on
// creases then pulls every view the same way (an absolute bias the relative shifts do not show).
#include <Eigen/Core>

#include "core/image.hpp"
#include "mesh/mesh.hpp"
#include "raycast/item_buffer.hpp"
#include "raycast/scene.hpp"
#include "shadow/shadow_buffer.hpp"
#include "sensor/sensor.hpp"

namespace umbra::registration {

struct PredictedEdgeOptions {
  double ambient = 0.25;       // the shade's share of the light (a + b·δcosθ with a + b = 1)
  double min_contrast = 0.1;   // the least step of predicted shading (share of full sun) that is an edge
};

struct PredictedEdges {
  Image<float> boundaries;  // non-zero on edge pixels: the outlines (as model_boundaries) and the shading's edges
  Image<float> shading;     // the prediction (NaN where there is no model)
  std::size_t shading_edge_pixels = 0, outline_pixels = 0;
};

// `buffer`: the item buffer of `sensor` (for the outlines); toward_sun: unit, in the scene's frame.
PredictedEdges predicted_edges(const raycast::Scene& scene, const mesh::TriangleMesh& mesh, const sensor::Sensor& sensor,
                               const raycast::ItemBuffer& buffer, const Eigen::Vector3d& toward_sun,
                               const PredictedEdgeOptions& options = {});
// From a shadow buffer already cast (its own item buffer gives the outlines).
PredictedEdges predicted_edges(const mesh::TriangleMesh& mesh, const shadow::ShadowBuffer& shadows,
                               const PredictedEdgeOptions& options = {});

}  // namespace umbra::registration
