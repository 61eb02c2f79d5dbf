#include <catch2/catch.hpp>

#include "core/error.hpp"
#include "shadow/shadow_buffer.hpp"
#include "shadow/shadow_check.hpp"
#include "shadow/sun_from_shading.hpp"

using namespace umbra;
using Eigen::Vector3d;

namespace {

// Ground 200 m square at z = 0, a 10 m cube on it centred at the origin, everything moved by `offset`.
mesh::TriangleMesh cube_on_ground(const Vector3d& offset) {
  mesh::TriangleMesh m;
  m.vertices = {{-100, -100, 0}, {100, -100, 0}, {100, 100, 0}, {-100, 100, 0}};
  m.faces = {{0, 1, 2}, {0, 2, 3}};
  for (int i = 0; i < 8; ++i) m.vertices.emplace_back(i & 1 ? 5 : -5, i & 2 ? 5 : -5, i & 4 ? 10 : 0);
  const std::uint32_t faces[10][3] = {{4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4}, {2, 6, 7},
                                      {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  for (const auto& f : faces) m.faces.push_back({4 + f[0], 4 + f[1], 4 + f[2]});
  // The cube's faces above were written for a unit cube's corner order: flip the side faces' winding to face
  // outward (the buffer turns normals toward the viewer anyway, so only the top matters here).
  for (auto& v : m.vertices) v += offset;
  m.object_ids.assign(m.faces.size(), 1);
  m.object_ids[0] = m.object_ids[1] = 0;
  m.source_faces.resize(m.faces.size());
  for (std::size_t i = 0; i < m.faces.size(); ++i) m.source_faces[i] = std::uint32_t(i);
  return m;
}

// A camera 200 m above the origin looking straight down, 1 px = 0.1 m on the ground, north up in the image.
sensor::CentralSensor nadir(const Vector3d& offset) {
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, -1, 0, 0, 0, -1;  // x east, y south (image down), z down
  const Vector3d eye = offset + Vector3d(0, 0, 200);
  return sensor::CentralSensor(camera::Camera(camera::Model::SimplePinhole, 600, 600, {2000, 300, 300}),
                               Rigid3{Eigen::Quaterniond(r), -(r * eye)});
}

// Pixel of a ground point (x east, y north) in that camera.
std::pair<int, int> pixel_of(double x, double y) { return {int(300 + x * 10), int(300 - y * 10)}; }

}  // namespace

TEST_CASE("shadow buffer of a cube: analytic cast shadow, δ·cosθ, no acne or leaks far from the origin", "[shadow]") {
  // Sun due south at 45 degrees: the cube's shadow reaches 10 m north of its north face (y from 5 to 15).
  const Vector3d toward_sun = Vector3d(0, -1, 1).normalized();
  for (const Vector3d& offset : {Vector3d(0, 0, 0), Vector3d(4'000'000, 3'000'000, 3'500'000)}) {
    const auto mesh = cube_on_ground(offset);
    const raycast::Scene scene(mesh);
    const auto camera = nadir(offset);
    const auto buffer = shadow::render_shadow_buffer(scene, camera, toward_sun);
    CAPTURE(offset.norm());
    // Top of the cube and open ground: lit at cos 45.
    auto [tx, ty] = pixel_of(0, 0);
    CHECK(buffer.mask.at(tx, ty) == shadow::kLit);
    CHECK(buffer.delta_cos.at(tx, ty) == Approx(std::sqrt(0.5)).margin(1e-5));
    auto [gx, gy] = pixel_of(20, -20);
    CHECK(buffer.delta_cos.at(gx, gy) == Approx(std::sqrt(0.5)).margin(1e-5));
    // In the shadow, right against the cube (no leak: the first ground the camera sees past the cube's top,
    // which hides the ground up to y = 5 * 200 / 190 = 5.26), and just before and beyond its tip.
    for (const double y : {5.32, 10.0, 14.8}) {
      auto [x, row] = pixel_of(0, y);
      CHECK(buffer.mask.at(x, row) == shadow::kCast);
      CHECK(buffer.delta_cos.at(x, row) == 0);
    }
    auto [bx, by] = pixel_of(0, 15.3);
    CHECK(buffer.mask.at(bx, by) == shadow::kLit);
    auto [sx, sy] = pixel_of(5.3, 10);
    CHECK(buffer.mask.at(sx, sy) == shadow::kLit);
    // The visible shadow on the ground: 10 m wide, from y = 5.26 to 15: 9,740 pixels of 0.1 m, within a row of edges.
    std::size_t cast = 0, acne = 0;
    for (int y = 0; y < 600; ++y)
      for (int x = 0; x < 600; ++x) {
        cast += buffer.mask.at(x, y) == shadow::kCast;
        const double east = (x + 0.5 - 300) / 10, north = (300 - (y + 0.5)) / 10;
        const bool analytic = std::abs(east) < 5 && north > 5.26 && north < 15;
        const bool under_cube = std::abs(east) < 5 && std::abs(north) < 5;
        if (!analytic && !under_cube && buffer.mask.at(x, y) == shadow::kCast) ++acne;
      }
    CHECK(cast == Approx(9740).margin(120));
    CHECK(acne < 60);  // only pixels on the shadow's edges
  }
}

TEST_CASE("shadow buffer: faces turned from the sun are in attached shadow without a ray", "[shadow]") {
  const auto mesh = cube_on_ground({0, 0, 0});
  const raycast::Scene scene(mesh);
  // An oblique camera from the north sees the cube's north face, which a southern sun cannot light.
  const Vector3d eye(0, 60, 30), target(0, 0, 5);
  const Vector3d z = (target - eye).normalized(), x = z.cross(Vector3d::UnitZ()).normalized(), y = z.cross(x);
  Eigen::Matrix3d r;
  r << x.transpose(), y.transpose(), z.transpose();
  const sensor::CentralSensor camera(camera::Camera(camera::Model::SimplePinhole, 400, 300, {500, 200, 150}),
                                     Rigid3{Eigen::Quaterniond(r), -(r * eye)});
  const auto buffer = shadow::render_shadow_buffer(scene, camera, Vector3d(0, -1, 1).normalized());
  const auto centre = camera.project({0, 5, 5});  // middle of the north face
  REQUIRE(centre);
  const int u = int(centre->x()), v = int(centre->y());
  CHECK(buffer.mask.at(u, v) == shadow::kAttached);
  CHECK(buffer.delta_cos.at(u, v) == 0);
  CHECK(buffer.cos_incidence.at(u, v) == Approx(-std::sqrt(0.5)).margin(1e-5));
  CHECK(buffer.shadow_rays < std::size_t(400 * 300));  // no rays for attached shadow or the sky
  CHECK_THROWS(shadow::render_shadow_buffer(scene, camera, Vector3d(0, 0, 2)));
}

TEST_CASE("shadow buffer: only the marked pixels are cast, each as a full render gives it", "[shadow]") {
  const Vector3d offset(0, 0, 0);
  const auto mesh = cube_on_ground(offset);
  const raycast::Scene scene(mesh);
  const auto camera = nadir(offset);
  const Vector3d sun = Vector3d(1, 0.5, 1).normalized();
  const auto full = shadow::render_shadow_buffer(scene, camera, sun);
  Image<std::uint8_t> band(600, 600, 1, 0);
  for (int y = 0; y < 600; ++y)
    for (int x = 0; x < 600; ++x) band.at(x, y) = (x / 7 + y / 5) % 3 == 0;  // stripes across packets and rows
  shadow::ShadowOptions options;
  options.cast_only = &band;
  const auto part = shadow::render_shadow_buffer(scene, camera, sun, options);
  std::size_t cast = 0, differ = 0, outside_with_model = 0;
  for (int y = 0; y < 600; ++y)
    for (int x = 0; x < 600; ++x) {
      if (!band.at(x, y)) {
        outside_with_model += part.mask.at(x, y) != shadow::kNoModel || part.ids.at(x, y) != 0;
        continue;
      }
      ++cast;
      differ += part.ids.at(x, y) != full.ids.at(x, y) || part.mask.at(x, y) != full.mask.at(x, y) ||
                part.delta_cos.at(x, y) != full.delta_cos.at(x, y) || part.depth.at(x, y) != full.depth.at(x, y);
    }
  CHECK(cast > 100000);
  CHECK(differ == 0);
  CHECK(outside_with_model == 0);
  CHECK(part.shadow_rays < full.shadow_rays / 2);
  Image<std::uint8_t> wrong(10, 10, 1, 1);
  options.cast_only = &wrong;
  CHECK_THROWS_WITH(shadow::render_shadow_buffer(scene, camera, sun, options), Catch::Contains("another size"));
}

TEST_CASE("Otsu's threshold splits two populations", "[shadow]") {
  std::vector<float> values;
  for (int i = 0; i < 1000; ++i) values.push_back(100 + float(i % 7));
  for (int i = 0; i < 3000; ++i) values.push_back(900 + float(i % 11));
  const double t = shadow::otsu_threshold(values);
  CHECK(t > 106);
  CHECK(t < 900);
  CHECK_THROWS(shadow::otsu_threshold(std::vector<float>(10, 5.f)));
}

#include "shadow/sun_from_shadows.hpp"

TEST_CASE("sun from corner/shadow-tip pairs: exact, noisy, and refused", "[shadow]") {
  const Vector3d sun = Vector3d(0.38, -0.66, 0.64).normalized();
  std::vector<shadow::ShadowPair> pairs;
  for (const Vector3d& corner : {Vector3d(0, 0, 138.5), Vector3d(10, 5, 30), Vector3d(-20, 40, 12), Vector3d(5, -5, 60)})
    pairs.push_back({corner, corner - (corner.z() / sun.z()) * sun});  // its shadow on the ground z = 0
  const auto exact = shadow::estimate_sun(pairs);
  CHECK((exact.toward_sun - sun).norm() < 1e-12);
  CHECK(exact.rms_deg < 1e-9);
  // Tips picked a pixel off (0.5 m) scatter the estimate by a fraction of a degree, and the uncertainty says so.
  auto noisy = pairs;
  noisy[1].tip += Vector3d(0.5, 0, 0);
  noisy[2].tip += Vector3d(0, -0.5, 0);
  noisy[3].tip += Vector3d(-0.5, 0.5, 0);
  const auto estimate = shadow::estimate_sun(noisy);
  const double error_deg = std::acos(std::clamp(estimate.toward_sun.dot(sun), -1.0, 1.0)) * 180 / M_PI;
  CHECK(error_deg < 1.5);
  CHECK(estimate.rms_deg > 0.1);
  CHECK(std::isfinite(estimate.uncertainty_deg));
  CHECK(error_deg < 3 * estimate.uncertainty_deg + 0.1);
  CHECK_THROWS_WITH(shadow::estimate_sun({pairs[0]}), Catch::Contains("at least 2"));
  CHECK_THROWS_WITH(shadow::estimate_sun({pairs[0], {pairs[1].corner, pairs[1].corner}}), Catch::Contains("tip on its corner"));
  CHECK_THROWS_WITH(shadow::estimate_sun({pairs[0], pairs[1], {pairs[2].tip, pairs[2].corner}}), Catch::Contains("90 degrees"));
  CHECK(std::isinf(shadow::estimate_sun({pairs[0], pairs[1]}).uncertainty_deg));
}

TEST_CASE("triangulation of a corner seen in several views", "[shadow][sensor]") {
  const Vector3d corner(3, -2, 7);
  std::vector<sensor::WorldRay> rays;
  for (const Vector3d& eye : {Vector3d(20, 0, 5), Vector3d(0, 25, 8), Vector3d(-15, -15, 3)})
    rays.push_back({eye, (corner - eye).normalized()});
  const auto t = sensor::triangulate(rays);
  CHECK((t.point - corner).norm() < 1e-9);
  CHECK(t.rms_distance < 1e-9);
  CHECK(t.max_angle_deg > 30);
  rays[1].direction = (corner + Vector3d(0, 0, 0.1) - rays[1].origin).normalized();  // a pick 0.1 off
  CHECK((sensor::triangulate(rays).point - corner).norm() < 0.1);
  CHECK_THROWS_WITH(sensor::triangulate({rays[0]}), Catch::Contains("two views"));
  CHECK_THROWS_WITH(sensor::triangulate({rays[0], {rays[0].origin + Vector3d(0, 0, 1e-6), rays[0].direction}}),
                    Catch::Contains("parallel"));
}

TEST_CASE("sun from shading: images lit by a known sun give it back", "[shadow][slow]") {
  const auto mesh = cube_on_ground(Vector3d::Zero());
  const raycast::Scene scene(mesh);
  const Vector3d toward_sun = Vector3d(0.4, -0.7, 0.6).normalized();
  // Two oblique views of the cube and its shadow, the image A·(0.3 + 0.7·δ·cosθ) with a textured albedo A.
  std::vector<std::unique_ptr<sensor::CentralSensor>> sensors;
  std::vector<shadow::ShadingImage> images;
  for (const Vector3d& eye : {Vector3d(-30, -40, 35), Vector3d(35, 30, 40)}) {
    const Vector3d z = -eye.normalized(), x = z.cross(Vector3d::UnitZ()).normalized(), y = z.cross(x);
    Eigen::Matrix3d r;
    r.row(0) = x, r.row(1) = y, r.row(2) = z;
    sensors.push_back(std::make_unique<sensor::CentralSensor>(
        camera::Camera(camera::Model::SimplePinhole, 400, 300, {500, 200, 150}), Rigid3{Eigen::Quaterniond(r), -(r * eye)}));
    const auto buffer = shadow::render_shadow_buffer(scene, *sensors.back(), toward_sun);
    Image<float> image(400, 300, 1, 0.f);
    for (int py = 0; py < 300; ++py)
      for (int px = 0; px < 400; ++px) {
        const double albedo = 0.5 + 0.2 * std::sin(0.37 * px) * std::cos(0.23 * py);
        image.at(px, py) = float(albedo * (0.3 + 0.7 * buffer.delta_cos.at(px, py)));
      }
    images.push_back({sensors.back().get(), image});
  }
  shadow::ShadingOptions options;
  options.step = 2;
  const auto fit = shadow::sun_from_shading(scene, images, Vector3d::UnitZ(), options);
  const double error_deg = std::acos(std::clamp(fit.toward_sun.dot(toward_sun), -1.0, 1.0)) * 180 / M_PI;
  CAPTURE(fit.toward_sun.transpose(), fit.score, fit.spread_deg);
  CHECK(error_deg < 1.5);
  CHECK(fit.boundary_pairs > 100);
  CHECK(fit.spread_deg < 5);
}

TEST_CASE("sun disc: the penumbra behind a cube's edge has the width of the disc seen from the edge", "[shadow]") {
  // Sun due south at 45 degrees behind a 10 m cube: the shadow of its top north edge (y = 5, z = 10) ends at
  // y = 15. A 2 degree disc seen from the ground there spans 14.14 m · tan 2° across the ray, 0.70 m along the
  // ground: δ climbs from 0 to 1 between y = 14.65 and 15.35, through 0.5 at the geometric edge.
  const Vector3d toward_sun = Vector3d(0, -1, 1).normalized();
  const auto mesh = cube_on_ground(Vector3d::Zero());
  const raycast::Scene scene(mesh);
  const double offset = shadow::shadow_ray_offset(mesh, 1e-5);
  shadow::SunDisc disc;
  disc.diameter_deg = 2;
  disc.rays = 256;
  auto share_at = [&](double y, const shadow::SunDisc& d) {
    const Vector3d p(0, y, 0), n = Vector3d::UnitZ();
    std::size_t rays = 0;
    return shadow::visible_share(scene, p, n, toward_sun, offset, d, shadow::blocked_toward_sun(scene, p, n, toward_sun, offset), rays);
  };
  CHECK(share_at(14.5, disc) == 0.0);
  CHECK(share_at(15.5, disc) == 1.0);
  CHECK(share_at(15.0, disc) == Approx(0.5).margin(0.05));
  double previous = 0, first = NAN, last = NAN;
  for (double y = 14.4; y <= 15.6; y += 0.01) {
    const double s = share_at(y, disc);
    CHECK(s >= previous - 0.02);  // rises through the penumbra (up to the sampling of the disc)
    previous = s;
    if (s > 0 && std::isnan(first)) first = y;
    if (s < 1) last = y;
  }
  CHECK(last - first == Approx(0.70).margin(0.06));
  // A point sun: the paper's hard edge.
  CHECK(share_at(14.99, shadow::SunDisc{}) == 0.0);
  CHECK(share_at(15.01, shadow::SunDisc{}) == 1.0);
  // The buffer: the edge's pixels are penumbra, with δ·cosθ below cosθ (and above 0); lit pixels get all of it;
  // the same rays without a disc give no penumbra.
  shadow::ShadowOptions options;
  options.sun_disc = disc;
  const auto soft = shadow::render_shadow_buffer(scene, nadir(Vector3d::Zero()), toward_sun, options);
  const auto hard = shadow::render_shadow_buffer(scene, nadir(Vector3d::Zero()), toward_sun);
  int partial = 0, partial_hard = 0, lit_not_full = 0, penumbra_not_partial = 0;
  for (std::size_t i = 0; i < soft.mask.pixels.size(); ++i) {
    const float d = soft.delta_cos.pixels[i], c = soft.cos_incidence.pixels[i];
    partial += soft.mask.pixels[i] == shadow::kPenumbra;
    partial_hard += hard.mask.pixels[i] == shadow::kPenumbra;
    lit_not_full += soft.mask.pixels[i] == shadow::kLit && d < 0.999999f * c;
    penumbra_not_partial += soft.mask.pixels[i] == shadow::kPenumbra && !(d > 0 && d < c);
  }
  CHECK(partial > 100);  // about 7 px deep around the shadow's 30 m of edge (the cube's outline, at 10 px/m)
  CHECK(partial_hard == 0);
  CHECK(lit_not_full == 0);
  CHECK(penumbra_not_partial == 0);
  CHECK(soft.shadow_rays > hard.shadow_rays);
  shadow::SunDisc wrong;
  wrong.diameter_deg = 12;
  options.sun_disc = wrong;
  CHECK_THROWS_AS(shadow::render_shadow_buffer(scene, nadir(Vector3d::Zero()), toward_sun, options), Error);
}
