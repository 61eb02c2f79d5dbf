// Registration on a terraced surface under a low sun, the case where geometric creases mislead: the foot of each
// riser turned away from the sun lies inside the riser's own cast shadow, so the image's edge there is where the
// shadow ends, not the slope break. Edges from the predicted shading put the model's edges where the image has
// them.
#include <catch2/catch.hpp>

#include <cmath>

#include "dsm/grid_mesh.hpp"
#include "mesh/shapes.hpp"
#include "register/edges.hpp"
#include "register/multi_view.hpp"
#include "register/predicted_edges.hpp"
#include "register/town_scene.hpp"
#include "register/view_score.hpp"
#include "shadow/shadow_buffer.hpp"

using namespace umbra;

namespace {

// A terraced hill: rings 3 m wide and risers 0.4 m high over 0.5 m around a top near the middle, on 40 x 40 m
// (beyond what the views see, as a DSM fills a satellite image: no outline to hold on to); 0.125 m cells. The
// rings turn every way, so every direction of a shift shows.
constexpr double kCell = 0.125;
constexpr int kCells = 320;
Image<float> terrace_heights() {
  Image<float> heights(kCells, kCells, 1);
  for (int j = 0; j < kCells; ++j)
    for (int i = 0; i < kCells; ++i) {
      const double x = -20 + (i + 0.5) * kCell, y = 20 - (j + 0.5) * kCell;  // rows run south
      const double u = 30 - std::hypot(x - 1.3, y - 2.1);                    // rises inwards
      const double period = 3.0, riser = 0.5, phase = std::fmod(u, period);
      heights.at(i, j) = float(0.4 * (std::floor(u / period) + std::clamp((phase - (period - riser)) / riser, 0.0, 1.0)));
    }
  return heights;
}

mesh::TriangleMesh mesh_of(const Image<float>& heights) {
  const auto grid = dsm::triangulate_grid(heights, INFINITY);
  mesh::TriangleMesh m;
  for (const auto& p : grid.points) m.vertices.emplace_back(-20 + p.x() * kCell, 20 - p.y() * kCell, p.z());
  m.faces = grid.faces;
  m.object_ids.assign(m.faces.size(), 0);
  m.source_faces = grid.face_cells;
  return m;
}

// `rounding`: passes of a [1 4 6 4 1] blur over the heights, as a stereo DSM rounds every break.
mesh::TriangleMesh terraces(int rounding = 0) { return mesh_of(registration::blur(terrace_heights(), rounding)); }

// The terraces as a stereo pipeline's DSM of them, its cells about the images' pixels (s2p's 0.5 m from
// 0.5-0.7 m Pleiades pixels; here 0.125 m cells from about 0.06 m pixels): breaks smoothed (two passes of the
// [1 4 6 4 1] blur, sigma 1.4 cells), noise as matching windows make it (0.2 m per cell blurred over a few cells:
// 0.05 m, an eighth of a riser, correlated over about 2 cells), and 12 holes where matching failed (disks of 1
// to 3 m), left open as a DSM leaves them.
mesh::TriangleMesh stereo_dsm_of_terraces() {
  Image<float> heights = registration::blur(terrace_heights(), 2);
  std::uint32_t state = 7;
  auto uniform = [&] {
    state = state * 1664525u + 1013904223u;
    return double(state >> 8) / double(1u << 24);
  };
  Image<float> noise(kCells, kCells, 1);
  for (float& v : noise.pixels) v = float(0.2 * std::sqrt(-2 * std::log(std::max(uniform(), 1e-12))) * std::cos(2 * M_PI * uniform()));
  noise = registration::blur(noise, 2);
  for (std::size_t i = 0; i < heights.pixels.size(); ++i) heights.pixels[i] += noise.pixels[i];
  for (int hole = 0; hole < 12; ++hole) {
    const double cx = uniform() * kCells, cy = uniform() * kCells, r = (1 + 2 * uniform()) / kCell;
    for (int j = 0; j < kCells; ++j)
      for (int i = 0; i < kCells; ++i)
        if (std::hypot(i + 0.5 - cx, j + 0.5 - cy) < r) heights.at(i, j) = NAN;
  }
  return mesh_of(heights);
}

// The photo: Lambertian under the sun with cast shadows, a little texture, and the blur of a real sensor's
// point spread (about 1.4 px), which lets an edge pull a score from a few pixels away.
Image<float> sunlit_photo(const mesh::TriangleMesh& mesh, const io::View& view, const Eigen::Vector3d& sun) {
  const raycast::Scene scene(mesh);
  const auto sb = shadow::render_shadow_buffer(scene, *sensor::make_sensor(view, std::nullopt), sun);
  Image<float> photo(sb.delta_cos.width, sb.delta_cos.height, 1, 0.05f);
  std::uint32_t state = 11;
  for (std::size_t i = 0; i < photo.pixels.size(); ++i) {
    state = state * 1664525u + 1013904223u;
    const float texture = 0.97f + 0.06f * float(state >> 8) / float(1u << 24);
    if (sb.mask.pixels[i] != shadow::kNoModel) photo.pixels[i] = texture * (0.2f + 0.8f * sb.delta_cos.pixels[i]);
  }
  return registration::blur(photo, 2);
}

}  // namespace

TEST_CASE("terraces under a low sun: shading edges register a DSM whose breaks are rounded", "[register][slow]") {
  const mesh::TriangleMesh surface = terraces();  // what the images show
  // From the north, 36 degrees up, just below the risers' 38.7: those facing away are in their own shadow, which
  // reaches a little past their foot.
  const Eigen::Vector3d sun = Eigen::Vector3d(0.2, 0.784, 0.588).normalized();
  const std::vector<io::View> views = {testing::pinhole_view("a", {-140, -120, 100}),
                                       testing::pinhole_view("b", {130, -130, 90}),
                                       testing::pinhole_view("c", {20, 160, 120})};
  registration::MultiViewOptions options;
  options.radius = 8;
  options.toward_sun = sun;
  for (const int rounding : {0, 2}) {
    const mesh::TriangleMesh model = terraces(rounding);  // 2: what a stereo DSM of it gives, the breaks rounded
    for (const Eigen::Vector3d& truth : {Eigen::Vector3d(0.12, -0.08, 0.1), Eigen::Vector3d(0, 0, 0)}) {
      if (rounding == 0 && truth.isZero()) continue;  // the exact model once is enough
      mesh::TriangleMesh moved = surface;
      for (auto& v : moved.vertices) v += truth;
      std::vector<Image<float>> photos;
      for (const auto& v : views) photos.push_back(sunlit_photo(moved, v, sun));
      options.edges = registration::EdgeModel::Shading;
      const auto shading = registration::register_views(views, photos, model, std::nullopt, options);
      const double error = (shading.report.model_translation - truth).norm();
      INFO("rounding " << rounding << ", truth " << truth.transpose() << ": "
                       << shading.report.model_translation.transpose() << " (error " << error << ")");
      CHECK(error < 0.015);  // half a pixel of these views
      for (const auto& v : shading.report.views) {
        CHECK(v.edge_model == "shading");
        CHECK(v.disagreement_px < 0.5);
      }
      options.edges = registration::EdgeModel::Geometric;
      if (rounding > 0 && !truth.isZero()) {
        // No fold of the rounded surface reaches the crease angle: geometry has nothing to register.
        CHECK_THROWS_WITH(registration::register_views(views, photos, model, std::nullopt, options),
                          Catch::Contains("boundary pixels"));
      } else if (rounding == 0) {
        const auto geometric = registration::register_views(views, photos, model, std::nullopt, options);
        CHECK((geometric.report.model_translation - truth).norm() < 0.015);
      }
    }
  }
}

TEST_CASE("a stereo DSM (breaks smoothed, noisy, holed) registers by its shading; its edges are refused",
          "[register]") {
  const mesh::TriangleMesh surface = terraces();
  const mesh::TriangleMesh model = stereo_dsm_of_terraces();
  const Eigen::Vector3d sun = Eigen::Vector3d(0.2, 0.784, 0.588).normalized();
  const std::vector<io::View> views = {testing::pinhole_view("a", {-140, -120, 100}),
                                       testing::pinhole_view("b", {130, -130, 90}),
                                       testing::pinhole_view("c", {20, 160, 120})};
  const Eigen::Vector3d truth(0.12, -0.08, 0.1);  // 3-4 px in these views
  mesh::TriangleMesh moved = surface;
  for (auto& v : moved.vertices) v += truth;
  std::vector<Image<float>> photos;
  for (const auto& v : views) photos.push_back(sunlit_photo(moved, v, sun));
  registration::MultiViewOptions options;
  options.radius = 8;
  options.toward_sun = sun;
  const auto shading = registration::register_views(views, photos, model, std::nullopt, options);
  const double error = (shading.report.model_translation - truth).norm();
  INFO("translation " << shading.report.model_translation.transpose() << " (error " << error << ")");
  // A pixel of these views is about 0.03 m: 0.014 m (half a pixel) measured, where the exact terraces give
  // 0.003 m; the noise and the smoothing cost the rest.
  CHECK(error < 0.02);
  CHECK(shading.report.translation_applied);
  for (const auto& v : shading.report.views) {
    INFO(v.name << ": shift " << v.shift_px.transpose() << ", z " << v.peak_z << ", disagreement " << v.disagreement_px);
    CHECK(v.search == "shading");
    CHECK_FALSE(v.weak_peak);
    CHECK(v.disagreement_px < 0.5);
    CHECK(v.match_after_translation > v.match_before);
  }
  // The moved model's every vertex is the given one moved by the translation.
  CHECK((shading.moved.vertices[0] - model.vertices[0] - shading.report.model_translation).norm() < 1e-9);
  // The predicted shading's edges on the same model (contours of its noise, and its holes' rims): a weaker
  // peak and a larger error (0.021 m measured), flagged and not applied; the model is written as given.
  options.search = registration::SearchScore::Edges;
  const auto edges = registration::register_views(views, photos, model, std::nullopt, options);
  INFO("edges: translation " << edges.report.model_translation.transpose());
  CHECK((edges.report.model_translation - truth).norm() > error);
  CHECK(edges.report.absolute_poorly_determined);
  CHECK_FALSE(edges.report.translation_applied);
  CHECK((edges.moved.vertices[0] - model.vertices[0]).norm() == 0);
}

TEST_CASE("a pyramid under a low sun: a barely distinct peak leaves the absolute shift poorly determined, and the "
          "report says so", "[register][slow]") {
  mesh::PyramidShape shape;
  shape.side = 12;
  shape.height = 7;
  shape.slope_deg = 52;
  shape.ground = 60;
  const mesh::TriangleMesh model = mesh::make_pyramid(shape).mesh;
  const Eigen::Vector3d sun = Eigen::Vector3d(0.85, -0.3, 0.45).normalized();  // east-south-east, 26 degrees up
  const std::vector<io::View> views = {testing::pinhole_view("a", {-140, -120, 100}),
                                       testing::pinhole_view("b", {130, -130, 90}),
                                       testing::pinhole_view("c", {20, 160, 120})};
  std::vector<Image<float>> photos;
  for (const auto& v : views) photos.push_back(sunlit_photo(model, v, sun));
  registration::MultiViewOptions options;
  options.radius = 8;
  options.toward_sun = sun;
  options.edges = registration::EdgeModel::Shading;
  const auto shading = registration::register_views(views, photos, model, std::nullopt, options);
  options.edges = registration::EdgeModel::Geometric;
  const auto geometric = registration::register_views(views, photos, model, std::nullopt, options);
  // One object on flat ground, a few long edges and the shadow's: the score's peak is barely distinct (1.005 to
  // 1.04 over shifts 3 px away) and the views disagree by most of a pixel. The report must say so.
  for (const auto* result : {&shading, &geometric}) {
    INFO("translation " << result->report.model_translation.transpose());
    CHECK(result->report.model_translation.norm() < 0.05);
    CHECK(result->report.absolute_poorly_determined);
    CHECK_FALSE(result->report.absolute_warnings.empty());
    const auto j = result->report.json();
    CHECK(j["absolute_poorly_determined"].get<bool>());
    CHECK(j["views"][0].contains("relative_shift_px"));
    // Pinhole views state no bias: nothing to hold the translation to, and the report says so.
    CHECK_FALSE(j["bias_prior"]["applied"].get<bool>());
    CHECK(j["absolute_warnings"].dump().find("no stated bias") != std::string::npos);
  }
  // With a stated bias the translation is held to it: its horizontal part shrinks by the prior's weight, and the
  // shifts' own translation is kept in the report.
  options.edges = registration::EdgeModel::Shading;
  mesh::TriangleMesh moved = model;
  const Eigen::Vector3d truth(0.1, -0.07, 0.02);  // 2-3 px: inside the search window
  for (auto& v : moved.vertices) v += truth;
  std::vector<Image<float>> moved_photos;
  for (const auto& v : views) moved_photos.push_back(sunlit_photo(moved, v, sun));
  const auto free = registration::register_views(views, moved_photos, model, std::nullopt, options);
  // The shading search finds each view's shift to about 0.1 px here (0.004 m): a prior of 0.001 m outweighs
  // the views and holds the translation near 0.
  options.bias_sigma_m = 0.001;
  options.bias_prior = registration::BiasPrior::Always;
  const auto held = registration::register_views(views, moved_photos, model, std::nullopt, options);
  options.bias_prior = registration::BiasPrior::Never;
  const auto never = registration::register_views(views, moved_photos, model, std::nullopt, options);
  INFO("free " << free.report.model_translation.transpose() << ", held " << held.report.model_translation.transpose());
  CHECK((free.report.model_translation - truth).head<2>().norm() < 0.05);
  REQUIRE(held.report.bias_prior_applied);
  CHECK(held.report.model_translation.head<2>().norm() < 0.3 * free.report.model_translation.head<2>().norm());
  CHECK(held.report.translation_without_prior.isApprox(free.report.model_translation, 1e-9));
  CHECK_FALSE(never.report.bias_prior_applied);
  CHECK(never.report.model_translation.isApprox(free.report.model_translation, 1e-9));
  CHECK(held.report.json()["bias_prior"]["source"] == "given");
}

TEST_CASE("predicted edges: the shadow's end is an edge, a break lit alike on both sides is not", "[register]") {
  const mesh::TriangleMesh model = terraces();
  const raycast::Scene scene(model);
  const io::View view = testing::pinhole_view("a", {0, -150, 120});
  const auto s = sensor::make_sensor(view, std::nullopt);
  const auto buffer = raycast::render_item_buffer(scene, *s);
  const Eigen::Vector3d low = Eigen::Vector3d(0.0, 0.85, 0.5).normalized(), high(0, 0, 1);
  const auto under_low = registration::predicted_edges(scene, model, *s, buffer, low);
  const auto under_high = registration::predicted_edges(scene, model, *s, buffer, high);
  CHECK(under_low.shading_edge_pixels > 0);
  // A high sun lights flats alike and risers a little less: fewer edges than the low sun's shadows make.
  CHECK(under_high.shading_edge_pixels < under_low.shading_edge_pixels);
  CHECK(under_low.outline_pixels == under_high.outline_pixels);
}

TEST_CASE("one view's check (umbra-itembuf --register) on predicted edges finds a known image shift", "[register]") {
  const mesh::TriangleMesh model = terraces(2);  // breaks rounded: no crease reaches the crease angle
  const raycast::Scene scene(model);
  const Eigen::Vector3d sun = Eigen::Vector3d(0.2, 0.784, 0.588).normalized();
  const io::View view = testing::pinhole_view("a", {-140, -120, 100});
  const auto s = sensor::make_sensor(view, std::nullopt);
  const auto buffer = raycast::render_item_buffer(scene, *s);
  // The photo moved 2 px right and 1 px up against the model's pixels.
  const Image<float> at_model = sunlit_photo(model, view, sun);
  Image<float> photo(at_model.width, at_model.height, 1, 0.05f);
  for (int y = 0; y < photo.height; ++y)
    for (int x = 0; x < photo.width; ++x)
      if (x - 2 >= 0 && y + 1 < photo.height) photo.at(x, y) = at_model.at(x - 2, y + 1);
  const auto edges = registration::predicted_edges(scene, model, *s, buffer, sun).boundaries;
  for (const auto score : {registration::Score::Oriented, registration::Score::Ncc}) {
    registration::ViewScoreOptions options;
    options.score = score;
    options.radius = 5;
    const auto j = registration::score_view_on_edges(buffer, photo, edges, options);
    INFO(j.dump());
    CHECK(j["edge_model"] == "shading");
    CHECK(j["best_shift_px"][0].get<double>() == Approx(2).margin(0.35));
    CHECK(j["best_shift_px"][1].get<double>() == Approx(-1).margin(0.35));
    CHECK_FALSE(j["at_search_edge"].get<bool>());
  }
  Image<float> wrong_size(10, 10, 1, 0.f);
  CHECK_THROWS(registration::score_view_on_edges(buffer, photo, wrong_size, {}));
}
