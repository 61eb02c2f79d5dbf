#include <catch2/catch.hpp>
#include <cmath>

#include "core/error.hpp"
#include "plan/flight_lines.hpp"

using namespace umbra;

namespace {

// Where a ground point images in a view (pixels), or nothing when outside it.
std::optional<Eigen::Vector2d> seen_at(const io::View& v, const Eigen::Vector3d& x) {
  const auto p = v.camera->project(v.cam_from_world * x);
  if (!p || p->x() < 0 || p->y() < 0 || p->x() > v.camera->width() || p->y() > v.camera->height()) return std::nullopt;
  return p;
}

}  // namespace

TEST_CASE("a survey block: the overlaps asked for, the rectangle covered, lines flown back and forth", "[plan]") {
  const camera::Camera cam(camera::Model::SimplePinhole, 600, 400, {500, 300, 200});
  plan::SurveyBlock b;
  b.min = {-100, -50};
  b.max = {100, 150};
  b.ground_z = 10;
  b.height = 250;  // footprint 300 x 200 m
  b.forward_overlap = 0.6;
  b.side_overlap = 0.3;
  const auto s = plan::survey_block("b", cam, b);
  CHECK(s.footprint_across == Approx(300));
  CHECK(s.footprint_along == Approx(200));
  CHECK(s.base == Approx(80));
  CHECK(s.line_spacing == Approx(210));
  CHECK(s.lines == 1);               // 200 m across fit in one 300 m footprint
  CHECK(s.exposures_per_line == 1);  // 200 m along: one 200 m footprint
  b.max = {400, 450};                // 500 x 500 m
  const auto big = plan::survey_block("b", cam, b);
  CHECK(big.lines == 2);              // 300 + 210 >= 500
  CHECK(big.exposures_per_line == 5);  // 200 + 4 x 80 >= 500
  REQUIRE(big.views.size() == 10);
  CHECK(big.views[0].name == "b-L01-0001");
  CHECK(big.views[9].name == "b-L02-0005");
  // Along a line, a ground point at the top edge's middle of one image is at 60 % of the next image's height.
  const auto& v0 = big.views[0];
  const Eigen::Vector3d c0 = camera_center(v0.cam_from_world);
  CHECK(c0.z() == Approx(260));
  const Eigen::Vector3d ahead = c0 + Eigen::Vector3d(0, 100, -250);  // the first image's top edge (heading north)
  REQUIRE(seen_at(v0, ahead));
  CHECK(seen_at(v0, ahead)->y() == Approx(0).margin(1e-6));  // up in the image is the flight direction
  CHECK(seen_at(big.views[1], ahead)->y() == Approx(0.4 * 400).margin(1e-6));
  // The second line is flown south: its first exposure is at the north end, turned by 180 degrees.
  const Eigen::Vector3d c5 = camera_center(big.views[5].cam_from_world);
  CHECK(c5.x() - c0.x() == Approx(210));
  CHECK(c5.y() == Approx(camera_center(big.views[4].cam_from_world).y()));
  CHECK(seen_at(big.views[5], c5 + Eigen::Vector3d(0, -100, -250))->y() == Approx(0).margin(1e-6));
  // Every point of the rectangle on the ground is in some image.
  for (double x = 0; x <= 400; x += 25)
    for (double y = -50; y <= 450; y += 25) {
      bool seen = false;
      for (const auto& v : big.views) seen = seen || seen_at(v, {x, y, 10}).has_value();
      CHECK(seen);
    }
  b.max = b.min;
  CHECK_THROWS_AS(plan::survey_block("b", cam, b), Error);
}
