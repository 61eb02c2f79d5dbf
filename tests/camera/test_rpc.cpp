#include <catch2/catch.hpp>
#include <fstream>
#include <sstream>

#include "camera/rpc.hpp"
#include "core/error.hpp"
#include "io/views.hpp"
#include "test_data.hpp"

using namespace umbra;
using camera::GroundPoint;
using camera::RpcCamera;

namespace {

// A small RPC whose columns grow with longitude and rows fall with latitude, with mild cubic and rational terms.
std::string synthetic_geom(const std::string& extra = "", const std::string& drop = "") {
  std::ostringstream s;
  s << "type:  ossimRpcModel\npolynomial_format:  B\n";
  const double samp_num[20] = {0.01, 1.0, 0.02, 0.05, 0.001, 0, 0, 0.002, 0, 0, 0, 0.0005};
  const double line_num[20] = {-0.02, 0.03, -1.0, 0.04, 0, 0.001, 0, 0, 0.003, 0, 0, 0, 0, 0, 0.0004};
  const double den[20] = {1, 0.001, -0.002, 0.0005};
  for (int i = 0; i < 20; ++i) {
    char key[32];
    auto put = [&](const char* name, double v) {
      std::snprintf(key, sizeof key, "%s_coeff_%02d", name, i);
      s << key << ":  " << v << "\n";
    };
    put("samp_num", samp_num[i]);
    put("line_num", line_num[i]);
    put("samp_den", den[i]);
    put("line_den", den[i]);
  }
  s << "line_off:  500\nline_scale:  500\nsamp_off:  600\nsamp_scale:  600\nlat_off:  45.0\nlat_scale:  0.01\n"
       "long_off:  7.0\nlong_scale:  0.015\nheight_off:  300\nheight_scale:  400\n"
    << extra;
  std::string text = s.str();
  if (!drop.empty()) {
    const auto at = text.find("\n" + drop + ":");
    if (at != std::string::npos) text.erase(at + 1, text.find('\n', at + 1) - at);
  }
  return text;
}

std::string write(const std::string& name, const std::string& text) {
  const auto path = scratch_dir("rpc_" + name) / (name + ".geom");
  std::ofstream(path) << text;
  return path.string();
}

void round_trips(const RpcCamera& rpc, double& worst, int& failures, int& checked) {
  for (int j = 0; j <= 20; ++j)
    for (int i = 0; i <= 20; ++i)
      for (int k = 0; k <= 4; ++k) {
        const Eigen::Vector2d pixel(rpc.width() * i / 20.0, rpc.height() * j / 20.0);
        const double h = rpc.min_height() + (rpc.max_height() - rpc.min_height()) * k / 4.0;
        const auto ground = rpc.localize(pixel, h);
        ++checked;
        if (!ground) {
          ++failures;
          continue;
        }
        const auto back = rpc.project(ground->ground);
        REQUIRE(back);
        worst = std::max(worst, (back->pixel - pixel).norm());
      }
}

}  // namespace

TEST_CASE("RPC: synthetic model round trips and validity", "[camera][rpc]") {
  const RpcCamera rpc(camera::read_ossim_geom(write("synthetic", synthetic_geom())), 1200, 1000);
  double worst = 0;
  int failures = 0, checked = 0;
  round_trips(rpc, worst, failures, checked);
  CHECK(failures == 0);
  CHECK(worst < 1e-6);
  // The centre of the box maps to the offsets (plus the half-pixel of the convention).
  const auto centre = rpc.project({7.0, 45.0, 300});
  REQUIRE(centre);
  CHECK(centre->pixel.x() == Approx(600 + 0.01 * 600 + 0.5));
  CHECK(centre->validity == camera::RpcValidity::Inside);
  // Slightly outside the fitted box: computed but flagged; far outside: refused.
  const auto outside = rpc.project({7.0 + 1.5 * 0.015, 45.0, 300});
  REQUIRE(outside);
  CHECK(outside->validity == camera::RpcValidity::Outside);
  CHECK_FALSE(rpc.project({8.0, 45.0, 300}));
  CHECK_FALSE(rpc.project({7.0, 45.0, 5000}));
  CHECK_FALSE(rpc.localize({600, 500}, 5000));
  CHECK_FALSE(rpc.localize({1e7, 500}, 300));
}

TEST_CASE("RPC: fine pixels far from Greenwich still localize: the tolerance meets the floor of double degrees",
          "[camera][rpc]") {
  // 0.25 µdeg (3 cm) a pixel at longitude 120: one unit in the last place of the longitude moves the projection
  // by about 1e-7 px, far above the default tolerance of 1e-9 px, which Newton then could never meet.
  std::string geom = synthetic_geom();
  for (const auto& [key, value] : {std::pair{"lat_scale", "0.0001"}, {"long_off", "120.0"}, {"long_scale", "0.00015"}}) {
    const auto at = geom.find(std::string("\n") + key + ":");
    REQUIRE(at != std::string::npos);
    geom.replace(at + 1, geom.find('\n', at + 1) - at - 1, std::string(key) + ":  " + value);
  }
  const RpcCamera rpc(camera::read_ossim_geom(write("fine", geom)), 1200, 1000);
  double worst = 0;
  int failures = 0, checked = 0;
  round_trips(rpc, worst, failures, checked);
  CHECK(failures == 0);
  CHECK(worst < 1e-5);
  // A tolerance that was met before is met as it was: the synthetic model's own round trips stay below 1e-9 px.
  const RpcCamera coarse(camera::read_ossim_geom(write("coarse", synthetic_geom())), 1200, 1000);
  const auto l = coarse.localize({600.3, 500.7}, 300);
  REQUIRE(l);
  CHECK(l->residual_px < 1e-9);
}

TEST_CASE("RPC: localizing from a neighbour's answer gives the same point in fewer iterations", "[camera][rpc]") {
  const RpcCamera rpc(camera::read_ossim_geom(write("warm", synthetic_geom())), 1200, 1000);
  int from_centre = 0, from_neighbour = 0, checked = 0;
  for (int j = 0; j <= 10; ++j)
    for (int i = 0; i <= 10; ++i) {
      const Eigen::Vector2d pixel(120.0 * i + 3.3, 100.0 * j + 7.1);
      const auto cold = rpc.localize(pixel, 450);
      REQUIRE(cold);
      // The start a sensor interpolates from its grid: the answer 16 px away.
      const auto neighbour = rpc.localize(pixel + Eigen::Vector2d(16, -16), 450);
      REQUIRE(neighbour);
      const auto warm = rpc.localize_from({neighbour->ground.lon_deg, neighbour->ground.lat_deg}, pixel, 450);
      REQUIRE(warm);
      CHECK(std::abs(warm->ground.lon_deg - cold->ground.lon_deg) < 1e-12);
      CHECK(std::abs(warm->ground.lat_deg - cold->ground.lat_deg) < 1e-12);
      CHECK(warm->residual_px < 1e-9);
      from_centre += cold->iterations, from_neighbour += warm->iterations, ++checked;
    }
  CHECK(from_neighbour < from_centre);
  CHECK_FALSE(rpc.localize_from({NAN, 45.0}, {600, 500}, 450));
}

TEST_CASE("RPC: coefficients for the image's own pixels fold in the crop and a shift", "[camera][rpc]") {
  const auto coefficients = camera::read_ossim_geom(write("crop", synthetic_geom()));
  const RpcCamera crop(coefficients, 300, 200, {250, 100});
  const Eigen::Vector2d shift(1.25, -2.5);
  const RpcCamera own(crop.image_coefficients(shift), 300, 200);  // no crop left, pixel centres at integers
  for (const GroundPoint g : {GroundPoint{7.001, 45.002, 300}, GroundPoint{6.995, 44.999, 100}}) {
    const auto a = crop.project(g), b = own.project(g);
    REQUIRE(a);
    REQUIRE(b);
    CHECK((b->pixel - (a->pixel + shift)).norm() < 1e-9);
  }
}

TEST_CASE("RPC: bad keyword lists", "[camera][rpc]") {
  CHECK_THROWS_WITH(camera::read_ossim_geom(write("missing", synthetic_geom("", "samp_den_coeff_07"))),
                    Catch::Contains("samp_den_coeff_07") && Catch::Contains("missing"));
  CHECK_THROWS_WITH(camera::read_ossim_geom(write("extra", synthetic_geom("line_num_coeff_20:  1\n"))),
                    Catch::Contains("line_num_coeff_20"));
  CHECK_THROWS_WITH(camera::read_ossim_geom(write("nan", synthetic_geom("", "lat_scale") + "lat_scale:  abc\n")),
                    Catch::Contains("lat_scale") && Catch::Contains("abc"));
  CHECK_THROWS_WITH(camera::read_ossim_geom(write("zero", synthetic_geom("", "height_scale") + "height_scale:  0\n")),
                    Catch::Contains("height_scale"));
  CHECK_THROWS_WITH(camera::read_ossim_geom(write("repeat", synthetic_geom("lat_off:  1\n"))), Catch::Contains("repeated"));
  CHECK_THROWS_WITH(camera::read_ossim_geom(write("format", "polynomial_format:  A\n" + synthetic_geom())),
                    Catch::Contains("polynomial_format"));
  CHECK_THROWS_WITH(camera::read_ossim_geom("/nonexistent/x.geom"), Catch::Contains("x.geom"));
}

TEST_CASE("RPC: the stated errors (bias_error, rand_error) are read and kept in views files", "[camera][rpc]") {
  const auto stated = camera::read_ossim_geom(write("stated", synthetic_geom("bias_error:  2.5\nrand_error:  0.3\n")));
  CHECK(stated.err_bias_m == 2.5);
  CHECK(stated.err_rand_m == 0.3);
  // OSSIM writes 0 where nothing is stated, GDAL -1: neither is a statement.
  CHECK_FALSE(camera::read_ossim_geom(write("unstated", synthetic_geom("bias_error:  0\n"))).bias_stated());
  CHECK_FALSE(camera::read_ossim_geom(write("absent", synthetic_geom())).bias_stated());
  CHECK_THROWS_WITH(camera::read_ossim_geom(write("absurd", synthetic_geom("bias_error:  1e9\n"))), Catch::Contains("err_bias"));
  io::View view;
  view.name = "a";
  view.rpc = RpcCamera(stated, 1200, 1000);
  const io::View back = io::view_from_json(io::view_to_json(view), "views.jsonl");
  REQUIRE(back.rpc);
  CHECK(back.rpc->coefficients().err_bias_m == 2.5);
  CHECK(back.rpc->coefficients().err_rand_m == 0.3);
}

TEST_CASE("RPC: Giza crops round trip over the image and the height range", "[camera][rpc][data]") {
  REQUIRE_DATA("giza/img1.geom");
  // Sizes and crop offsets as gdalinfo reports them (the TIFF's ModelTransformation origin).
  struct Crop { const char* name; int width, height; Eigen::Vector2d offset; };
  for (const Crop& crop : {Crop{"giza/img1.geom", 800, 801, {20500, 5000}}, Crop{"giza/img2.geom", 795, 801, {20501, 5476}}}) {
    const char* name = crop.name;
    const RpcCamera rpc(camera::read_ossim_geom(data_path(name)), crop.width, crop.height, crop.offset);
    double worst = 0;
    int failures = 0, checked = 0;
    round_trips(rpc, worst, failures, checked);
    CAPTURE(name, worst, checked);
    CHECK(failures == 0);
    CHECK(worst < 1e-4);
    // The pyramid's apex (about 60 m + 138.5 m above the ellipsoid) lands in the crop, a few tens of px off-centre.
    const auto apex = rpc.project({31.13417, 29.97917, 60 + 138.5});
    REQUIRE(apex);
    CHECK(apex->validity == camera::RpcValidity::Inside);
    CHECK(apex->pixel.x() > 100);
    CHECK(apex->pixel.x() < 700);
    CHECK(apex->pixel.y() > 100);
    CHECK(apex->pixel.y() < 700);
  }
}

TEST_CASE("RPC: the two Giza views triangulate ground points back to themselves", "[camera][rpc][data]") {
  REQUIRE_DATA("giza/img1.geom");
  const RpcCamera one(camera::read_ossim_geom(data_path("giza/img1.geom")), 800, 801, {20500, 5000});
  const RpcCamera two(camera::read_ossim_geom(data_path("giza/img2.geom")), 795, 801, {20501, 5476});
  for (const GroundPoint truth : {GroundPoint{31.1342, 29.9792, 198.5}, GroundPoint{31.1300, 29.9770, 60},
                                  GroundPoint{31.1370, 29.9810, 120}}) {
    const auto p1 = one.project(truth), p2 = two.project(truth);
    REQUIRE(p1);
    REQUIRE(p2);
    // Height where the ray of p1 meets view 2 at p2: secant on the row/column disagreement along the ray.
    auto mismatch = [&](double h) {
      const auto g = one.localize(p1->pixel, h);
      REQUIRE(g);
      const auto q = two.project(g->ground);
      REQUIRE(q);
      const Eigen::Vector2d d = q->pixel - p2->pixel;
      return std::pair{g->ground, d};
    };
    double h0 = 0, h1 = 250;
    auto [g0, d0] = mismatch(h0);
    auto [g1, d1] = mismatch(h1);
    const Eigen::Vector2d along = (d1 - d0).normalized();
    double f0 = d0.dot(along), f1 = d1.dot(along);
    for (int i = 0; i < 30 && std::abs(f1) > 1e-9; ++i) {
      const double h2 = h1 - f1 * (h1 - h0) / (f1 - f0);
      h0 = h1;
      f0 = f1;
      h1 = h2;
      std::tie(g1, d1) = mismatch(h1);
      f1 = d1.dot(along);
    }
    CHECK(h1 == Approx(truth.height_m).margin(1e-3));
    CHECK(g1.lon_deg == Approx(truth.lon_deg).margin(1e-8));
    CHECK(g1.lat_deg == Approx(truth.lat_deg).margin(1e-8));
    CHECK(d1.norm() < 1e-4);  // the two rays meet: the views agree
  }
}
