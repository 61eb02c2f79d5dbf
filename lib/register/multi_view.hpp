#pragma once
// Registration of a model with all its images at once (umbra-register): per view the image shift that puts the
// model's boundaries on the image's edges (oriented-edge score over a window; RPC views refined at sub-pixel
// steps by re-rendering), then the one 3D translation of the model that explains those shifts best (weighted
// least squares over the views), with per-view disagreement and edge residuals before and after.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "core/image.hpp"
#include "geo/frame.hpp"
#include "io/views.hpp"
#include "mesh/mesh.hpp"

namespace umbra::registration {

// What the model's edges are taken to be: its geometric boundaries (outlines and creases), or its predicted
// shading's edges and its outlines (register/predicted_edges.hpp), which need the sun. Auto: shading for views
// whose sun is known (options.toward_sun, or the view's time in a georeferenced frame), geometry otherwise.
enum class EdgeModel { Auto, Geometric, Shading };

// When the common translation is held to the RPCs' stated bias (RPC00B's ERR_BIAS, or bias_sigma_m): a prior
// that the model's horizontal offset from where the RPCs put it is 0 with that standard deviation per axis.
enum class BiasPrior { WhenWeak, Always, Never };

// What a view's shift is searched by: the predicted shading correlated with the photo (register/
// shading_alignment.hpp), or the model's edges against the photo's gradient (register/edge_alignment.hpp). Auto:
// the shading where the sun is known (the edge model is shading), the edges otherwise.
enum class SearchScore { Auto, Edges, Shading };

struct MultiViewOptions {
  int radius = 20;                        // largest shift tried, pixels
  int max_refinements = 8;                // re-renderings of an RPC view's sub-pixel shift
  double refinement_tolerance_px = 0.05;  // the refinement has settled when an update is below this
  double max_refinement_step_px = 1.5;    // a refinement step beyond this has lost the peak: stop
  double max_refinement_total_px = 2;     // nor may the refinements move the search's answer further than this
  EdgeModel edges = EdgeModel::Auto;
  SearchScore search = SearchScore::Auto;
  double crease_deg = 25;  // geometric edges: faces meeting at a larger angle make a crease
  std::optional<Eigen::Vector3d> toward_sun;  // unit, in the scene's frame, for every view; else each view's time
  double weak_peak_ratio = 1.05;  // a best score less distinct than this from any shift 3 px away is weak evidence
  double weak_peak_z = 3;  // the shading search: a best score fewer standard errors than this above any 3 px away
  // Apply every view's shift and the translation even where the checks refuse them (poorly determined, or the
  // model matching its photo worse than with the cameras as given).
  bool force = false;
  BiasPrior bias_prior = BiasPrior::WhenWeak;
  std::optional<double> bias_sigma_m;  // the prior's sigma (frame units); else the mean ERR_BIAS of the RPC views
  // The residual renders cast only the band where the model's edges can be (the same report as full renders,
  // for a fraction of the rays); true casts every pixel of them: the bands' check.
  bool full_renders = false;
};

struct ViewShift {
  std::string name;
  Eigen::Vector2d shift_px{0, 0}, sigma_px{0, 0};
  double peak_ratio = 0, score_at_zero = 0, best_score = 0;
  double peak_z = 0;  // shading search: the best score's distance above the rival in standard errors
  int smoothing_px = 0;  // shading search: the smoothing whose peak stood out most (box half-width)
  int refinements = 0;
  double last_refinement_px = 0;
  bool refinement_settled = true;
  bool refinement_bounded = false;  // a refinement step or their total went past its bound: stopped there
  bool at_search_edge = false;  // the search's best shift lies on its window's edge: the true one may be beyond
  std::string edge_model;       // "shading" or "geometric": what the model's edges were
  std::string search;           // "shading" or "edges": what the shift was searched by
  // The check: how well the model matches the photo (match_measure: the predicted shading's NCC under a known
  // sun, else the oriented-edge score) with the camera as given, through the shifted camera (RPC views), and
  // with the model moved by the common translation.
  std::string match_measure;
  double match_before = 0, match_after_shift = 0, match_after_translation = 0;
  bool shift_applied = false;        // written to the views: else the view keeps its camera
  std::vector<std::string> refusals;  // why the shift was not applied
  Eigen::Vector2d applied_shift_px{0, 0};  // what was added to the view's image shift
  bool weak_peak = false;       // the peak ratio is below options.weak_peak_ratio
  std::vector<std::string> warnings;  // each also on stderr: a shift at the window's edge, a refinement unsettled
  Eigen::Matrix<double, 2, 3> jacobian;  // image motion of the model's centre per unit translation
  Eigen::Vector2d explained_px{0, 0};   // the part of the shift the common translation explains
  Eigen::Vector2d relative_px{0, 0};    // the rest: this view's own error (shift - explained)
  double disagreement_px = 0;
  // Edge residuals by boundary kind (all, creases, outlines) at the model as given, after the RPC shift, and
  // with the model moved by the common translation.
  nlohmann::json residuals_before, residuals_after_shift, residuals_after_translation;
};

struct MultiViewReport {
  Eigen::Vector3d model_translation{0, 0, 0};
  Eigen::Vector3d translation_sigma{0, 0, 0};  // per axis, from the views' sigmas (frame units)
  double condition = 0;  // of the translation's normal matrix: large when the views leave a direction free
  // The common translation (the absolute shift) rests on weak evidence: some view's peak is weak, or its edges
  // are geometric creases although the sun could be known. `absolute_warnings` says which.
  bool absolute_poorly_determined = false;
  std::vector<std::string> absolute_warnings;
  // The prior on the translation: applied or not, its sigma and where it came from, and the translation the
  // shifts alone give.
  bool translation_applied = false;  // --mesh-out moves the model by it; else the model is written as given
  std::vector<std::string> translation_refusals;
  bool bias_prior_applied = false;
  std::optional<double> bias_sigma;
  std::string bias_source;
  Eigen::Vector3d translation_without_prior{0, 0, 0};
  std::vector<ViewShift> views;
  nlohmann::json json() const;
};

struct MultiViewResult {
  MultiViewReport report;
  std::vector<io::View> views;  // RPC views with their image shift set where applied; central views as given
  mesh::TriangleMesh moved;     // the model moved by the common translation where applied, else as given
};

// The sun a view's edges are predicted under, or none (geometric edges): `toward_sun` for every view where given,
// else the view's time in a georeferenced frame. Auto without either gives none; Shading without either throws,
// naming what is missing.
std::optional<Eigen::Vector3d> sun_for_edges(const io::View& view, const std::optional<geo::Frame>& frame, EdgeModel edges,
                                             const std::optional<Eigen::Vector3d>& toward_sun);

// photos: grey, one per view, of the view's size. Throws when a view's size differs or the model's centre leaves
// a view.
MultiViewResult register_views(const std::vector<io::View>& views, const std::vector<Image<float>>& photos,
                               const mesh::TriangleMesh& mesh, const std::optional<geo::Frame>& frame,
                               const MultiViewOptions& options = {});

}  // namespace umbra::registration
