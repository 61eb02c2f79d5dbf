// register_views on a synthetic town whose "photos" are shaded renders of the model moved by a known
// translation: the per-view shifts and the common translation come back.
#include <catch2/catch.hpp>

#include "register/multi_view.hpp"
#include "register/town_scene.hpp"

using namespace umbra;

using testing::pinhole_view;
using testing::shaded_photo;

TEST_CASE("register_views finds the translation that moved the model", "[register][slow]") {
  const mesh::TriangleMesh model = testing::town();
  const Eigen::Vector3d truth(0.12, -0.08, 0.1);
  mesh::TriangleMesh moved = model;
  for (auto& v : moved.vertices) v += truth;
  // Far and narrow, as satellites see a scene (umbra-register's use): a translation moves the whole image alike.
  const std::vector<io::View> views = {pinhole_view("a", {-140, -120, 100}), pinhole_view("b", {130, -130, 90}),
                                       pinhole_view("c", {20, 160, 120})};
  std::vector<Image<float>> photos;
  for (const auto& v : views) photos.push_back(shaded_photo(moved, v));
  registration::MultiViewOptions options;
  options.radius = 6;
  const auto result = registration::register_views(views, photos, model, std::nullopt, options);
  INFO("translation " << result.report.model_translation.transpose());
  CHECK((result.report.model_translation - truth).norm() < 0.03);
  for (const auto& v : result.report.views) {
    INFO(v.name << ": shift " << v.shift_px.transpose() << ", disagreement " << v.disagreement_px);
    CHECK(v.shift_px.norm() > 0.5);        // the motion shows in every view...
    CHECK(v.disagreement_px < 0.5);        // ...and the one translation explains it
  }
  // The residual renders cast only bands around the search render's boundaries: the report is that of full renders.
  registration::MultiViewOptions full = options;
  full.full_renders = true;
  CHECK(registration::register_views(views, photos, model, std::nullopt, full).report.json() == result.report.json());
  // The moved model registers with no shift left (to the translation's 0.016 error: 0.38 px in the nearest
  // view; the ground's outline, a real edge in these photos but the mesh's end, is not scored).
  const auto again = registration::register_views(views, photos, result.moved, std::nullopt, options);
  for (const auto& v : again.report.views) CHECK(v.shift_px.norm() < 0.45);
  CHECK(result.report.json()["views"].size() == 3);
  for (const auto& v : result.report.json()["views"]) {
    CHECK_FALSE(v["at_search_edge"].get<bool>());
    CHECK(v["warnings"].empty());
  }
}

TEST_CASE("register_views flags a best shift at the edge of its search window", "[register]") {
  const mesh::TriangleMesh model = testing::town();
  mesh::TriangleMesh moved = model;
  for (auto& v : moved.vertices) v += Eigen::Vector3d(0.12, -0.08, 0.1);  // as above: over a pixel
  const std::vector<io::View> views = {pinhole_view("a", {-140, -120, 100})};
  const std::vector<Image<float>> photos = {shaded_photo(moved, views[0])};
  registration::MultiViewOptions options;
  options.radius = 6;
  const auto wide = registration::register_views(views, photos, model, std::nullopt, options);
  INFO("shift in a window of 6 px: " << wide.report.views[0].shift_px.transpose());
  REQUIRE(wide.report.views[0].shift_px.cwiseAbs().maxCoeff() > 1.2);
  CHECK_FALSE(wide.report.views[0].at_search_edge);
  options.radius = 1;
  const auto narrow = registration::register_views(views, photos, model, std::nullopt, options);
  const auto j = narrow.report.json()["views"][0];
  INFO(j.dump());
  CHECK(j["at_search_edge"].get<bool>());
  REQUIRE(j["warnings"].size() == 1);
  CHECK_THAT(j["warnings"][0].get<std::string>(), Catch::Contains("edge of the search window (--radius 1)"));
}

TEST_CASE("register_views refuses photos of another size", "[register]") {
  const auto view = pinhole_view("a", {-14, -12, 10});
  CHECK_THROWS_WITH(registration::register_views({view}, {Image<float>(100, 100, 1, 0.f)}, testing::town(), std::nullopt),
                    Catch::Contains("100x100") && Catch::Contains("640x480"));
}
