#pragma once
// Which real image gives the value of a scene point (paper section 2.3): the sources whose item buffer shows
// the point, each criterion switchable and weighted — priority (the real view direction closest to the new
// one), orientation (the most frontal view of the surface), neighbourhood (all 3x3 neighbours see the same
// point) — or a soft blend of the best few with unstructured-lumigraph weights (angle and resolution penalties,
// Buehler et al. 2001), which the paper does not have.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "synth/sources.hpp"

namespace umbra::synth {

enum class Visibility {
  Face,         // the paper's test: the source pixel shows the same face
  FaceOrDepth,  // or its depth agrees with the point's (meshes whose faces are smaller than a pixel)
};

// How a source is read at a point: at the point alone (the paper), or averaged over the new pixel's footprint
// mapped into the source, anisotropically (more taps along the axis the source sees finer than the new view:
// a grazing new view's ground, a distant view of a close photo). Point-read, a source finer than the new view
// aliases its texture; the taps integrate it as a camera's pixel does.
enum class TextureFilter { Point, Footprint };
TextureFilter parse_texture_filter(const std::string& name);  // "point", "footprint"; throws umbra::Error

struct SelectionOptions {
  bool priority = true;
  double priority_weight = 1;
  bool orientation = true;
  double orientation_weight = 1;
  bool neighbourhood = true;  // prefer source pixels whose 3x3 neighbours all pass the visibility test
  bool defaults = true;       // points no source sees get their face's mean (else: no information)
  int blend = 1;              // 1: the best source; n ≥ 2: blend of the n best
  double resolution_weight = 1;  // of the blend's resolution penalty
  Visibility visibility = Visibility::FaceOrDepth;
  double depth_tolerance = 0.005;  // relative to the range, for FaceOrDepth
  double tangential_deg = 75;      // views more oblique than this are flagged
  TextureFilter filter = TextureFilter::Footprint;
  double filter_width = 1;  // of the footprint filter, in new-view pixels (a box of one pixel)
  int max_taps = 8;         // of the footprint filter, per axis
};

enum MaskBit : std::uint8_t {
  kDefaultFilled = 1,        // the face's mean over the sources, no source sees the point
  kNeighbourhoodFailed = 2,  // the chosen source pixel has neighbours that see something else
  kTangential = 4,           // the chosen source sees the surface more obliquely than tangential_deg
  kNoInformation = 8,        // no model, or a face no source sees (global mean or background)
};

struct Candidate {
  int source = -1;
  Eigen::Vector2d pixel;
  double cos_priority = 0;     // between the directions toward the new view and toward the source
  double cos_orientation = 0;  // between the surface normal and the direction toward the source
  double resolution_penalty = 0;  // max(0, log(source footprint / new footprint)), across the sight lines
  double range = 0;               // from the source to the point
  // The neighbourhood test (9 lookups) is made only where it can change the choice: for a single source, on the
  // candidates in the order of their score until one passes (choose()).
  bool neighbourhood_tested = false;
  bool neighbourhood_ok = false;
};

constexpr int kMaxBlend = 8;

struct Choice {
  int count = 0;  // 0: no source sees the point
  std::uint8_t mask = 0;
  // The first `count` entries are set, the rest left as they are: a render makes a Choice for every sample.
  std::array<int, kMaxBlend> candidate;  // indices into the candidate list
  std::array<double, kMaxBlend> weight;  // sum to 1; the first is the largest
};

// A surface point a render textures: where, on which face, its normal (facing the new view), the direction
// toward the new view, the new view's pixel on the surface (per pixel step in x and y, the surface's move along
// two axes of its plane: the columns of view_footprint) and its size across the line of sight (scene units; NaN
// where the selection does not need them).
struct SurfacePoint {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  std::uint32_t face = 0;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ(), toward_view = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d axis_u = Eigen::Vector3d::UnitX(), axis_v = Eigen::Vector3d::UnitY();  // across the normal
  Eigen::Matrix2d view_footprint = Eigen::Matrix2d::Constant(NAN);
  double footprint = NAN;
};

// The point seen by `sensor` at `pixel` (range away along its sight line), with the surface's two axes and the
// sensor's footprint on them when `options` needs it.
SurfacePoint surface_point(const sensor::Sensor& sensor, const Eigen::Vector3d& x, std::uint32_t face,
                           const Eigen::Vector3d& normal, const Eigen::Vector3d& toward_view,
                           const Eigen::Vector2d& pixel, double range, const SelectionOptions& options);

constexpr int kLanes = 16;  // the points of one ray packet
using LaneCandidates = std::array<std::vector<Candidate>, kLanes>;

// The sources that see each of up to 16 points (those marked in `wanted`), appended to out[lane] in source
// order. Source by source: each sensor sees all the lanes in one call, then its item buffer is read for them.
void gather_candidates(const SourceSet& sources, const std::array<SurfacePoint, kLanes>& points,
                       const std::array<bool, kLanes>& wanted, const SelectionOptions& options, LaneCandidates& out);

// The source (or the blend) for the point on `face` that gave `candidates` (gather_candidates() with the same
// sources and options); makes the neighbourhood tests gather_candidates() left to it.
Choice choose(const SourceSet& sources, std::uint32_t face, std::vector<Candidate>& candidates,
              const SelectionOptions& options);

// The size of a sensor's pixel at x across its line of sight (scene units), from projecting x and a point beside it.
double pixel_footprint(const sensor::Sensor& sensor, const Eigen::Vector3d& x, const Eigen::Vector2d& pixel,
                       const Eigen::Vector3d& toward_sensor, double range);

// A candidate's value (channels of its source) under options.filter: the point's, or the mean over the taps of
// the new pixel's footprint in the source that still see the point's face. A source's pixel is already the
// mean over its own footprint: per side, the taps span only what the new footprint adds to it (the square
// root of the difference of the squared lengths), so a source no finer than the new view is read at the point.
void read_candidate(const Source& source, const Candidate& candidate, const SurfacePoint& point,
                    const SelectionOptions& options, Interpolation how, float* values);

}  // namespace umbra::synth
