#pragma once
// Registration by the predicted image: the model's predicted shading under the known sun (an ambient term and
// the sun's δ·cosθ, cast shadows included: register/predicted_edges.hpp) against the photo, by the correlation
// of their gradients (signed: a face brighter than its neighbour must be brighter in the photo) over a window
// of shifts. Edges of a stereo DSM's shading are contours of its noise and sit where its smoothing put them,
// not where the photo's are; the shading's gradient, smooth or not, correlates with the photo's around the
// true shift with no such bias: noise adds to the score with either sign. Where the prediction is flat (open
// ground, unmodelled buildings on it) its gradient is zero and the photo's texture there counts for nothing,
// which an intensity correlation would let pull the model towards dark or bright ground.
#include <optional>
#include <string>

#include "core/image.hpp"

namespace umbra::registration {

struct ShadingAlignment {
  double best_dx = 0, best_dy = 0;  // where the prediction must move to meet the photo (px)
  // The gradients' correlation Σ ∇s·∇p / sqrt(Σ|∇s|² Σ|∇p|²) over the compared pixels.
  double score_at_zero = 0, best_score = 0;
  // The best score over the rival's: the best other local maximum at least 3 px away (a second candidate), or
  // without one the best shift on the window's edge.
  double peak_ratio = 0;
  // How far the best score stands above that rival, in standard errors of the difference: the per-pixel
  // differences summed over blocks of 16 x 16 px, blocks taken as independent (the blur and the shading's own
  // smoothness tie pixels together within a block, not across many). Below about 3 the peak is not distinct.
  double peak_z = 0;
  // The sub-pixel offset's standard error per axis, from the same block sums: the spread of the score's slope
  // at the peak over its curvature (px). A peak on the window's edge, or flat, has the window's radius.
  double sigma_dx = 0, sigma_dy = 0;
  bool at_window_edge = false;
  std::size_t pixels = 0;  // prediction pixels compared
  int levels = 1;          // image pyramid levels searched (a coarse search for wide windows)
  int smoothing = 0;       // the box half-width both images were smoothed with (three passes) before the gradients
};

// photo: grey, the prediction's size. prediction: NaN where there is no model. `left_out`, where given, marks
// prediction pixels not to compare (non-zero: the mesh's open border, where a DSM ends or had a hole). Pixels
// within the blurs' reach of no model are left out too (the prediction's blur reaches across the outline
// there). `smoothing`: a box half-width to smooth both images with (three passes) before their gradients; unset,
// the first of 0, 1, 2, 4 and 8 px after which the peak stands out less (peak_z): a model resolves nothing finer than its
// faces (a DSM's cells may be many pixels, and its noise is at that scale). Throws when fewer than 100 pixels
// are left to compare.
ShadingAlignment align_shading(const Image<float>& photo, const Image<float>& prediction, int radius,
                               const Image<std::uint8_t>* left_out = nullptr, std::optional<int> smoothing = std::nullopt);

// The gradients' correlation of the photo and the prediction at no shift (the registration's residual check),
// over the pixels align_shading compares.
double shading_match(const Image<float>& photo, const Image<float>& prediction, const Image<std::uint8_t>* left_out = nullptr,
                     int smoothing = 0);

}  // namespace umbra::registration
