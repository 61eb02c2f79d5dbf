#include <catch2/catch.hpp>

#include "core/error.hpp"
#include "light/light.hpp"

using namespace umbra;

namespace {

light::SamplePair pair(double sun, double shade) {
  light::SamplePair p;
  p.sun = {sun};
  p.shade = {shade};
  return p;
}

// A shadow buffer and an image made from a known light: lit pixels A·(a + b·cos), shady u + v·A.
struct Scene {
  shadow::ShadowBuffer buffer;
  Image<float> image, truth;
};

Scene synthetic(double a, double b, double u, double v, double cos_theta) {
  Scene s;
  const int w = 40, h = 30;
  s.buffer.delta_cos = Image<float>(w, h, 1, float(cos_theta));
  s.buffer.cos_incidence = s.buffer.delta_cos;
  s.buffer.cos_up = Image<float>(w, h, 1, 1.f);
  s.buffer.mask = Image<std::uint8_t>(w, h, 1, shadow::kLit);
  s.image = Image<float>(w, h, 1);
  s.truth = Image<float>(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double albedo = 100 + 10 * x + 3 * y;
      s.truth.at(x, y) = float(albedo);
      if (x >= 20) {
        s.buffer.mask.at(x, y) = y < 15 ? shadow::kCast : shadow::kAttached;
        s.buffer.delta_cos.at(x, y) = 0;
        s.image.at(x, y) = float(u + v * albedo);
      } else {
        s.image.at(x, y) = float(albedo * (a + b * cos_theta));
      }
    }
  return s;
}

}  // namespace

TEST_CASE("light fit: a, b from one albedo, u, v from albedos well apart", "[light]") {
  const double cos1 = 0.64;
  light::FitOptions options;
  // One albedo (sand): a from the ratio, b from the normalisation, u = 0.
  const auto one = light::fit_light({pair(1000, 600), pair(1010, 603), pair(995, 598)}, cos1, options);
  REQUIRE(one.channels.size() == 1);
  CHECK(one.channels[0].single_albedo);
  CHECK(one.channels[0].a == Approx(0.6).margin(0.01));
  CHECK(one.channels[0].a + one.channels[0].b * cos1 == Approx(1).margin(1e-12));
  CHECK(one.channels[0].u == 0);
  // Albedos from 300 to 1500 with haze: shade = 40 + 0.5·sun is recovered, and an outlier is left out.
  std::vector<light::SamplePair> pairs;
  for (int i = 0; i < 12; ++i) pairs.push_back(pair(300 + 100 * i, 40 + 0.5 * (300 + 100 * i)));
  pairs.push_back(pair(800, 900));  // a model error: "shade" that is lit
  const auto two = light::fit_light(pairs, cos1, options);
  CHECK_FALSE(two.channels[0].single_albedo);
  CHECK(two.channels[0].u == Approx(40).margin(0.5));
  CHECK(two.channels[0].v == Approx(0.5).margin(0.002));
  CHECK(two.channels[0].outliers == 1);
}

TEST_CASE("light fit: extreme cases are errors or well defined", "[light]") {
  light::FitOptions options;
  CHECK_THROWS_WITH(light::fit_light({pair(1000, 600)}, 0.01, options), Catch::Contains("grazing"));
  CHECK_THROWS_WITH(light::fit_light({}, 0.6, options), Catch::Contains("no horizontal surface"));
  CHECK_THROWS_WITH(light::fit_light({pair(1000, 1000)}, 0.6, options), Catch::Contains("as bright"));
  CHECK_THROWS_WITH(light::fit_light({pair(0, 10)}, 0.6, options), Catch::Contains("not positive"));
  // Overcast: a near 1, b near 0, still a light.
  const auto overcast = light::fit_light({pair(1000, 980)}, 0.6, options);
  CHECK(overcast.channels[0].a == Approx(0.98));
  CHECK(overcast.channels[0].b == Approx(0.02 / 0.6));
}

TEST_CASE("pseudo-albedo inverts the light exactly, and a + b·δcosθ near 0 is flagged", "[light]") {
  const double a = 0.55, b = 0.7, u = 30, v = 0.5, cos_theta = 0.64;
  auto scene = synthetic(a, b, u, v, cos_theta);
  light::LightModel model;
  model.cos_theta1 = cos_theta;
  model.channels.push_back({a, b, u, v, 1, 0, 0, 0, false});
  const auto result = light::pseudo_albedo(scene.image, scene.buffer, model);
  double worst = 0;
  for (std::size_t i = 0; i < scene.truth.pixels.size(); ++i)
    worst = std::max(worst, std::abs(double(result.albedo.pixels[i]) - scene.truth.pixels[i]) / scene.truth.pixels[i]);
  CHECK(worst < 1e-5);
  std::size_t rejected = 0;
  for (const auto m : result.out_of_range.pixels) rejected += m != 0;
  CHECK(rejected == 0);
  // A model whose a + b·δcosθ vanishes on lit pixels gives no albedo there: flagged, and filled from neighbours.
  light::LightModel broken = model;
  broken.channels[0].a = 0;
  scene.buffer.delta_cos.at(3, 3) = 0;
  const auto flagged = light::pseudo_albedo(scene.image, scene.buffer, broken);
  CHECK(std::isnan(flagged.albedo.at(3, 3)));
  CHECK(flagged.out_of_range.at(3, 3) == 255);
  CHECK(std::isfinite(flagged.filtered.at(3, 3)));
}

TEST_CASE("light files: round trip and clear errors", "[light]") {
  light::LightModel model;
  model.cos_theta1 = 0.64;
  model.channels.push_back({0.6, 0.625, 0, 0.6, 5, 0, 1, 0, true});
  const auto back = light::LightModel::from_json(model.to_json(), "l.json");
  CHECK(back.channels[0].b == 0.625);
  CHECK_THROWS_WITH(light::LightModel::from_json({{"cos_theta1", 0.6}}, "l.json"), Catch::Contains("channels"));
  CHECK_THROWS_WITH(light::LightModel::from_json({{"cos_theta1", 0.6}, {"channels", {{{"a", 0.5}, {"b", 1}, {"u", 0}, {"v", -1}}}}}, "l.json"),
                    Catch::Contains("l.json") && Catch::Contains("v"));
  CHECK_THROWS_WITH(light::LightModel::read("/nonexistent/light.json"), Catch::Contains("light.json"));
}

TEST_CASE("shadow edges: their width measured from the image, a blur of known reach gives its gap", "[light]") {
  // One horizontal face, its left half in cast shadow; the image a step from 0.3 to 1.0 blurred over `blur`
  // pixels each side of the edge, on a texture that changes along the edge only.
  mesh::TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  mesh.faces = {{0, 1, 2}, {0, 2, 3}};
  mesh.object_ids = {0, 0};
  mesh.source_faces = {0, 1};
  const int w = 60, h = 40, edge = 30;
  auto measured = [&](int blur) {
    shadow::ShadowBuffer buffer;
    buffer.mask = Image<std::uint8_t>(w, h, 1, shadow::kLit);
    buffer.ids = Image<std::uint32_t>(w, h, 1, 1);
    buffer.delta_cos = Image<float>(w, h, 1, 0.8f);
    Image<float> image(w, h, 1);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        if (x < edge) buffer.mask.at(x, y) = shadow::kCast;
        // Signed distance of the pixel's centre from the edge, the blurred step over [-blur, blur].
        const double d = x + 0.5 - edge, t = blur == 0 ? (d > 0) : std::clamp(0.5 + d / (2.0 * blur), 0.0, 1.0);
        image.at(x, y) = float((0.3 + 0.7 * t) * (1 + 0.2 * std::sin(y)));
      }
    return light::measure_edge_width(image, mesh, buffer, Eigen::Vector3d::UnitZ(), light::FitOptions{});
  };
  const auto sharp = measured(0), wide = measured(5);
  CHECK(sharp.measured);
  CHECK(sharp.lines == std::size_t(h));
  CHECK(sharp.gap == 1);
  CHECK(wide.measured);
  CHECK(wide.gap >= 5);
  CHECK(wide.gap <= 6);
  // Too few edges to say: the fallback, not measured.
  light::FitOptions options;
  shadow::ShadowBuffer lit;
  lit.mask = Image<std::uint8_t>(w, h, 1, shadow::kLit);
  lit.ids = Image<std::uint32_t>(w, h, 1, 1);
  const auto none = light::measure_edge_width(Image<float>(w, h, 1, 0.5f), mesh, lit, Eigen::Vector3d::UnitZ(), options);
  CHECK_FALSE(none.measured);
  CHECK(none.gap == 4);
}
