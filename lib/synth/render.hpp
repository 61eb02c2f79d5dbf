#pragma once
// A new view of the real scene (paper sections 2.2-2.5 and 3.4-3.6): per sample of the new camera, the first
// hit on the model, its value from the real images that see it (selection.hpp), bilinear in the chosen image,
// then the light — the sources' own (texture as it is) or a new sun on pseudo-albedo sources, with a shadow ray
// toward it (attached shadow without one). k×k or adaptive supersampling; ground-truth layers on request.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/image.hpp"
#include "light/environment.hpp"
#include "light/light.hpp"
#include "raycast/scene.hpp"
#include "sensor/sensor.hpp"
#include "synth/selection.hpp"
#include "synth/sources.hpp"

namespace umbra::synth {

struct Relight {
  Eigen::Vector3d toward_sun;  // unit, scene frame
  light::LightModel light;     // a, b, u, v per channel (or one for all), and the terms beyond the paper's
  // The sky visibility and bounced light under this sun, where the light's terms need a sky field (its albedo
  // from the sources, set_sun() with toward_sun); the sky term "up" needs only `up`.
  const light::Environment* environment = nullptr;
  Eigen::Vector3d up{0, 0, 1};
  double relative_offset = 1e-5;  // of the shadow rays (shadow_buffer.hpp)
};

// Ground-truth layers; only those asked for are computed and kept. All come from the pixel-centre ray.
struct Layers {
  bool depth = false;    // range along the ray (float, NaN where no model), or z with depth_along_axis
  bool depth_along_axis = false;  // the depth layer holds z (along the optical axis) instead of the range
  bool normal = false;   // unit normal facing the viewer (3 floats)
  bool face = false;     // face index + 1 (0 = no model): 0 stays "nothing" in integer images
  bool object = false;   // object id + 1 (0 = no model)
  bool shading = false;  // cosθ of the new sun (float) and shadow mask (shadow::Mask)
  bool albedo = false;   // the mapped value before the light (channels of the image)
  bool source = false;   // source index + 1 (0 = none) and the source pixel position (2 floats)
  bool mask = false;     // MaskBit per pixel
  bool samples = false;  // samples spent on the pixel
  // Computed after the render from the depth (synth/ground_truth_points.hpp):
  bool ground = false;        // the scene point seen (3 floats, frame coordinates; and lon, lat, h when georeferenced)
  bool displacement = false;  // SENSOR views: where the ideal sensor (no errors) images that point, and the
                              // displacement ideal - actual (2 + 2 floats); not part of "all"
  // "depth,normal,face,object,shading,albedo,source,mask,samples,ground,displacement" or "all"; throws
  // umbra::Error on a wrong name.
  static Layers parse(const std::string& list);
};

struct RenderOptions {
  SelectionOptions selection;
  std::optional<Relight> relight;  // nothing: the sources' own light, and no shadow rays
  int supersampling = 1;           // k: k×k samples per pixel; adaptive: the most per side
  // Adaptive: the pixel's corners and centre first (corners shared: about 2 rays a pixel), where they disagree
  // 4×4, doubled per side while the samples still disagree, up to `supersampling`.
  bool adaptive = false;
  double colour_tolerance = 0.02;  // samples disagree beyond this (any channel) ...
  double depth_tolerance = 0.01;   // ... or beyond this relative depth, or on different faces
  Interpolation interpolation = Interpolation::Bicubic;  // how the sources are read between their pixels
  Layers layers;
  float background = 0;            // value where no model is seen
};

struct RenderResult {
  Image<float> image;
  Image<float> depth, normal, cos_incidence, albedo, source_pixel;
  Image<std::uint32_t> face, object, source, samples;
  Image<std::uint8_t> shadow_mask, mask;
  Image<double> ground, geodetic, ideal_pixel;  // filled by ground_truth_points()
  Image<float> displacement;
  Image<double> pair_pixel;  // filled by pair_truth() (render_job with a pair view)
  Image<float> disparity;
  Image<std::uint8_t> pair_visibility;
  std::size_t rays = 0, shadow_rays = 0;
  std::size_t pixels_default = 0, pixels_neighbourhood_failed = 0, pixels_tangential = 0, pixels_no_information = 0;
  std::size_t pixels_refined = 0;  // adaptive: pixels whose corners and centre disagreed
  double seconds = 0;
};

// Throws umbra::Error when a width x height render of `channels` with all its truth would exceed the memory
// budget (core/memory_budget): checked before any work on a view.
void check_render_memory(int width, int height, int channels);

// The sources must have been normalised (normalise()) and `defaults` made from them.
RenderResult render_view(const raycast::Scene& scene, const sensor::Sensor& target, const SourceSet& sources,
                         const FaceDefaults& defaults, const RenderOptions& options);

// Points the new view sees, from one ray every `step` pixels: what the footprint test (reaches()) needs.
std::vector<Eigen::Vector3d> visible_points(const raycast::Scene& scene, const sensor::Sensor& target, int step);

}  // namespace umbra::synth
