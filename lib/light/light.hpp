#pragma once
// The paper's lighting model (section 3.2): a sunlit point of albedo A shows I = A·(a + b·δ·cosθ), normalised so
// that A = I on sunlit horizontal ground (a + b·cosθ1 = 1), and a shady point shows I = u + v·A (the affine form
// lets haze add light that does not depend on the albedo). Fitted per channel from pairs of sunlit and shady
// samples of the same horizontal surface, and inverted into pseudo-albedo.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/image.hpp"
#include "mesh/mesh.hpp"
#include "shadow/shadow_buffer.hpp"

namespace umbra::light {

struct ChannelLight {
  double a = 0, b = 0, u = 0, v = 0;
  std::size_t pairs = 0;        // sunlit/shady sample pairs used
  std::size_t outliers = 0;     // pairs left out by the robust fit
  double residual_rms = 0;      // of the shady line I_shadow = u + v·I_sun over the inliers
  double v_standard_error = 0;  // confidence of the shady model's slope
  bool single_albedo = false;   // the pairs span too little albedo to separate u from v: u fixed at 0
};

struct LightModel {
  double cos_theta1 = 0;  // cosine of the sun's incidence on horizontal surfaces
  std::vector<ChannelLight> channels;
  nlohmann::json to_json() const;
  static LightModel from_json(const nlohmann::json& j, const std::string& where);
  static LightModel read(const std::string& path);
};

// One pair: median intensity of sunlit and of shady pixels of one surface close together (same albedo).
struct SamplePair {
  std::vector<double> sun, shade;  // per channel
  int x = 0, y = 0;                // where (centre of the shady pixels)
};

struct FitOptions {
  double horizontal_deg = 10;  // faces within this of horizontal count as horizontal
  int band = 20;               // sunlit pixels within this many pixels of the shade pair with it
  int block = 0;               // 0: one pair per face; else one per face and image block of this size
  int min_pixels = 50;         // of each kind on a face
  int boundary_gap = 4;        // pixels dropped either side of a shadow edge (penumbra: 0.5 deg of sun over 200 m)
  double saturation = INFINITY;  // image values at or above this are left out
  // u and v are fitted apart only when the pairs span albedos well apart (10-90% spread of the sunlit medians
  // over their median) and the slope comes out within 10%; otherwise u = 0 and v = a (one albedo).
  double min_albedo_spread = 0.5;
  double max_v_relative_error = 0.1;
};

// Pairs from the image's item and shadow buffers: one per near-horizontal face with both cast-shadow pixels and
// sunlit pixels next to them, away from shadow edges.
std::vector<SamplePair> sample_pairs(const Image<float>& image, const mesh::TriangleMesh& mesh,
                                     const shadow::ShadowBuffer& shadow,
                                     const Eigen::Vector3d& up, const FitOptions& options);

// a and b from the pairs' overall ratio; u and v from a robust line through them. Throws umbra::Error on a
// grazing sun (cosθ1 < 0.02), without pairs, or where a shady surface is as bright as a sunlit one.
LightModel fit_light(const std::vector<SamplePair>& pairs, double cos_theta1, const FitOptions& options);

// The model forward, the inverse of pseudo_albedo for one pixel and channel: the intensity of albedo A lit
// (δ·cosθ > 0) or in shade, with `sky_view` the share of the sky the face sees (1 without the sky-view term).
inline double intensity_of(const ChannelLight& l, double albedo, bool in_shade, double delta_cos, double sky_view) {
  return in_shade ? l.u + l.v * sky_view * albedo : albedo * (l.a * sky_view + l.b * delta_cos);
}

struct AlbedoResult {
  Image<float> albedo;            // pseudo-albedo, channels as the image
  Image<float> filtered;          // out-of-range values replaced from their in-range neighbours
  Image<std::uint8_t> out_of_range;  // 255 where the paper's filter rejected the value
  double low = 0, high = 0;           // the normal range (per all channels)
};

// A = I / (a + b·δ·cosθ) where lit or without model, (I - u) / v in shade (attached or cast). With sky_view, the
// ambient terms are scaled by the share of the sky a tilted face sees, V = (1 + n·up) / 2 (isotropic sky; 1 on
// the horizontal surfaces the coefficients were fitted on), which the paper's model leaves out.
AlbedoResult pseudo_albedo(const Image<float>& image, const shadow::ShadowBuffer& shadow, const LightModel& light,
                           bool sky_view = false);

// The real check of a pseudo-albedo image: medians of one object's cast-shadow pixels against its sunlit pixels
// next to them (inside the window around the predicted shadow, away from shadow edges), in the original and in
// the albedo; and another object's shaded faces (attached shadow) against its sunlit faces.
struct AlbedoCheck {
  double ground_shadow_original = 0, ground_sun_original = 0, ground_shadow_albedo = 0, ground_sun_albedo = 0;
  double faces_shaded_original = 0, faces_sunlit_original = 0, faces_shaded_albedo = 0, faces_sunlit_albedo = 0;
  std::size_t ground_shadow_px = 0, ground_sun_px = 0, faces_shaded_px = 0, faces_sunlit_px = 0;
};
AlbedoCheck check_albedo(const Image<float>& image, const Image<float>& albedo, const mesh::TriangleMesh& mesh,
                         const shadow::ShadowBuffer& shadow, std::uint32_t ground, std::uint32_t object, int gap = 4);

// A sunlit/shady pair from two regions of the image, each "x0,y0,x1,y1" (pixels, x1 and y1 excluded): their
// per-channel medians. Throws naming the region when it is malformed or leaves the image.
SamplePair pair_from_regions(const Image<float>& image, const std::string& sunlit, const std::string& shady);

}  // namespace umbra::light
