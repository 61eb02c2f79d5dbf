#include <array>
#include <catch2/catch.hpp>

#include <cmath>

#include "mesh/shapes.hpp"
#include "synth/render.hpp"

using namespace umbra;
using Eigen::Vector3d;

namespace {

// A texture finer than the far view's pixels (0.173 m a period; that view's pixels are 0.133 m) and well
// resolved by the near source (0.027 m pixels, 6.5 a period). The period is no simple fraction of the pixels:
// the pixels the check reads do not all fall on one phase of it.
double fine_texture(const Vector3d& x) {
  return 0.5 + 0.3 * std::sin(2 * M_PI * x.x() / 0.173) * std::sin(2 * M_PI * x.y() / 0.173);
}

Rigid3 looking_down_from(const Vector3d& eye) {
  Eigen::Matrix3d r;
  r.row(0) = Vector3d::UnitX(), r.row(1) = -Vector3d::UnitY(), r.row(2) = -Vector3d::UnitZ();  // x right, y down
  return {Eigen::Quaterniond(r), -(r * eye)};
}

std::unique_ptr<sensor::Sensor> nadir_camera(double height, int size = 160) {
  return std::make_unique<sensor::CentralSensor>(
      camera::Camera(camera::Model::Pinhole, size, size, {300, 300, size / 2.0, size / 2.0}),
      looking_down_from({0, 0, height}));
}

// Each pixel's true value: the texture averaged over the pixel's square (16 x 16 rays on the plane z = 0).
double pixel_mean(const sensor::Sensor& view, int x, int y) {
  double sum = 0;
  for (int j = 0; j < 16; ++j)
    for (int i = 0; i < 16; ++i) {
      const auto ray = view.ray({x + (i + 0.5) / 16, y + (j + 0.5) / 16});
      const double t = -ray->origin.z() / ray->direction.z();
      sum += fine_texture(ray->origin + t * ray->direction);
    }
  return sum / 256;
}

// Every third pixel's true mean, computed once for the renders it scores.
struct PixelMeans {
  std::vector<std::array<int, 2>> at;
  std::vector<double> mean;
};

PixelMeans pixel_means(const sensor::Sensor& view) {
  PixelMeans m;
  for (int y = 0; y < view.height(); y += 3)
    for (int x = 0; x < view.width(); x += 3) {
      m.at.push_back({x, y});
      m.mean.push_back(pixel_mean(view, x, y));
    }
  return m;
}

double rms_against(const PixelMeans& means, const synth::RenderResult& r) {
  double sum = 0;
  int n = 0;
  for (std::size_t i = 0; i < means.at.size(); ++i) {
    const auto [x, y] = means.at[i];
    if (r.mask.at(x, y) & (synth::kDefaultFilled | synth::kNoInformation)) continue;
    const double e = r.image.at(x, y) - means.mean[i];
    sum += e * e;
    ++n;
  }
  REQUIRE(n > 1000);
  return std::sqrt(sum / n);
}

}  // namespace

TEST_CASE("texture filter: a source finer than the new view is averaged over the new pixel's footprint", "[synth]") {
  const auto mesh = mesh::box_on_ground(20, 0.01, 0.01, 1);  // the ground (the box is a 2 cm speck)
  const raycast::Scene scene(mesh);
  std::vector<synth::Source> sources;
  sources.push_back(synth::textured_source(scene, nadir_camera(8, 640), "near", fine_texture));
  const auto set = synth::all_of(sources);
  const auto defaults = synth::face_defaults(set, mesh.num_faces());
  auto options = synth::RenderOptions();
  options.layers = synth::Layers::parse("mask");
  // From 40 m a pixel is 0.13 m on the ground, 5 of the source's: read at its centre, the texture aliases.
  const auto far = nadir_camera(40);
  const auto truth = pixel_means(*far);
  options.selection.filter = synth::TextureFilter::Point;
  const double point = rms_against(truth, synth::render_view(scene, *far, set, defaults, options));
  options.selection.filter = synth::TextureFilter::Footprint;
  const double footprint = rms_against(truth, synth::render_view(scene, *far, set, defaults, options));
  CAPTURE(point, footprint);
  CHECK(point > 0.1);       // the texture's amplitude is 0.3: point reads are its aliases
  CHECK(footprint < 0.01);  // the taps integrate it as the far camera's pixels do (measured 0.0024)
  // Where the source is no finer than the new view (its own camera), the filter reads at the point alone.
  const auto same = nadir_camera(8, 640);
  options.selection.filter = synth::TextureFilter::Point;
  const auto at_point = synth::render_view(scene, *same, set, defaults, options);
  options.selection.filter = synth::TextureFilter::Footprint;
  const auto filtered = synth::render_view(scene, *same, set, defaults, options);
  CHECK(filtered.image.pixels == at_point.image.pixels);
}

TEST_CASE("texture filter: the option's words", "[synth]") {
  CHECK(synth::parse_texture_filter("point") == synth::TextureFilter::Point);
  CHECK(synth::parse_texture_filter("footprint") == synth::TextureFilter::Footprint);
  CHECK_THROWS_WITH(synth::parse_texture_filter("box"), Catch::Contains("expected point or footprint"));
}
