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

// Which terms the model has beyond the paper's, so that the albedo and the render use the light as it was fitted.
struct LightTerms {
  // The share of the sky a point sees, which scales the ambient terms: "none" (1, the paper), "up" ((1 + n·up)/2,
  // an open tilted plane), "rays" (ray cast over the hemisphere: sky_field.hpp).
  std::string sky = "none";
  int bounces = 0;              // of light off the model (interreflection.hpp); needs `white`
  int rays = 64;                // per surface sample, where the sky is partly hidden
  double spacing = 0;           // of the surface samples (scene units); 0: about target_samples over the model
  std::size_t target_samples = 200000;
  // The image value of a white Lambertian surface lit as sunlit open horizontal ground, per channel (or one for
  // all): (E_sun·cosθ1 + E_sky) / π times the camera's gain. With it the albedo is a reflectance in [0, 1], and
  // the light bounced off a surface can be had from its albedo. Empty: unknown (albedo relative to sunlit ground).
  std::vector<double> white;
  shadow::SunDisc sun_disc;  // the sun's disc for the shadow rays (a point: the paper's)
  bool needs_field() const { return sky == "rays" || bounces > 0; }
  double white_of(std::size_t c) const { return white.empty() ? 1.0 : white[white.size() == 1 ? 0 : c]; }
  nlohmann::json to_json() const;
  static LightTerms from_json(const nlohmann::json& j, const std::string& where);
};

struct LightModel {
  double cos_theta1 = 0;  // cosine of the sun's incidence on horizontal surfaces
  std::vector<ChannelLight> channels;
  LightTerms terms;
  std::vector<std::string> notes;  // what the fit fell back to, and why
  nlohmann::json to_json() const;
  static LightModel from_json(const nlohmann::json& j, const std::string& where);
  static LightModel read(const std::string& path);
};

// What the terms beyond the paper's give at each pixel of an image (environment.hpp): the sky visibility V, and the
// bounced light per unit a and unit b (channels), B = a·from_sky + b·from_sun. Empty images: the term is off.
struct PixelTerms {
  Image<float> visibility;
  Image<float> from_sky, from_sun;
  std::vector<Image<float>> sky_orders, sun_orders;  // each bounce's share of them, where asked for (else empty)
  double visibility_at(int x, int y) const { return visibility.pixels.empty() ? 1.0 : double(visibility.at(x, y)); }
  double bounce_at(int x, int y, int c, const ChannelLight& l) const {
    return from_sky.pixels.empty() ? 0.0 : l.a * from_sky.at(x, y, c) + l.b * from_sun.at(x, y, c);
  }
};

// One pair: median intensity of sunlit and of shady pixels of one surface close together (same albedo), and the
// medians of the extra terms on each side (1 and 0 without them).
struct SamplePair {
  std::vector<double> sun, shade;  // per channel
  int x = 0, y = 0;                // where (centre of the shady pixels)
  double sun_visibility = 1, shade_visibility = 1;
  double sun_cos = NAN;            // the sunlit side's cosθ; NaN: cosθ1 (horizontal)
  std::vector<double> sun_from_sky, sun_from_sun, shade_from_sky, shade_from_sun;  // per channel; empty: none
  // The medians of each bounce's share, [order][channel], where the terms have them (the white level's fit).
  std::vector<std::vector<double>> sun_sky_orders, sun_sun_orders, shade_sky_orders, shade_sun_orders;
};

// The bounced light on the two sides of a pair, per unit a and unit b, in one channel (0 without the term).
struct PairBounce {
  double sun_from_sky = 0, sun_from_sun = 0, shade_from_sky = 0, shade_from_sun = 0;
  static PairBounce of(const SamplePair& p, std::size_t channel);
};

// What one pair says of a, with b = (1 - a) / cosθ1: shade / sun = (a·Vs + a·Ss + b·Ts) / (a·Vl + b·cos + a·Sl + b·Tl),
// solved for a (S, T: the bounced light per unit a and b on each side; without terms a = shade / sun).
double pair_ambient(const SamplePair& p, std::size_t channel, double cos_theta1, const PairBounce& bounce);

// How sunlit and shady pixels of one surface are paired: Region, the paper's (a face's shady pixels against its
// sunlit pixels near them: for surfaces of one albedo, and blurred images whose shade brightens near its edge),
// or Edge (each shady pixel against the sunlit pixel nearest across the shadow's edge: textured ground).
enum class Pairing { Region, Edge };

constexpr int kAutoGap = -1;

// The defaults are the settings that win on the light reference's scenes with sky and bounce terms (docs/light.md):
// edge pairs in blocks of 12 px, 8 pixels a side, 2 px from shadow edges. For the paper's model umbra-fit-light
// takes region pairs 4 px from the edges (its one ambient term is the shade's average: Giza's check).
struct FitOptions {
  Pairing pairing = Pairing::Edge;
  double horizontal_deg = 10;  // faces within this of horizontal count as horizontal
  // Region: sunlit pixels within this many pixels of the shade pair with it (0: 20). Edge: a shady pixel pairs
  // with the nearest clean sunlit pixel across the edge within this many pixels (0: 2·boundary_gap + 3, the
  // nearest that clean pixels of both kinds can be, and 2 more).
  int band = 0;
  int block = 12;              // 0: one pair per face; else one per face and image block of this size
  int min_pixels = 8;          // of each kind on a face
  // Pixels dropped either side of a shadow edge (the penumbra, the image's blur, the model's misregistration);
  // kAutoGap: as wide as the image's own edges are (measure_edge_width(); on the scene family it drops the pairs
  // in narrow streets that hold a, docs/light.md).
  int boundary_gap = 2;
  double saturation = INFINITY;  // image values at or above this are left out
  // u and v are fitted apart only when the pairs span albedos well apart (10-90% spread of the sunlit medians
  // over their median) and the slope comes out within 10%; otherwise u = 0 and v = a (one albedo).
  double min_albedo_spread = 0.5;
  double max_v_relative_error = 0.1;
};

// How wide the image's shadow edges are where the model predicts them: across every predicted edge on
// near-horizontal ground with `reach` pixels of one state on both sides, the log intensity relative to the line's
// own far sunlit end, its median per offset over the lines. Each side's transition ends at the first offset from
// which the profile moves by at most `tolerance` of the contrast per pixel; the gap is the larger of the two (the
// penumbra, the image's blur and the model's misregistration all widen it). Not measured (gap = fallback) with
// fewer than `least_lines` lines.
struct EdgeWidth {
  int gap = 4;
  bool measured = false;
  std::size_t lines = 0;
  std::vector<double> profile;  // offsets -reach..-1, 1..reach: the median log intensity over the sunlit end
  nlohmann::json to_json() const;
};
EdgeWidth measure_edge_width(const Image<float>& image, const mesh::TriangleMesh& mesh, const shadow::ShadowBuffer& shadow,
                             const Eigen::Vector3d& up, const FitOptions& options, int reach = 12, double tolerance = 0.05,
                             std::size_t least_lines = 40, int fallback = 4);

// Pairs from the image's item and shadow buffers: one per near-horizontal face with both cast-shadow pixels and
// sunlit pixels next to them, away from shadow edges.
std::vector<SamplePair> sample_pairs(const Image<float>& image, const mesh::TriangleMesh& mesh,
                                     const shadow::ShadowBuffer& shadow,
                                     const Eigen::Vector3d& up, const FitOptions& options,
                                     const PixelTerms* terms = nullptr);

// a and b from the pairs' ratios (each solved with its own sky visibility and bounced light); u and v from a
// robust line through them, which falls back to u = 0, v = a (noted in the model) where the line is not
// determined or its slope is not positive. Throws umbra::Error on a grazing sun (cosθ1 < 0.02), without pairs, or
// where a shady surface is as bright as a sunlit one.
LightModel fit_light(const std::vector<SamplePair>& pairs, double cos_theta1, const FitOptions& options);

// The model forward, the inverse of pseudo_albedo for one pixel and channel: the intensity of albedo A lit
// (δ·cosθ > 0) or in shade, with `sky_view` the share of the sky the face sees (1 without the sky term) and
// `bounced` the light bounced onto it (0 without interreflection).
inline double intensity_of(const ChannelLight& l, double albedo, bool in_shade, double delta_cos, double sky_view,
                           double bounced = 0) {
  return in_shade ? l.u + albedo * (l.v * sky_view + bounced) : albedo * (l.a * sky_view + l.b * delta_cos + bounced);
}

struct AlbedoResult {
  Image<float> albedo;            // pseudo-albedo, channels as the image
  Image<float> filtered;          // out-of-range values replaced from their in-range neighbours
  Image<std::uint8_t> out_of_range;  // 255 where the paper's filter rejected the value
  double low = 0, high = 0;           // the normal range (per all channels)
};

// A = I / (a·V + b·δ·cosθ + B) where lit or without model, (I - u) / (v·V + B) in shade (attached or cast), over
// the white level where the light has one (a reflectance). V and B are the terms' (1 and 0 without): `terms`
// where the light's terms need a sky field, else V = (1 + n·up)/2 for the sky term "up".
AlbedoResult pseudo_albedo(const Image<float>& image, const shadow::ShadowBuffer& shadow, const LightModel& light,
                           const PixelTerms* terms = nullptr);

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
