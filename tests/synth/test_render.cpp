#include <catch2/catch.hpp>

#include <cmath>

#include "core/error.hpp"
#include "core/statistics.hpp"
#include "mesh/shapes.hpp"
#include "synth/render.hpp"
#include "io/image.hpp"

using namespace umbra;
using Eigen::Vector3d;

namespace {

// Ground (2·ground m square at z = 0, n x n cells) and a 2·half x 2·half x height box on it at the origin
// (object 1).
mesh::TriangleMesh box_on_ground(int n = 1, double ground = 20, double half = 2, double height = 3) {
  return mesh::box_on_ground(ground, half, height, n);
}

// The known texture: smooth over metres, so that bilinear interpolation of point samples is far below 1%.
double texture(const Vector3d& x) {
  return 0.5 + 0.2 * std::sin(0.8 * x.x()) + 0.15 * std::cos(0.6 * x.y() + 0.7 * x.z());
}

Rigid3 look_at(const Vector3d& eye, const Vector3d& target) {
  const Vector3d z = (target - eye).normalized();
  const Vector3d x = z.cross(Vector3d::UnitZ()).normalized();  // image right
  const Vector3d y = z.cross(x);                                 // image down
  Eigen::Matrix3d r;
  r.row(0) = x, r.row(1) = y, r.row(2) = z;
  return {Eigen::Quaterniond(r), -(r * eye)};
}

// A real image of the scene with the known texture.
synth::Source make_source(const raycast::Scene& scene, std::unique_ptr<sensor::Sensor> sensor, const std::string& name,
                          double (*value)(const Vector3d&) = texture) {
  return synth::textured_source(scene, std::move(sensor), name, value);
}

std::unique_ptr<sensor::Sensor> pinhole(const Vector3d& eye, int w = 320, int h = 240) {
  return std::make_unique<sensor::CentralSensor>(camera::Camera(camera::Model::Pinhole, w, h, {300, 300, w / 2.0, h / 2.0}),
                                                 look_at(eye, {0, 0, 1}));
}

std::unique_ptr<sensor::Sensor> distorted(const Vector3d& eye) {
  return std::make_unique<sensor::CentralSensor>(
      camera::Camera(camera::Model::OpenCV, 320, 240, {280, 285, 158, 123, -0.25, 0.08, 0.001, -0.0015}),
      look_at(eye, {0, 0, 1}));
}

struct TextureError {
  double median = 0, mean = 0;
  std::size_t pixels = 0;
};

// Relative error of the render against the known texture where the render says a source saw the point, on
// every `step`-th pixel.
TextureError texture_error(const raycast::Scene& scene, const sensor::Sensor& target, const synth::RenderResult& r,
                           double (*value)(const Vector3d&) = texture, int step = 1) {
  std::vector<double> errors;
  for (int y = 0; y < r.image.height; y += step)
    for (int x = 0; x < r.image.width; x += step) {
      if (r.mask.at(x, y) & (synth::kDefaultFilled | synth::kNoInformation)) continue;
      const auto ray = target.ray({x + 0.5, y + 0.5});
      const auto hit = scene.intersect(ray->origin, ray->direction);
      const double truth = value(ray->origin + hit->distance * ray->direction);
      errors.push_back(std::abs(r.image.at(x, y) - truth) / truth);
    }
  TextureError e;
  e.pixels = errors.size();
  if (errors.empty()) return e;
  e.median = median(errors);
  for (double v : errors) e.mean += v / errors.size();
  return e;
}

synth::RenderOptions with_layers(const std::string& list) {
  synth::RenderOptions o;
  o.layers = synth::Layers::parse(list);
  return o;
}

}  // namespace

TEST_CASE("render: a scene of known texture renders back to it through pinhole and distorted cameras", "[synth]") {
  const auto mesh = box_on_ground();
  const raycast::Scene scene(mesh);
  std::vector<synth::Source> sources;
  sources.push_back(make_source(scene, pinhole({-14, -16, 9}), "a"));
  sources.push_back(make_source(scene, distorted({15, -13, 8}), "b"));
  sources.push_back(make_source(scene, pinhole({2, 18, 10}), "c"));
  const auto set = synth::all_of(sources);
  const auto defaults = synth::face_defaults(set, mesh.num_faces());
  for (const bool distortion : {false, true}) {
    CAPTURE(distortion);
    const auto target = distortion ? distorted({-4, -19, 7}) : pinhole({-4, -19, 7});
    for (const int blend : {1, 3}) {
      CAPTURE(blend);
      auto options = with_layers("mask,source");
      options.selection.blend = blend;
      const auto r = synth::render_view(scene, *target, set, defaults, options);
      const auto e = texture_error(scene, *target, r);
      CHECK(e.pixels > 40000);
      CHECK(e.median < 0.005);
      CHECK(e.mean < 0.01);
    }
  }
}

namespace {

// A near-nadir RPC over (45 N, 7 E, 300 m), about 2 m a pixel; `tilt` sets how columns and rows move with height
// (the viewing direction).
std::unique_ptr<sensor::Sensor> rpc_view(double tilt_samp, double tilt_line) {
  camera::RpcCoefficients c;
  c.samp_num = {0.01, 1.0, 0.02, tilt_samp, 0.001, 0, 0, 0.002, 0, 0, 0, 0.0005};
  c.line_num = {-0.02, 0.03, -1.0, tilt_line, 0, 0.001, 0, 0, 0.003, 0, 0, 0, 0, 0, 0.0004};
  c.samp_den = c.line_den = {1, 0.001, -0.002, 0.0005};
  c.line_off = 500, c.line_scale = 500, c.samp_off = 600, c.samp_scale = 600;
  c.lat_off = 45, c.lat_scale = 0.01, c.lon_off = 7, c.lon_scale = 0.015, c.height_off = 300, c.height_scale = 400;
  return std::make_unique<sensor::RpcSensor>(camera::RpcCamera(c, 1200, 1000), geo::Frame::enu({45, 7, 300}));
}

// The box-on-ground scene at satellite scale: 1.6 km of ground, a 200 x 200 x 150 m block, in ENU metres.
mesh::TriangleMesh block_on_ground() { return box_on_ground(8, 800, 100, 150); }

double coarse_texture(const Vector3d& x) {
  return 0.5 + 0.2 * std::sin(x.x() / 30) + 0.15 * std::cos(x.y() / 25 + x.z() / 35);
}

}  // namespace

TEST_CASE("render: an RPC view renders back to the known texture from another RPC view", "[synth][rpc][slow]") {
  const auto mesh = block_on_ground();
  const raycast::Scene scene(mesh);
  std::vector<synth::Source> sources;
  sources.push_back(make_source(scene, rpc_view(0.05, 0.04), "one", coarse_texture));
  sources.push_back(make_source(scene, rpc_view(-0.06, 0.02), "two", coarse_texture));
  const auto set = synth::all_of(sources);
  const auto defaults = synth::face_defaults(set, mesh.num_faces());
  const auto target = rpc_view(0.01, -0.05);
  auto options = with_layers("mask");
  const auto r = synth::render_view(scene, *target, set, defaults, options);
  const auto e = texture_error(scene, *target, r, coarse_texture, 2);
  CHECK(e.pixels > 100000);
  CHECK(e.median < 0.005);
  CHECK(e.mean < 0.01);
}

TEST_CASE("render: the priority criterion takes the source seen from the new view's direction", "[synth]") {
  const auto mesh = box_on_ground();
  const raycast::Scene scene(mesh);
  std::vector<synth::Source> sources;
  sources.push_back(make_source(scene, pinhole({-14, -16, 9}), "a"));
  sources.push_back(make_source(scene, pinhole({15, -13, 8}), "b"));
  const auto set = synth::all_of(sources);
  const auto defaults = synth::face_defaults(set, mesh.num_faces());
  auto options = with_layers("source,mask");
  options.selection.orientation = false;
  options.selection.neighbourhood = false;  // else b's silhouettes go to a, whose pixels there pass the test
  // The new view stands where b stands: every pixel b sees comes from b, at the very same pixel.
  const auto target = pinhole({15, -13, 8});
  const auto r = synth::render_view(scene, *target, set, defaults, options);
  std::size_t from_b = 0, seen = 0;
  double worst_pixel = 0;
  for (int y = 0; y < r.image.height; ++y)
    for (int x = 0; x < r.image.width; ++x) {
      if (r.source.at(x, y) == 0) continue;
      ++seen;
      if (r.source.at(x, y) == 2) {
        ++from_b;
        worst_pixel = std::max(worst_pixel, std::hypot(r.source_pixel.at(x, y, 0) - (x + 0.5),
                                                       r.source_pixel.at(x, y, 1) - (y + 0.5)));
      }
    }
  CHECK(seen > 50000);
  CHECK(from_b == seen);
  CHECK(worst_pixel < 1e-3);
}

TEST_CASE("render: points no source sees get their face's mean, or are marked without information", "[synth]") {
  const auto mesh = box_on_ground();
  const raycast::Scene scene(mesh);
  std::vector<synth::Source> sources;
  sources.push_back(make_source(scene, pinhole({-14, -16, 9}), "a"));  // sees the box's south and west sides
  const auto set = synth::all_of(sources);
  const auto defaults = synth::face_defaults(set, mesh.num_faces());
  const auto target = pinhole({14, 17, 9});  // sees its north and east sides, and ground behind it a cannot see
  auto options = with_layers("mask,face");
  auto r = synth::render_view(scene, *target, set, defaults, options);
  std::size_t filled = 0, none = 0;
  for (int y = 0; y < r.image.height; ++y)
    for (int x = 0; x < r.image.width; ++x) {
      const auto id = r.face.at(x, y);
      if (id == 0) continue;
      if (r.mask.at(x, y) & synth::kDefaultFilled) {
        ++filled;
        if (defaults.seen(id - 1)) CHECK(r.image.at(x, y) == Approx(defaults.mean[id - 1]));
      }
      if (r.mask.at(x, y) & synth::kNoInformation) ++none;
    }
  CHECK(filled > 1000);
  CHECK(none > 100);  // the box's north and east faces: no source sees them at all (global mean)
  options.selection.defaults = false;
  r = synth::render_view(scene, *target, set, defaults, options);
  std::size_t background = 0;
  for (int y = 0; y < r.image.height; ++y)
    for (int x = 0; x < r.image.width; ++x)
      if (r.face.at(x, y) && (r.mask.at(x, y) & synth::kNoInformation)) background += r.image.at(x, y) == 0;
  CHECK(background >= filled);
}

TEST_CASE("render: relighting pseudo-albedo sources follows the light model, cast shadow included", "[synth]") {
  const auto mesh = box_on_ground();
  const raycast::Scene scene(mesh);
  std::vector<synth::Source> sources;
  sources.push_back(make_source(scene, pinhole({-14, -16, 9}), "a"));
  sources.push_back(make_source(scene, pinhole({15, -13, 8}), "b"));
  const auto set = synth::all_of(sources);
  const auto defaults = synth::face_defaults(set, mesh.num_faces());
  synth::Relight relight;
  relight.toward_sun = Vector3d(-1, -0.3, 0.8).normalized();  // a sun from the west-south-west: shadow to the east
  light::ChannelLight l;
  l.a = 0.35, l.b = 0.8, l.u = 0.02, l.v = 0.3;
  relight.light.channels = {l};
  relight.light.cos_theta1 = relight.toward_sun.z();
  auto options = with_layers("shading,albedo,mask");
  options.relight = relight;
  const auto target = pinhole({9, -19, 12});  // sees the box's south and east faces and the ground east of it
  const auto r = synth::render_view(scene, *target, set, defaults, options);
  std::size_t lit = 0, cast = 0, attached = 0;
  for (int y = 0; y < r.image.height; ++y)
    for (int x = 0; x < r.image.width; ++x) {
      if (r.mask.at(x, y) & (synth::kDefaultFilled | synth::kNoInformation)) continue;
      const double albedo = r.albedo.at(x, y), value = r.image.at(x, y);
      switch (r.shadow_mask.at(x, y)) {
        case shadow::kLit:
          ++lit;
          REQUIRE(value == Approx(albedo * (l.a + l.b * r.cos_incidence.at(x, y))).epsilon(1e-5));
          break;
        case shadow::kCast: ++cast; REQUIRE(value == Approx(l.u + l.v * albedo).epsilon(1e-5)); break;
        case shadow::kAttached: ++attached; REQUIRE(value == Approx(l.u + l.v * albedo).epsilon(1e-5)); break;
      }
    }
  CHECK(lit > 30000);
  CHECK(attached > 500);  // the box's east face
  CHECK(cast > 500);      // its shadow on the ground, to the east
  // The shadow falls east of the box: the ground 3 m east of it, seen by the target, is in cast shadow.
  const auto p = target->project({4.5, 0, 0});
  REQUIRE(p);
  CHECK(r.shadow_mask.at(int(p->x()), int(p->y())) == shadow::kCast);
  const auto q = target->project({-4.5, 0, 0});
  CHECK(r.shadow_mask.at(int(q->x()), int(q->y())) == shadow::kLit);
}

TEST_CASE("render: adaptive supersampling matches a 16x16 reference with far fewer samples", "[synth][slow]") {
  const auto mesh = box_on_ground();
  const raycast::Scene scene(mesh);
  // Sharp contrast at the box's silhouette and edges: the aliasing that supersampling is for.
  auto two_tone = [](const Vector3d& x) { return x.z() > 0.01 ? 0.9 : 0.2; };  // float hits: z ~ 1e-6 on the ground
  std::vector<synth::Source> sources;
  sources.push_back(make_source(scene, pinhole({-14, -16, 9}, 640, 480), "a", two_tone));
  sources.push_back(make_source(scene, pinhole({15, -13, 8}, 640, 480), "b", two_tone));
  const auto set = synth::all_of(sources);
  const auto defaults = synth::face_defaults(set, mesh.num_faces());
  const auto target = pinhole({-4, -19, 7}, 160, 120);
  auto options = with_layers("");
  options.supersampling = 16;
  const auto reference = synth::render_view(scene, *target, set, defaults, options);
  auto error_of = [&](const synth::RenderResult& r) {
    double sum = 0;
    for (std::size_t i = 0; i < r.image.pixels.size(); ++i) sum += std::abs(r.image.pixels[i] - reference.image.pixels[i]);
    return sum / r.image.pixels.size();
  };
  options.supersampling = 2;
  const auto uniform2 = synth::render_view(scene, *target, set, defaults, options);
  options.supersampling = 16;
  options.adaptive = true;
  options.layers.samples = true;
  const auto adaptive = synth::render_view(scene, *target, set, defaults, options);
  const double pixels = double(target->width()) * target->height();
  const double adaptive_spp = adaptive.rays / pixels;
  if (std::getenv("UMBRA_DUMP")) {
    Image<float> f(adaptive.samples.width, adaptive.samples.height, 1);
    for (std::size_t i = 0; i < f.pixels.size(); ++i) f.pixels[i] = adaptive.samples.pixels[i] / 340.f;
    io::write_image("/tmp/adaptive_samples.png", f, 8);
    io::write_image("/tmp/adaptive_image.png", adaptive.image, 8);
  }
  INFO("mean |error| against 16x16: 2x2 " << error_of(uniform2) << ", adaptive " << error_of(adaptive) << " at "
                                          << adaptive_spp << " samples per pixel (reference 256)");
  CHECK(error_of(adaptive) < 0.25 * error_of(uniform2));
  CHECK(adaptive_spp < 0.1 * 256);
  CHECK(adaptive.pixels_refined > 0);
  CHECK(adaptive.pixels_refined < pixels / 5);
}

TEST_CASE("render: histogram normalisation brings a brighter source onto the others", "[synth]") {
  const auto mesh = box_on_ground(16);
  const raycast::Scene scene(mesh);
  std::vector<synth::Source> sources;
  sources.push_back(make_source(scene, pinhole({-14, -16, 9}), "a"));
  sources.push_back(make_source(scene, pinhole({15, -13, 8}), "b"));
  sources.push_back(make_source(scene, pinhole({2, 18, 10}), "c"));
  for (auto& v : sources[1].image.floats.pixels) v = 1.5f * v + 0.1f;
  std::vector<synth::Source*> all;
  for (auto& s : sources) all.push_back(&s);
  const auto transforms = synth::normalise(all, mesh, synth::Normalisation::Affine);
  REQUIRE(transforms.size() == 3);
  CHECK(transforms[1]["converged"].get<bool>());
  // b = 1.5 a + 0.1 is brought onto a: gain_b · b + offset_b = gain_a · a + offset_a, and c is a's already.
  const double gain_a = sources[0].gain[0], offset_a = sources[0].offset[0];
  CHECK(sources[1].gain[0] * 1.5 == Approx(gain_a).epsilon(0.03));
  CHECK(sources[1].gain[0] * 0.1 + sources[1].offset[0] == Approx(offset_a).margin(0.02));
  CHECK(sources[2].gain[0] == Approx(gain_a).epsilon(0.03));
  CHECK(sources[2].offset[0] == Approx(offset_a).margin(0.02));
  // The scale of the set is fixed by making the mean transform the identity (continuous in the data).
  CHECK((sources[0].gain[0] + sources[1].gain[0] + sources[2].gain[0]) / 3 == Approx(1).epsilon(1e-12));
  CHECK((sources[0].offset[0] + sources[1].offset[0] + sources[2].offset[0]) / 3 == Approx(0).margin(1e-12));
  CHECK_THROWS_AS(synth::parse_normalisation("histogram"), Error);
}

TEST_CASE("render: bad requests are clear errors", "[synth]") {
  const auto mesh = box_on_ground();
  const raycast::Scene scene(mesh);
  std::vector<synth::Source> sources;
  sources.push_back(make_source(scene, pinhole({-14, -16, 9}), "a"));
  const auto set = synth::all_of(sources);
  const auto defaults = synth::face_defaults(set, mesh.num_faces());
  const auto target = pinhole({-4, -19, 7}, 32, 24);
  auto options = with_layers("shading");
  CHECK_THROWS_WITH(synth::render_view(scene, *target, set, defaults, options), Catch::Contains("needs a sun"));
  options = with_layers("");
  options.adaptive = true;
  CHECK_THROWS_AS(synth::render_view(scene, *target, set, defaults, options), Error);
  options = with_layers("");
  options.supersampling = 33;
  CHECK_THROWS_WITH(synth::render_view(scene, *target, set, defaults, options), Catch::Contains("1..32"));
  options.supersampling = 32;  // the error-against-time reference (benchmarks/bench_render.cpp)
  CHECK(synth::render_view(scene, *target, set, defaults, options).rays >= std::size_t(32 * 32) * 32 * 24);
  CHECK_THROWS_WITH(synth::Layers::parse("depth,colour"), Catch::Contains("unknown layer 'colour'"));
}

TEST_CASE("sources: bicubic reads a ramp exactly, never rings at a step and keeps fine detail bilinear blurs", "[synth]") {
  auto source_of = [](int w, int h, double (*f)(double, double)) {
    synth::Source s;
    Image<float> image(w, h, 1, 0.0f);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) image.at(x, y, 0) = float(f(x + 0.5, y + 0.5));  // values at pixel centres
    s.image = std::move(image);
    s.gain = {1.0};
    s.offset = {0.0};
    return s;
  };
  const auto read = [](const synth::Source& s, Eigen::Vector2d p, synth::Interpolation how) {
    float v[4];
    s.sample(p, how, v);
    return v[0];
  };
  const auto cubic = synth::Interpolation::Bicubic, linear = synth::Interpolation::Bilinear;
  const auto ramp = source_of(16, 16, [](double x, double y) { return 0.1 * x + 0.05 * y; });
  for (double x = 2.0; x < 13.0; x += 0.37)
    for (double y = 2.0; y < 13.0; y += 0.41) REQUIRE(read(ramp, {x, y}, cubic) == Approx(0.1 * x + 0.05 * y).margin(1e-5));
  REQUIRE(read(ramp, {5.5, 7.5}, cubic) == Approx(ramp.image.at(5, 7, 0)).margin(1e-6));

  const auto step = source_of(16, 4, [](double x, double) { return x < 8 ? 0.0 : 1.0; });
  for (double x = 0.5; x < 15.5; x += 0.05) {
    const float v = read(step, {x, 2.0}, cubic);
    REQUIRE(v >= 0.0f);
    REQUIRE(v <= 1.0f);
  }

  // A period of 5 pixels: between the centres bilinear loses more of the swing than Catmull-Rom.
  auto wave = [](double x, double) { return 0.5 + 0.4 * std::sin(2 * M_PI * x / 5); };
  const auto fine = source_of(64, 4, wave);
  double cubic_error = 0, linear_error = 0;
  for (double x = 4.0; x < 60.0; x += 0.1) {
    cubic_error += std::abs(read(fine, {x, 2.0}, cubic) - wave(x, 0));
    linear_error += std::abs(read(fine, {x, 2.0}, linear) - wave(x, 0));
  }
  REQUIRE(cubic_error < 0.6 * linear_error);
  REQUIRE(synth::parse_interpolation("bicubic") == synth::Interpolation::Bicubic);
  REQUIRE_THROWS_AS(synth::parse_interpolation("nearest"), Error);
}

TEST_CASE("sources: every channel read at once is each channel read alone, bytes or floats, with its transform", "[synth]") {
  // Three channels of different content, and each as a one-channel source: one read of all must give each.
  Image<std::uint8_t> rgb(23, 17, 3, 0);
  for (int y = 0; y < rgb.height; ++y)
    for (int x = 0; x < rgb.width; ++x)
      for (int c = 0; c < 3; ++c) rgb.at(x, y, c) = std::uint8_t((37 * x + 91 * y * (c + 1) + 53 * c) % 256);
  auto source = [](synth::SourceImage image, std::vector<double> gain, std::vector<double> offset) {
    synth::Source s;
    s.image = std::move(image);
    s.gain = std::move(gain);
    s.offset = std::move(offset);
    return s;
  };
  const auto as_bytes = source(synth::SourceImage(rgb), {1.5, 0.8, 1.0}, {0.01, -0.02, 0.0});
  const auto as_floats = source(synth::SourceImage(as_bytes.image.to_float()), as_bytes.gain, as_bytes.offset);
  std::vector<synth::Source> alone;
  for (int c = 0; c < 3; ++c) {
    Image<std::uint8_t> one(rgb.width, rgb.height, 1, 0);
    for (int y = 0; y < rgb.height; ++y)
      for (int x = 0; x < rgb.width; ++x) one.at(x, y) = rgb.at(x, y, c);
    alone.push_back(source(synth::SourceImage(one), {as_bytes.gain[c]}, {as_bytes.offset[c]}));
  }
  for (const auto how : {synth::Interpolation::Bilinear, synth::Interpolation::Bicubic})
    for (const Eigen::Vector2d& p : {Eigen::Vector2d(0.1, 0.2), Eigen::Vector2d(7.3, 9.8), Eigen::Vector2d(22.9, 16.99),
                                    Eigen::Vector2d(1.5, 15.2), Eigen::Vector2d(12.0, 0.5)}) {
      float all[4], all_floats[4];
      as_bytes.sample(p, how, all);
      as_floats.sample(p, how, all_floats);
      for (int c = 0; c < 3; ++c) {
        float one[4];
        alone[std::size_t(c)].sample(p, how, one);
        REQUIRE(all[c] == one[0]);        // the same to the bit
        REQUIRE(all_floats[c] == all[c]);  // bytes read as OpenImageIO's floats
      }
    }
}

TEST_CASE("sources: every sensor that sees a point is found, on every call from parallel tasks", "[synth]") {
  // reaches() set a vector<bool> from parallel tasks; neighbours share a word, and a render left a source out at
  // random (about 0.4% of calls lost one). 64 sensors that all see the point, 4,000 calls: all found each time.
  std::vector<std::unique_ptr<sensor::CentralSensor>> owned;
  std::vector<const sensor::Sensor*> sensors;
  for (int i = 0; i < 64; ++i) {
    const Eigen::Vector3d centre(1.5 + 0.01 * i, -0.8 - 0.005 * i, 10);
    const Rigid3 cam_from_world{Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())),
                                -(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())) * centre)};
    owned.push_back(std::make_unique<sensor::CentralSensor>(
        camera::Camera(camera::Model::Pinhole, 64, 64, {100, 100, 32, 32}), cam_from_world));
    sensors.push_back(owned.back().get());
  }
  const std::vector<Eigen::Vector3d> points = {{1.5, -0.8, 0}};
  int calls_missing = 0;
  for (int call = 0; call < 4000; ++call) {
    const auto found = synth::reaches(sensors, points);
    calls_missing += std::count(found.begin(), found.end(), false) > 0;
  }
  CHECK(calls_missing == 0);
}
