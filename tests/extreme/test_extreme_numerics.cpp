// The extreme cases of the geometry and the light, each run through the whole render (rays, selection, light,
// shadow rays, truth layers): finite outputs where the case has an answer, a clear error where it has none.
// The unit-level cases of the same list live beside their code (camera: fisheye and fold; light: a + b·cosθ → 0;
// sun: below the horizon; raycast: ECEF item buffers); docs/robustness.md lists them all.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/error.hpp"
#include "mesh/shapes.hpp"
#include "raycast/item_buffer.hpp"
#include "synth/render.hpp"

using namespace umbra;
using Eigen::Vector3d;

namespace {

double texture(const Vector3d& x) { return 0.5 + 0.2 * std::sin(0.8 * x.x()) + 0.15 * std::cos(0.6 * x.y() + 0.7 * x.z()); }

Rigid3 look_at(const Vector3d& eye, const Vector3d& target, const Vector3d& up = Vector3d::UnitZ()) {
  const Vector3d z = (target - eye).normalized();
  const Vector3d x = z.cross(up).normalized();
  const Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.row(0) = x, r.row(1) = y, r.row(2) = z;
  return {Eigen::Quaterniond(r), -(r * eye)};
}

std::unique_ptr<sensor::Sensor> pinhole(const Rigid3& pose, int w = 160, int h = 120) {
  return std::make_unique<sensor::CentralSensor>(camera::Camera(camera::Model::Pinhole, w, h, {150, 150, w / 2.0, h / 2.0}),
                                                 pose);
}

// A scene with sources that see it and the render options of a relit view with every truth layer.
struct Bench {
  mesh::TriangleMesh mesh;
  raycast::Scene scene;
  std::vector<synth::Source> sources;
  synth::SourceSet set;
  synth::FaceDefaults defaults;

  // The sources' texture is the one of the scene moved back by `offset` (the same light anywhere).
  Bench(mesh::TriangleMesh m, const std::vector<Rigid3>& source_poses, const Vector3d& offset = Vector3d::Zero())
      : mesh(std::move(m)), scene(mesh) {
    for (std::size_t i = 0; i < source_poses.size(); ++i)
      sources.push_back(synth::textured_source(scene, pinhole(source_poses[i], 320, 240), "s" + std::to_string(i),
                                               [offset](const Vector3d& x) { return texture(x - offset); }));
    set = synth::all_of(sources);
    defaults = synth::face_defaults(set, mesh.num_faces());
  }
};

synth::RenderOptions relit(const Vector3d& toward_sun) {
  synth::RenderOptions o;
  o.layers = synth::Layers::parse("depth,normal,face,shading,albedo,source,mask,samples");
  synth::Relight r;
  r.toward_sun = toward_sun.normalized();
  light::ChannelLight l;
  l.a = 0.35, l.b = 0.8, l.u = 0.02, l.v = 0.3;
  r.light.channels = {l};
  r.light.cos_theta1 = 0.8;
  o.relight = r;
  return o;
}

// Every value of every float layer is finite where the layer is defined (depth: NaN marks "no model").
void require_finite(const synth::RenderResult& r) {
  for (std::size_t i = 0; i < r.image.pixels.size(); ++i) REQUIRE(std::isfinite(r.image.pixels[i]));
  for (std::size_t i = 0; i < r.face.pixels.size(); ++i) {
    if (!r.face.pixels[i]) continue;
    INFO("pixel " << i % std::size_t(r.face.width) << "," << i / std::size_t(r.face.width) << " face " << r.face.pixels[i]);
    REQUIRE(std::isfinite(r.depth.pixels[i]));
    REQUIRE(r.depth.pixels[i] >= 0);  // 0: a camera on the surface itself
    REQUIRE(std::isfinite(r.cos_incidence.pixels[i]));
    for (int c = 0; c < 3; ++c) REQUIRE(std::isfinite(r.normal.pixels[3 * i + std::size_t(c)]));
  }
}

std::size_t count(const Image<std::uint8_t>& mask, std::uint8_t value) {
  return std::size_t(std::count(mask.pixels.begin(), mask.pixels.end(), value));
}

const std::vector<Rigid3> kSourcePoses = {look_at({-14, -16, 9}, {0, 0, 1}), look_at({15, -13, 8}, {0, 0, 1}),
                                          look_at({2, 18, 14}, {0, 0, 1})};

}  // namespace

TEST_CASE("a grazing sun (0.05 deg): finite light, the box's shadow reaches the ground's edge", "[extreme]") {
  Bench b(mesh::box_on_ground(20, 2, 3), kSourcePoses);
  const double elevation = 0.05 * M_PI / 180;
  const Vector3d toward(std::cos(elevation), 0, std::sin(elevation));  // the sun in the east, shadows to the west
  const auto target = pinhole(look_at({-10, -22, 16}, {-10, 0, 0}));
  const auto r = synth::render_view(b.scene, *target, b.set, b.defaults, relit(toward));
  require_finite(r);
  // Lit ground gets cosθ = sin(0.05°): a + b·cosθ of the light, barely above the ambient a.
  std::size_t lit_ground = 0;
  for (std::size_t i = 0; i < r.image.pixels.size(); ++i)
    if (r.shadow_mask.pixels[i] == shadow::kLit && r.normal.pixels[3 * i + 2] > 0.99) {
      REQUIRE(r.cos_incidence.pixels[i] == Approx(std::sin(elevation)).margin(1e-6));
      ++lit_ground;
    }
  CHECK(lit_ground > 1000);
  // The ground 15 m west of the box is in its shadow (a 3 m box casts 3400 m at 0.05°): cast, not lit.
  for (double x : {-6.0, -10.0, -15.0, -19.5}) {
    const auto p = target->project({x, 0, 0});
    REQUIRE(p);
    INFO(x);
    CHECK(r.shadow_mask.at(int(p->x()), int(p->y())) == shadow::kCast);
  }
}

TEST_CASE("a sun exactly edge-on to a wall and a camera in a face's plane: attached shade, finite truth", "[extreme]") {
  Bench b(mesh::box_on_ground(20, 2, 3), kSourcePoses);
  // The sun along +y grazes the box's east and west walls (normal ±x): cosθ = 0 there, attached, not lit.
  const auto from_east = pinhole(look_at({18, -3, 3}, {0, 0, 1.5}));
  const auto r = synth::render_view(b.scene, *from_east, b.set, b.defaults, relit({0, 1, 1e-300}));
  require_finite(r);
  std::size_t edge_on = 0;
  for (std::size_t i = 0; i < r.image.pixels.size(); ++i)
    if (r.face.pixels[i] && std::abs(r.normal.pixels[3 * i]) > 0.999) {
      REQUIRE(r.cos_incidence.pixels[i] == Approx(0).margin(1e-9));
      REQUIRE(r.shadow_mask.pixels[i] == shadow::kAttached);
      ++edge_on;
    }
  CHECK(edge_on > 500);
  // A camera whose centre lies in the plane of the box's top sees that face edge-on: the rays that graze it
  // either miss it or hit at a finite range, never a NaN, and the wall below it still renders.
  const auto level = pinhole(look_at({-19, -0.5, 3}, {0, 0, 3}));
  const auto g = synth::render_view(b.scene, *level, b.set, b.defaults, relit({0.3, -0.4, 0.8}));
  require_finite(g);
  std::size_t box = 0;
  for (std::size_t i = 0; i < g.face.pixels.size(); ++i) box += g.face.pixels[i] && std::abs(g.normal.pixels[3 * i]) > 0.999;
  CHECK(box > 500);
}

TEST_CASE("ECEF magnitudes: the same scene 6,400 km from the origin renders the same light and shadows", "[extreme]") {
  const Vector3d offset(4.8e6, 2.7e6, 3.2e6);
  auto far_mesh = mesh::box_on_ground(20, 2, 3);
  for (auto& v : far_mesh.vertices) v += offset;
  auto shifted = [&](const Rigid3& pose) { return Rigid3{pose.rotation, pose.translation - pose.rotation * offset}; };
  std::vector<Rigid3> far_poses;
  for (const auto& p : kSourcePoses) far_poses.push_back(shifted(p));
  Bench near(mesh::box_on_ground(20, 2, 3), kSourcePoses);
  Bench far(far_mesh, far_poses, offset);
  const Rigid3 pose = look_at({9, -19, 12}, {0, 0, 1});
  const Vector3d sun = Vector3d(-1, -0.3, 0.8).normalized();
  const auto a = synth::render_view(near.scene, *pinhole(pose), near.set, near.defaults, relit(sun));
  const auto c = synth::render_view(far.scene, *pinhole(shifted(pose)), far.set, far.defaults, relit(sun));
  require_finite(c);
  std::size_t same_shade = 0, hits = 0;
  double worst_depth = 0, worst_value = 0;
  for (std::size_t i = 0; i < a.image.pixels.size(); ++i) {
    if (!a.face.pixels[i] || a.face.pixels[i] != c.face.pixels[i]) continue;
    ++hits;
    same_shade += a.shadow_mask.pixels[i] == c.shadow_mask.pixels[i];
    worst_depth = std::max(worst_depth, double(std::abs(a.depth.pixels[i] - c.depth.pixels[i])));
    if (a.shadow_mask.pixels[i] == c.shadow_mask.pixels[i])
      worst_value = std::max(worst_value, double(std::abs(a.image.pixels[i] - c.image.pixels[i])));
  }
  CHECK(hits > 0.99 * double(std::count_if(a.face.pixels.begin(), a.face.pixels.end(), [](auto f) { return f != 0; })));
  CHECK(same_shade > 0.999 * double(hits));  // shadow edges may move by a ray's float rounding, nothing more
  CHECK(worst_depth < 1e-3);
  CHECK(worst_value < 2e-3);
}

TEST_CASE("degenerate and sliver triangles: no NaN normal, depth or value anywhere", "[extreme]") {
  auto m = mesh::box_on_ground(20, 2, 3);
  const auto n = std::uint32_t(m.vertices.size());
  // A zero-area triangle (three collinear points), one with a repeated vertex, and a 1e-9 m sliver, all in view.
  m.vertices.insert(m.vertices.end(), {{-5, -5, 0.5}, {-4, -4, 0.5}, {-3, -3, 0.5},  // collinear
                                       {5, -5, 0.5},                                  // repeated
                                       {-8, -3, 0.2}, {8, -3, 0.2}, {0, -3, 0.2 + 1e-9}});
  m.faces.push_back({n, n + 1, n + 2});
  m.faces.push_back({n + 3, n + 3, n + 1});
  m.faces.push_back({n + 4, n + 5, n + 6});
  for (int i = 0; i < 3; ++i) m.object_ids.push_back(9), m.source_faces.push_back(std::uint32_t(m.source_faces.size()));
  m.validate("slivers");
  for (std::size_t f = 0; f < m.num_faces(); ++f) REQUIRE(m.face_normal(f).allFinite());
  Bench b(m, kSourcePoses);
  for (const int k : {1, 4}) {
    auto options = relit({-0.4, -0.3, 0.8});
    options.supersampling = k;
    options.adaptive = k > 1;
    const auto r = synth::render_view(b.scene, *pinhole(look_at({0, -14, 6}, {0, -3, 0.3})), b.set, b.defaults, options);
    require_finite(r);
  }
}

TEST_CASE("fisheye beyond 90 deg and a lens past its fold: rays where the model has them, background elsewhere",
          "[extreme]") {
  Bench b(mesh::box_on_ground(20, 2, 3), kSourcePoses);
  // A fisheye 1 m above the ground looking along it: pixels up to 105° off its axis see the ground behind it.
  const camera::Camera fisheye(camera::Model::OpenCVFisheye, 200, 200, {40, 40, 100, 100, 0, 0, 0, 0});
  const sensor::CentralSensor fish(fisheye, look_at({-6, 0, 1}, {0, 0, 1}));
  const auto f = synth::render_view(b.scene, fish, b.set, b.defaults, relit({-0.4, -0.3, 0.8}));
  require_finite(f);
  std::size_t behind = 0;
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 200; ++x) {
      const auto ray = fish.ray({x + 0.5, y + 0.5});
      if (!ray || !f.face.at(x, y)) continue;
      const Vector3d axis(1, 0, 0);
      behind += ray->direction.dot(axis) < 0;  // beyond 90° from the optical axis
    }
  CHECK(behind > 200);
  // Strong radial distortion (k = -0.3 folds at r = 1.05): the frame's corners lie past the fold, have no ray,
  // and are background, not a second image of the scene folded back.
  const camera::Camera folded(camera::Model::SimpleRadial, 200, 200, {60, 100, 100, -0.3});
  const sensor::CentralSensor fold(folded, look_at({0, -12, 8}, {0, 0, 1}));
  const auto r = synth::render_view(b.scene, fold, b.set, b.defaults, relit({-0.4, -0.3, 0.8}));
  require_finite(r);
  std::size_t no_ray = 0;
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 200; ++x)
      if (!fold.ray({x + 0.5, y + 0.5})) {
        ++no_ray;
        REQUIRE(r.face.at(x, y) == 0);
        REQUIRE(r.image.at(x, y) == 0);
      }
  CHECK(no_ray > 1000);
}

TEST_CASE("a mesh of one triangle and a view that sees nothing", "[extreme]") {
  mesh::TriangleMesh one;
  one.vertices = {{-5, -5, 0}, {5, -5, 0}, {0, 6, 0}};
  one.faces = {{0, 1, 2}};
  one.object_ids = {0};
  one.source_faces = {0};
  Bench b(one, {look_at({0, -10, 10}, {0, 0, 0})});
  const auto r = synth::render_view(b.scene, *pinhole(look_at({3, -9, 7}, {0, 0, 0})), b.set, b.defaults,
                                    relit({0.2, 0.1, 0.9}));
  require_finite(r);
  const auto seen = std::size_t(std::count(r.face.pixels.begin(), r.face.pixels.end(), 1u));
  CHECK(seen > 2000);
  CHECK(count(r.shadow_mask, shadow::kLit) == seen);
  // Looking at the sky: every ray misses; the image is the background, every layer says "no model".
  const auto sky = synth::render_view(b.scene, *pinhole(look_at({0, 0, 5}, {0, 0, 50}, Vector3d::UnitY())), b.set,
                                      b.defaults, relit({0.2, 0.1, 0.9}));
  require_finite(sky);
  CHECK(std::count(sky.face.pixels.begin(), sky.face.pixels.end(), 0u) == std::ptrdiff_t(sky.face.pixels.size()));
  CHECK(std::all_of(sky.depth.pixels.begin(), sky.depth.pixels.end(), [](float d) { return std::isnan(d); }));
  CHECK(std::all_of(sky.image.pixels.begin(), sky.image.pixels.end(), [](float v) { return v == 0; }));
  CHECK(sky.shadow_rays == 0);
  // An item buffer of an empty scene is refused by the scene, not left to Embree.
  CHECK_THROWS_AS(raycast::Scene(mesh::TriangleMesh{}), Error);
}

TEST_CASE("NaN and infinity in a mesh, a camera or a sun are errors, not values", "[extreme]") {
  auto m = mesh::box_on_ground(20, 2, 3);
  m.vertices[3].y() = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(m.validate("bad.ply"), Catch::Contains("bad.ply"));
  CHECK_THROWS_AS(camera::Camera(camera::Model::OpenCV, 100, 100, {100, 100, 50, 50, NAN, 0, 0, 0}), Error);
  CHECK_THROWS_AS(camera::Camera(camera::Model::Pinhole, 100, 100, {INFINITY, 100, 50, 50}), Error);
  Bench b(mesh::box_on_ground(20, 2, 3), kSourcePoses);
  CHECK_THROWS_WITH(synth::render_view(b.scene, *pinhole(look_at({9, -19, 12}, {0, 0, 1})), b.set, b.defaults,
                                       relit({NAN, 0, 1})),
                    Catch::Contains("sun"));
}
