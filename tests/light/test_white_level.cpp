// The white level found from the images (light/white_level.hpp): each bounce's share of the bounced light scales
// with the reflectance's power (exactly, against a field cast again); pairs made from a known light give its level
// back with an honest uncertainty; pairs that say nothing of the bounced light leave it undetermined; the option's
// words parse or are refused with the part that is wrong.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "core/error.hpp"
#include "light/interreflection.hpp"
#include "light/sky_field.hpp"
#include "core/statistics.hpp"
#include "light/white_level.hpp"
#include "raycast/scene.hpp"

using namespace umbra;
using Eigen::Vector3d;

namespace {

void add_quad(mesh::TriangleMesh& m, const std::array<Vector3d, 4>& c, std::uint32_t object) {
  const auto base = std::uint32_t(m.vertices.size());
  for (const auto& v : c) m.vertices.push_back(v);
  m.faces.push_back({base, base + 1, base + 2});
  m.faces.push_back({base, base + 2, base + 3});
  for (int i = 0; i < 2; ++i) {
    m.object_ids.push_back(object);
    m.source_faces.push_back(std::uint32_t(m.source_faces.size()));
  }
}

// A street: ground and two facing walls, so that light bounces back and forth more than once.
mesh::TriangleMesh street() {
  mesh::TriangleMesh m;
  m.object_names = {"ground", "walls"};
  add_quad(m, {Vector3d(-30, -30, 0), {30, -30, 0}, {30, 30, 0}, {-30, 30, 0}}, 0);
  add_quad(m, {Vector3d(-3, -30, 0), {-3, 30, 0}, {-3, 30, 12}, {-3, -30, 12}}, 1);
  add_quad(m, {Vector3d(3, 30, 0), {3, -30, 0}, {3, -30, 12}, {3, 30, 12}}, 1);
  return m;
}

struct TrueLight {
  double a = 0.3, cos_theta1 = 0.7, white = 1.2, reference = 1.0;
  double b() const { return (1 - a) / cos_theta1; }
};

// Each bounce's share at the reference level from a street's geometry: `depth` in [0, 1] is how much of a
// point's light its surroundings send (0: open ground).
std::vector<std::vector<double>> orders_of(double first) {
  return {{first}, {first * 0.3}, {first * 0.08}};
}

light::SamplePair pair_of(const TrueLight& t, double depth_shade, double depth_sun, double albedo, double noise) {
  light::SamplePair p;
  p.shade_visibility = 1 - 0.7 * depth_shade;
  p.sun_visibility = 1 - 0.4 * depth_sun;
  p.shade_sky_orders = orders_of(0.25 * depth_shade);
  p.shade_sun_orders = orders_of(0.45 * depth_shade);
  p.sun_sky_orders = orders_of(0.1 * depth_sun);
  p.sun_sun_orders = orders_of(0.2 * depth_sun);
  const auto bounce = light::bounce_at_white(p, 0, t.reference, t.white);
  const double shade = t.a * p.shade_visibility + t.a * bounce.shade_from_sky + t.b() * bounce.shade_from_sun;
  const double sun = t.a * p.sun_visibility + t.b() * t.cos_theta1 + t.a * bounce.sun_from_sky + t.b() * bounce.sun_from_sun;
  p.sun = {albedo * sun};
  p.shade = {albedo * shade * std::exp(noise)};
  // The fit's own terms at the reference level (what the pairs carry besides the orders).
  const auto at_reference = light::bounce_at_white(p, 0, t.reference, t.reference);
  p.sun_from_sky = {at_reference.sun_from_sky};
  p.sun_from_sun = {at_reference.sun_from_sun};
  p.shade_from_sky = {at_reference.shade_from_sky};
  p.shade_from_sun = {at_reference.shade_from_sun};
  return p;
}

// A wall of one material in sun and in shade under the true light, with bounce orders made at the reference level.
light::WallPair wall_of(const TrueLight& t, double albedo, std::mt19937_64& engine) {
  std::normal_distribution<double> noise(0, 0.02);
  std::uniform_real_distribution<double> unit(0, 1);
  light::WallPair wall;
  for (int side = 0; side < 2; ++side)
    for (int k = 0; k < 40; ++k) {
      light::WallPixel px;
      px.visibility = 0.5f;
      px.cos = side == 0 ? 0.5f : 0.0f;
      const double depth = 0.5 + 0.5 * unit(engine);
      for (const double o : {1.0, 0.3, 0.08}) {
        px.sky_orders.push_back(float(0.3 * depth * o));
        px.sun_orders.push_back(float(0.5 * depth * o));
      }
      double light = t.a * px.visibility + t.b() * px.cos, q = 1;
      for (std::size_t i = 0; i < 3; ++i) {
        q *= t.reference / t.white;
        light += q * (t.a * px.sky_orders[i] + t.b() * px.sun_orders[i]);
      }
      px.value = {float(albedo * light * std::exp(noise(engine)))};
      (side == 0 ? wall.sun : wall.shade).push_back(px);
    }
  return wall;
}

}  // namespace

TEST_CASE("bounced light: each bounce's share sums to the field and scales with the reflectance's power", "[light]") {
  const auto mesh = street();
  const raycast::Scene scene(mesh);
  light::SkyOptions options;
  options.rays = 64;
  options.target_samples = 4000;
  const auto field = light::compute_sky_field(scene, options);
  const Vector3d sun = Vector3d(0.3, 0.2, 1).normalized();
  const std::vector<float> albedo(field.grid.size(), 0.6f), darker(field.grid.size(), 0.45f);
  auto bounce = light::compute_bounce(scene, field, albedo, 1, sun, 3);
  const auto cast_again = light::compute_bounce(scene, field, darker, 1, sun, 3);
  REQUIRE(bounce.sky_orders.size() == 3);
  double largest = 0;
  for (std::size_t s = 0; s < field.grid.size(); ++s) {
    double sum = 0;
    for (const auto& order : bounce.sky_orders) sum += order[s];
    CHECK(sum == Approx(bounce.from_sky[s]).margin(1e-6));
    largest = std::max(largest, double(bounce.from_sky[s]));
  }
  REQUIRE(largest > 0.05);  // the street's walls do bounce light
  bounce.scale_reflectance({0.75});
  for (std::size_t s = 0; s < field.grid.size(); ++s) {
    CHECK(bounce.from_sky[s] == Approx(cast_again.from_sky[s]).margin(1e-6));
    CHECK(bounce.from_sun[s] == Approx(cast_again.from_sun[s]).margin(1e-6));
  }
  CHECK_THROWS_WITH(bounce.scale_reflectance({1.0, 1.0}), Catch::Contains("one reflectance factor per channel"));
}

TEST_CASE("white level: pairs from a known light give its level back; pairs blind to bounces leave it open", "[light]") {
  const TrueLight t;
  std::mt19937_64 engine(7);
  std::normal_distribution<double> noise(0, 0.02);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<light::SamplePair> pairs;
  for (int i = 0; i < 120; ++i) pairs.push_back(pair_of(t, unit(engine), 0.3 * unit(engine), 0.1 + 0.4 * unit(engine), noise(engine)));
  light::WhiteLevelOptions options;
  options.bootstrap = 60;
  const auto fit = light::fit_white_level(pairs, {}, 0, t.cos_theta1, t.reference, 0.3, 10, options);
  CHECK(fit.white == Approx(t.white).epsilon(0.03));
  CHECK(fit.ambient == Approx(t.a).epsilon(0.02));
  CHECK(fit.determined);
  CHECK(fit.converged);
  CHECK(fit.relative_sigma < 0.05);
  CHECK(fit.low <= fit.white * 1.01);
  CHECK(fit.high >= fit.white * 0.99);
  CHECK(fit.pairs == 120);
  // The same seed, the same uncertainty.
  CHECK(light::fit_white_level(pairs, {}, 0, t.cos_theta1, t.reference, 0.3, 10, options).relative_sigma == fit.relative_sigma);

  SECTION("open ground only: no pair's light depends on the level") {
    std::vector<light::SamplePair> open;
    for (int i = 0; i < 60; ++i) open.push_back(pair_of(t, 0, 0, 0.1 + 0.4 * unit(engine), noise(engine)));
    const auto flat = light::fit_white_level(open, {}, 0, t.cos_theta1, t.reference, 0.3, 10, options);
    CHECK_FALSE(flat.determined);
  }
  SECTION("walls of one material in sun and in shade pin the level where the ground says little") {
    std::vector<light::SamplePair> few(pairs.begin(), pairs.begin() + 12);
    for (auto& p : few) p = pair_of(t, 0.05 * unit(engine), 0, 0.3, noise(engine));
    std::vector<light::WallPair> walls;
    for (int w = 0; w < 6; ++w) walls.push_back(wall_of(t, 0.3 + 0.1 * w, engine));
    const auto without = light::fit_white_level(few, {}, 0, t.cos_theta1, t.reference, 0.3, 10, options);
    const auto with = light::fit_white_level(few, walls, 0, t.cos_theta1, t.reference, 0.3, 10, options);
    CHECK(with.white == Approx(t.white).epsilon(0.03));
    CHECK(with.determined);
    CHECK(with.wall_pairs == 6);
    CHECK((!without.determined || without.relative_sigma > 2 * with.relative_sigma));
    CHECK(with.wall_pairs_left_out == 0);

    // One wall whose shade reads 12% too bright (as a shaded wall seen past a brighter occluder, its pixels
    // mixed with it): left out, the others keep the level; kept, it would pull the level low.
    auto outlier = walls;
    for (auto& px : outlier[2].shade) px.value[0] *= 1.12f;
    const auto trimmed = light::fit_white_level(few, outlier, 0, t.cos_theta1, t.reference, 0.3, 10, options);
    CHECK(trimmed.wall_pairs_left_out == 1);
    CHECK(trimmed.white == Approx(t.white).epsilon(0.03));
    CHECK(trimmed.to_json()["wall_pairs_left_out"] == 1);
  }
  CHECK_THROWS_WITH(light::fit_white_level(pairs, {}, 0, t.cos_theta1, t.reference, 2, 1, options), Catch::Contains("bracket"));
  std::vector<light::SamplePair> bare(3);
  for (auto& p : bare) p.sun = {0.5}, p.shade = {0.2};
  CHECK_THROWS_WITH(light::fit_white_level(bare, {}, 0, t.cos_theta1, t.reference, 0.3, 10, options), Catch::Contains("orders"));
}

TEST_CASE("ambient term from ground and walls: the walls hold a where the ground's densest half leans", "[light]") {
  const TrueLight t;
  std::mt19937_64 engine(11);
  std::normal_distribution<double> noise(0, 0.02);
  std::uniform_real_distribution<double> unit(0, 1);
  // 45% of the ground pairs straddle two textures, their shade side 10% darker than its sunlit partner's material.
  std::vector<light::SamplePair> pairs;
  for (int i = 0; i < 200; ++i)
    pairs.push_back(pair_of(t, unit(engine), 0.3 * unit(engine), 0.1 + 0.4 * unit(engine), noise(engine) - (i % 20 < 9 ? 0.1 : 0)));
  std::vector<double> own;
  for (const auto& p : pairs) own.push_back(light::pair_ambient(p, 0, t.cos_theta1, light::bounce_at_white(p, 0, t.reference, t.white)));
  const double ground_only = shortest_half_median(own);
  std::vector<light::WallPair> walls;
  for (int w = 0; w < 6; ++w) walls.push_back(wall_of(t, 0.3 + 0.1 * w, engine));
  const double joint = light::joint_ambient(pairs, walls, 0, t.cos_theta1, t.reference, t.white);
  CHECK(std::abs(joint - t.a) < 0.004);
  CHECK(std::abs(joint - t.a) < 0.5 * std::abs(ground_only - t.a));
  // Without walls, or without pairs that carry bounced light, there is nothing to hold it: NaN.
  CHECK(std::isnan(light::joint_ambient(pairs, {}, 0, t.cos_theta1, t.reference, t.white)));
  std::vector<light::SamplePair> bare(3);
  for (auto& p : bare) p.sun = {0.5}, p.shade = {0.2};
  CHECK(std::isnan(light::joint_ambient(bare, walls, 0, t.cos_theta1, t.reference, t.white)));
}

TEST_CASE("light from walls: a known a from sunlit and shaded walls; too few or disagreeing walls are refused", "[light]") {
  const double a = 0.35, cos_theta1 = 0.6, b = (1 - a) / cos_theta1;
  std::mt19937_64 engine(3);
  std::normal_distribution<double> noise(0, 0.02);
  std::uniform_real_distribution<double> unit(0, 1);
  auto wall_with = [&](double albedo, double shade_factor) {
    light::WallPair wall;
    for (int side = 0; side < 2; ++side)
      for (int k = 0; k < 60; ++k) {
        light::WallPixel px;
        px.visibility = float(0.4 + 0.2 * unit(engine));
        px.cos = side == 0 ? float(0.2 + 0.6 * unit(engine)) : 0.0f;
        const double lit = a * px.visibility + b * px.cos;
        px.value = {float(albedo * lit * (side == 1 ? shade_factor : 1.0) * std::exp(noise(engine)))};
        (side == 0 ? wall.sun : wall.shade).push_back(px);
      }
    return wall;
  };
  std::vector<light::WallPair> walls;
  for (int w = 0; w < 5; ++w) walls.push_back(wall_with(0.2 + 0.15 * w, 1.0));
  const auto model = light::fit_light_from_walls(walls, cos_theta1);
  CHECK(model.channels[0].a == Approx(a).epsilon(0.01));
  CHECK(model.channels[0].b == Approx(b).epsilon(0.01));
  CHECK(model.channels[0].pairs == 5);
  CHECK_FALSE(model.notes.empty());
  CHECK_THROWS_WITH(light::fit_light_from_walls({walls[0], walls[1]}, cos_theta1), Catch::Contains("3 needed"));
  // Walls whose shade says three different things: no one light explains them.
  const std::vector<light::WallPair> disagreeing = {wall_with(0.3, 0.4), wall_with(0.3, 1.0), wall_with(0.3, 2.5)};
  CHECK_THROWS_WITH(light::fit_light_from_walls(disagreeing, cos_theta1), Catch::Contains("do not agree"));
  CHECK_THROWS_WITH(light::fit_light_from_walls(walls, 0.01), Catch::Contains("grazing"));
}

TEST_CASE("white level: the option's words", "[light]") {
  using Kind = light::WhiteSource::Kind;
  CHECK(light::WhiteSource::parse({}).kind == Kind::Given);
  CHECK(light::WhiteSource::parse({"fit"}).kind == Kind::Fit);
  const auto given = light::WhiteSource::parse({"0.9", "1", "1.1"});
  CHECK(given.kind == Kind::Given);
  CHECK(given.given == std::vector<double>{0.9, 1, 1.1});
  const auto ground = light::WhiteSource::parse({"ground:0.25"});
  CHECK(ground.kind == Kind::Ground);
  CHECK(ground.reflectance == std::vector<double>{0.25});
  const auto region = light::WhiteSource::parse({"region:a:b.png:10,20,30,40:0.7,0.68,0.64"});
  CHECK(region.kind == Kind::Region);
  CHECK(region.view == "a:b.png");
  CHECK(region.region == std::array<int, 4>{10, 20, 30, 40});
  CHECK(region.reflectance_of(2) == 0.64);
  CHECK_THROWS_WITH(light::WhiteSource::parse({"fit", "1"}), Catch::Contains("takes no other value"));
  CHECK_THROWS_WITH(light::WhiteSource::parse({"ground:1.5"}), Catch::Contains("at most 1"));
  CHECK_THROWS_WITH(light::WhiteSource::parse({"ground:x"}), Catch::Contains("not a positive number"));
  CHECK_THROWS_WITH(light::WhiteSource::parse({"region:v:10,20,5,40:0.5"}), Catch::Contains("x1 > x0"));
  CHECK_THROWS_WITH(light::WhiteSource::parse({"region:v:10,20,30:0.5"}), Catch::Contains("x0,y0,x1,y1"));
  CHECK_THROWS_WITH(light::WhiteSource::parse({"region:0.5"}), Catch::Contains("region:VIEW"));
  CHECK_THROWS_WITH(light::WhiteSource::parse({"-1"}), Catch::Contains("not a positive number"));
  CHECK_THROWS_AS(light::WhiteSource::parse({"white"}), UsageError);
}
