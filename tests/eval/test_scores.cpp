#include <catch2/catch.hpp>
#include <cmath>

#include "core/error.hpp"
#include "eval/disparity_score.hpp"
#include "eval/dsm_score.hpp"
#include "eval/shadow_score.hpp"
#include "shadow/shadow_buffer.hpp"

using namespace umbra;

TEST_CASE("disparity score: end-point errors and bad-pixel rates per region, missing estimates apart", "[eval]") {
  // 10 x 10: rows 0-7 visible, rows 8-9 occluded; truth 20 px everywhere.
  Image<float> truth(10, 10, 1, 20), estimate(10, 10, 1, 20);
  Image<std::uint8_t> visibility(10, 10, 1, 1);
  for (int x = 0; x < 10; ++x) visibility.at(x, 8) = visibility.at(x, 9) = 2;
  visibility.at(0, 0) = 0;            // no model: not scored
  estimate.at(1, 0) = 21.5;           // 1.5 px: bad at 1 only
  estimate.at(2, 0) = 17.5;           // 2.5 px: bad at 1 and 2
  estimate.at(3, 0) = NAN;            // missing
  for (int x = 0; x < 10; ++x) estimate.at(x, 9) = 24;  // the occluded row 9 is 4 px off
  const auto s = eval::score_disparity(estimate, truth, visibility);
  CHECK(s.visible.pixels == 79);
  CHECK(s.visible.estimated == 78);
  CHECK(s.visible.mean_error == Approx(4.0 / 78));
  CHECK(s.visible.bad[0] == Approx(2.0 / 78));
  CHECK(s.visible.bad[1] == Approx(1.0 / 78));
  CHECK(s.visible.bad[2] == 0);
  CHECK(s.visible.bad_or_missing[2] == Approx(1.0 / 79));
  CHECK(s.occluded.pixels == 20);
  CHECK(s.occluded.mean_error == Approx(2.0));
  CHECK(s.occluded.bad[2] == Approx(0.5));
  CHECK(s.all.pixels == 99);
  CHECK(s.all.rms_error == Approx(std::sqrt((1.5 * 1.5 + 2.5 * 2.5 + 10 * 16) / 98)));
  CHECK(std::isnan(s.error.at(3, 0)));
  CHECK(s.error.at(2, 0) == Approx(2.5));
  CHECK_THROWS_AS(eval::score_disparity(Image<float>(9, 10, 1, 0), truth, visibility), Error);
}

TEST_CASE("DSM score: the registration finds the shift and offset put in, then MAE, RMSE, NMAD, completeness, "
          "per object", "[eval]") {
  // A sloping reference (a shift is visible) with a 10 m block (object 2) on ground (object 1).
  const int n = 60;
  Image<float> reference(n, n, 1, 0), estimate(n, n, 1, NAN);
  Image<std::uint32_t> objects(n, n, 1, 1);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      reference.at(i, j) = float(0.3 * i + 0.1 * j + ((i >= 20 && i < 35 && j >= 25 && j < 40) ? 10 : 0));
      if (i >= 20 && i < 35 && j >= 25 && j < 40) objects.at(i, j) = 2;
    }
  // The estimate is the reference seen 2 cells east and 1 north, 0.7 m high, with one cell in 20 off by 3 m.
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int ri = i - 2, rj = j + 1;
      if (ri < 0 || rj >= n) continue;
      estimate.at(i, j) = reference.at(ri, rj) + 0.7f + ((i + 3 * j) % 20 == 0 ? 3.0f : 0.0f);
    }
  eval::DsmScoreOptions o;
  const auto s = eval::score_dsm(reference, estimate, objects, o);
  CHECK(s.shift_x == 2);
  CHECK(s.shift_y == -1);
  CHECK(s.vertical_shift == Approx(0.7).margin(1e-5));
  // Reference cells the shifted estimate covers: columns 0..57, rows 1..59.
  const double covered = 58.0 * 59.0, all = double(n * n);
  CHECK(s.all.cells == std::size_t(n * n));
  CHECK(s.all.estimated == std::size_t(covered));
  CHECK(s.all.median_error == Approx(0).margin(1e-5));
  CHECK(s.all.nmad == Approx(0).margin(1e-5));
  CHECK(s.all.mae == Approx(3.0 / 20).margin(0.01));
  CHECK(s.all.rmse == Approx(std::sqrt(9.0 / 20)).margin(0.05));
  CHECK(s.all.completeness[1] == Approx(covered * 19 / 20 / all).margin(0.01));
  CHECK(s.all.completeness[2] == Approx(covered * 19 / 20 / all).margin(0.01));
  REQUIRE(s.per_object.count(2));
  CHECK(s.per_object.at(2).cells == 225);
  CHECK(s.unregistered.median_error == Approx(0.7 - 2 * 0.3 + 0.1).margin(1e-5));  // what the shift hides on the slope
  const auto none = eval::score_dsm(reference, estimate, objects, eval::DsmScoreOptions{0, false, {1}});
  CHECK(none.shift_x == 0);
  CHECK(none.vertical_shift == 0);
  CHECK(none.all.mae > 0.3);  // and the block's edges, two cells off
  CHECK_THROWS_AS(eval::score_dsm(reference, Image<float>(n, n, 1, NAN), objects, o), Error);
  CHECK_THROWS_AS(eval::score_dsm(reference, Image<float>(n, 5, 1, 0), objects, o), Error);
}

TEST_CASE("shadow score: IoU, precision, recall per object, cast and attached apart", "[eval]") {
  Image<std::uint8_t> truth(4, 2, 1, shadow::kLit), detected(4, 2, 1, 0);
  Image<std::uint32_t> objects(4, 2, 1, 1);
  truth.at(0, 0) = shadow::kCast;
  truth.at(1, 0) = shadow::kCast;
  truth.at(2, 0) = shadow::kAttached;
  truth.at(3, 1) = shadow::kNoModel;
  objects.at(2, 0) = objects.at(2, 1) = 2;
  detected.at(0, 0) = 255;  // found
  detected.at(2, 1) = 255;  // false alarm
  detected.at(3, 1) = 255;  // no model: ignored
  const auto s = eval::score_shadow(detected, truth, objects);
  CHECK(s.all.true_positive == 1);
  CHECK(s.all.false_positive == 1);
  CHECK(s.all.false_negative == 2);
  CHECK(s.all.true_negative == 3);
  CHECK(s.all.iou() == Approx(0.25));
  CHECK(s.all.precision() == Approx(0.5));
  CHECK(s.all.recall() == Approx(1.0 / 3));
  CHECK(s.recall_cast == Approx(0.5));
  CHECK(s.recall_attached == 0);
  CHECK(s.per_object.at(2).iou() == 0);
  CHECK(s.per_object.at(1).iou() == Approx(1.0 / 2));
  CHECK(s.map.at(0, 0) == 2);
  CHECK(s.map.at(2, 1) == 3);
  CHECK(s.map.at(1, 0) == 4);
  CHECK(s.map.at(3, 1) == 0);
  CHECK_THROWS_AS(eval::score_shadow(Image<std::uint8_t>(3, 2, 1, 0), truth, objects), Error);
}
