#pragma once
// Registration by oriented edges: how strongly the photo's gradient, taken across each model boundary, responds
// along the model's boundaries, at every shift of the model in a window. Unlike a correlation over the whole
// footprint it ignores texture inside faces and edges of things the model does not have (shadows, buildings
// left out), as long as they do not run parallel to a model boundary close by.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/image.hpp"

namespace umbra::registration {

struct EdgeAlignment {
  double best_dx = 0, best_dy = 0;  // where the model's boundaries must move to meet the photo's edges (px)
  double score_at_zero = 0, best_score = 0;  // mean |gradient across the boundary|, in units of the photo's median
  double peak_ratio = 0;    // best score over the best score farther than 3 px from it: > 1.2 is a clear peak
  double sigma_dx = 0, sigma_dy = 0;  // from the peak's curvature and the spread of the edge responses (px)
  std::size_t edge_pixels = 0;
  int search_radius = 0;
};

// The photo's side of the alignment: the Sobel gradient of a lightly blurred grey photo, and its median
// magnitude as the unit of scores. Made once per photo, it serves a view's search, refinements and residuals.
struct PhotoGradient {
  Image<float> gx, gy;
  double unit = 1;        // median magnitude
  double saturation = 4;  // in units: a response counts up to this much
};
PhotoGradient photo_gradient(const Image<float>& photo);

// boundaries: the model's boundary map (non-zero on boundary pixels) seen through the camera; photo: grey.
EdgeAlignment align_edges(const Image<float>& photo, const Image<float>& boundaries, int radius);
EdgeAlignment align_edges(const PhotoGradient& photo, const Image<float>& boundaries, int radius);

// A best shift on the edge of a ±radius search window may have a better one beyond it: the warning to give
// (umbra-register's and umbra-itembuf --register's words), or none.
std::optional<std::string> search_edge_warning(double best_dx, double best_dy, int radius);

// How far the photo's edges lie from the model's boundaries: per boundary pixel, the offset along its normal
// (within ±reach px, sub-pixel) where the photo's gradient across it peaks.
struct EdgeResiduals {
  std::size_t edge_pixels = 0;   // boundary pixels with a clear normal
  std::size_t with_peak = 0;     // of those, how many have a photo edge within reach
  double median_abs_px = 0;      // median |offset| over those
  double within_1px = 0;         // fraction of them with |offset| <= 1 px
};
// min_strength: the least peak response (in median gradient magnitudes) that counts as an image edge.
EdgeResiduals edge_residuals(const Image<float>& photo, const Image<float>& boundaries, int reach = 5,
                             double min_strength = 2);
EdgeResiduals edge_residuals(const PhotoGradient& photo, const Image<float>& boundaries, int reach = 5,
                             double min_strength = 2);
// Several readings (reach, min_strength) of one boundary map: its boundary pixels are found once.
std::vector<EdgeResiduals> edge_residuals(const PhotoGradient& photo, const Image<float>& boundaries,
                                          const std::vector<std::pair<int, double>>& readings);

}  // namespace umbra::registration
