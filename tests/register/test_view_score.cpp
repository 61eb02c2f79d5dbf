// score_view, the record of umbra-itembuf --register: a best shift on the search window's edge is flagged, and
// an NCC that correlates with nothing gives no shift.
#include <catch2/catch.hpp>

#include "register/view_score.hpp"
#include "register/town_scene.hpp"

using namespace umbra;

namespace {

struct Scored {
  nlohmann::json oriented, ncc;
};

Scored scores(const mesh::TriangleMesh& model, const io::View& view, const Image<float>& photo, int radius) {
  const raycast::Scene scene(model);
  const auto buffer = raycast::render_item_buffer(scene, *sensor::make_sensor(view, std::nullopt));
  const registration::BoundaryOptions base;
  registration::ViewScoreOptions options;
  options.radius = radius;
  Scored out;
  out.oriented = registration::score_view(buffer, model, photo, base, base, options);
  options.score = registration::Score::Ncc;
  out.ncc = registration::score_view(buffer, model, photo, base, base, options);
  return out;
}

}  // namespace

TEST_CASE("view score: a best shift on the window's edge is flagged, one inside it is not", "[register]") {
  const mesh::TriangleMesh model = testing::town();
  mesh::TriangleMesh moved = model;
  for (auto& v : moved.vertices) v += Eigen::Vector3d(0.12, -0.08, 0.1);  // over a pixel in this view
  const auto view = testing::pinhole_view("a", {-140, -120, 100});
  const Image<float> photo = testing::shaded_photo(moved, view);
  const auto wide = scores(model, view, photo, 6);
  for (const auto& j : {wide.oriented, wide.ncc}) {
    INFO(j.dump());
    REQUIRE(j["best_shift_px"].is_array());
    CHECK(std::max(std::abs(j["best_shift_px"][0].get<double>()), std::abs(j["best_shift_px"][1].get<double>())) > 1.2);
    CHECK_FALSE(j["at_search_edge"].get<bool>());
    CHECK(j["warnings"].empty());
  }
  const auto narrow = scores(model, view, photo, 1);
  for (const auto& j : {narrow.oriented, narrow.ncc}) {
    INFO(j.dump());
    CHECK(j["at_search_edge"].get<bool>());
    REQUIRE(j["warnings"].size() == 1);
    CHECK_THAT(j["warnings"][0].get<std::string>(), Catch::Contains("edge of the search window (--radius 1)"));
  }
}

TEST_CASE("view score: an NCC that matches nothing gives no shift", "[register]") {
  const mesh::TriangleMesh model = testing::town();
  const auto view = testing::pinhole_view("a", {-140, -120, 100});
  const Image<float> blank(640, 480, 1, 0.5f);  // a flat image (saturated, or the wrong file): no edge at all
  const auto s = scores(model, view, blank, 4);
  INFO(s.ncc.dump());
  CHECK(s.ncc["best_shift_px"].is_null());
  CHECK_FALSE(s.ncc["at_search_edge"].get<bool>());
  REQUIRE(s.ncc["warnings"].size() == 1);
  CHECK_THAT(s.ncc["warnings"][0].get<std::string>(), Catch::Contains("no shift is reported"));
}
