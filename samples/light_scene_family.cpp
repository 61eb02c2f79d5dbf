// The light reference's scene family (issue 33): one random city street per seed, drawn widely so that a light
// model tuned on some scenes can be judged on others. Every draw comes from one counter-based generator, so a
// seed is the same scene on every platform and library. The seed is an offset into that generator's stream: a
// scene takes about 130 draws, so seeds less than about 200 apart share draws (2 and 4 have the same suns); the
// family's scenes are 1000 apart. Hashing the seed first would end that, at the price of new references.
#include <algorithm>
#include <cmath>

#include "light_scene.hpp"

namespace umbra::samples {

using Eigen::Vector3d;

namespace {

// Uniform draws in [lo, hi) from a seed and a running counter (splitmix64).
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : state_(seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull) {}
  double uniform(double lo, double hi) { return lo + (hi - lo) * double(next() >> 11) * 0x1.0p-53; }
  double log_uniform(double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }
  bool chance(double p) { return uniform(0, 1) < p; }

 private:
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  std::uint64_t state_;
};

constexpr double kNovelResolution = 0.5;

// A grey of this level tinted toward a hue: the channels stay within [0.03, 0.9].
Vector3d tinted(double level, double hue, double saturation) {
  Vector3d c;
  for (int i = 0; i < 3; ++i) c[i] = std::clamp(level * (1 + saturation * std::cos(hue - 2 * M_PI * i / 3)), 0.03, 0.9);
  return c;
}

LightBuilding draw_building(Draw& draw, const Vector3d& lo, const Vector3d& hi, int index) {
  LightBuilding b;
  b.lo = lo;
  b.hi = hi;
  b.name = "building-" + std::to_string(index);
  // Log-uniform wall levels: dark brick and bright render as likely as the middle.
  b.wall = tinted(draw.log_uniform(0.05, 0.8), draw.uniform(0, 2 * M_PI), draw.uniform(0, 0.35));
  b.roof = tinted(draw.uniform(0.05, 0.5), draw.uniform(0, 2 * M_PI), draw.uniform(0, 0.2));
  if (draw.chance(0.5)) {
    b.gable_pitch_deg = draw.uniform(20, 40);
    const bool longer_x = hi.x() - lo.x() >= hi.y() - lo.y();
    b.ridge_along_x = draw.chance(0.75) ? longer_x : !longer_x;
  }
  b.wall_texture_contrast = draw.uniform(0, 0.35);
  b.wall_texture_scale = draw.uniform(0.15, 0.8);
  return b;
}

// Two rows of buildings facing each other across a street along x, with gaps between them.
void draw_buildings(Draw& draw, LightScene& s) {
  const double half_street = s.ground.street_half_width;
  const double district_height = draw.uniform(5, 18);
  int index = 0;
  for (const double side : {1.0, -1.0}) {
    const double setback = draw.uniform(0, 2);
    double x = -24 + draw.uniform(0, 4);
    while (true) {
      const double length = draw.uniform(6, 16), depth = draw.uniform(6, 14);
      if (x + length > 24) break;
      const double height = std::clamp(district_height * draw.uniform(0.5, 1.5), 3.0, 26.0);
      const double near = half_street + setback, far = near + depth;
      const Vector3d lo(x, side > 0 ? near : -far, 0), hi(x + length, side > 0 ? far : -near, height);
      s.buildings.push_back(draw_building(draw, lo, hi, ++index));
      x += length + draw.uniform(1.5, 6);
    }
  }
}

void draw_ground(Draw& draw, LightScene& s) {
  auto& g = s.ground;
  g.street_half_width = draw.uniform(3, 14) / 2;
  g.asphalt = draw.uniform(0.06, 0.2);
  g.paving = tinted(draw.uniform(0.15, 0.65), draw.uniform(0, 2 * M_PI), draw.uniform(0, 0.15));
  // A square across the street: lawn, sand or bright concrete.
  const double kind = draw.uniform(0, 3);
  const double level = draw.uniform(0, 1);
  if (kind < 1)
    g.patch = Vector3d(0.07, 0.17, 0.05) * (0.7 + 0.7 * level);
  else if (kind < 2)
    g.patch = Vector3d(0.38, 0.32, 0.22) * (0.8 + 0.5 * level);
  else
    g.patch = Vector3d::Constant(0.55 + 0.25 * level);
  const double x0 = draw.uniform(-20, 10);
  g.patch_box = {x0, -g.street_half_width, x0 + draw.uniform(6, 12), g.street_half_width};
}

void draw_light(Draw& draw, LightScene& s) {
  s.sun_irradiance = draw.uniform(2.5, 6);
  // The sky's share of a white open surface's light, pi L / E, and its colour from blue to grey.
  const double share = draw.uniform(0.12, 0.5), grey = draw.uniform(0, 1);
  const Vector3d blue(0.80, 0.93, 1.27);
  s.sky_radiance = (blue * (1 - grey) + Vector3d::Ones() * grey) * (share * s.sun_irradiance / M_PI);
  s.suns = {{"sun-low", draw.uniform(5, 18), draw.uniform(0, 360)},
            {"sun-mid", draw.uniform(22, 42), draw.uniform(0, 360)},
            {"sun-high", draw.uniform(48, 70), draw.uniform(0, 360)}};
}

// Returns the azimuth the oblique sources are spread from.
double draw_cameras(Draw& draw, LightScene& s) {
  const double base = draw.uniform(0, 90);
  const char* names[] = {"src-a", "src-b", "src-c", "src-d"};
  for (int k = 0; k < 4; ++k)
    s.cameras.push_back({names[k], "source", draw.uniform(38, 55), base + 90 * k + draw.uniform(-15, 15), draw.uniform(44, 54)});
  s.cameras.push_back({"src-top", "source", draw.uniform(72, 84), draw.uniform(0, 360), draw.uniform(50, 58)});
  // The new views at half the photos' resolution: a view finer than every photo of a surface asks for texture
  // none of them recorded (docs/light.md, "Texture finer than the photos"), which no light model gives back.
  s.cameras.push_back({"new-nadir", "novel", 90, 0, draw.uniform(45, 55), kNovelResolution});
  s.cameras.push_back({"new-grazing", "novel", draw.uniform(10, 13), draw.uniform(0, 360), draw.uniform(40, 50), kNovelResolution});
  s.cameras.push_back({"new-mid", "novel", draw.uniform(25, 65), draw.uniform(0, 360), draw.uniform(40, 50), kNovelResolution});
  return base;
}

// Street-level photos between the oblique ones: without them a wall a grazing new view faces was recorded only
// from 40-55 degrees up and twice as far, 3-4 times coarser across it than the new view, so its texture was lost
// whatever the selection and filter (scene 2001's grazing view: 24.4 dB). They are drawn after every other draw,
// so the scenes drawn before them kept their streets, suns and cameras (and their renders).
void draw_street_level_sources(Draw& draw, LightScene& s, double base) {
  const char* names[] = {"src-low-a", "src-low-b", "src-low-c", "src-low-d"};
  for (int k = 0; k < 4; ++k)
    s.cameras.push_back({names[k], "source", draw.uniform(12, 22), base + 45 + 90 * k + draw.uniform(-15, 15), draw.uniform(42, 52)});
}

}  // namespace

LightScene family_light_scene(std::uint64_t seed) {
  LightScene s;
  s.seed = seed;
  Draw draw(seed);
  draw_ground(draw, s);
  draw_buildings(draw, s);
  draw_light(draw, s);
  const double base = draw_cameras(draw, s);
  draw_street_level_sources(draw, s, base);
  s.pixel_filter = "BLACKMAN_HARRIS";  // Cycles' default filter, 1.5 px wide
  s.filter_width = 1.5;
  return s;
}

// Paving with grout along the buildings, the square, asphalt with a dashed centre line in the street, and the
// outskirts' asphalt, uniform toward the texture's border so that the renderer's stretching stays uniform.
Vector3d family_ground_albedo(const LightScene& scene, double x, double y) {
  const auto& g = scene.ground;
  const Vector3d asphalt(g.asphalt, g.asphalt, 1.04 * g.asphalt);
  if (std::abs(x) > kLightTextureHalf - 6 || std::abs(y) > kLightTextureHalf - 6) return asphalt;
  const double grain = value_noise(x, y, 0.3, scene.seed * 31 + 11) - 0.5;
  if (x > g.patch_box[0] && x < g.patch_box[2] && y > g.patch_box[1] && y < g.patch_box[3])
    return g.patch * (0.8 + 0.4 * value_noise(x, y, 0.8, scene.seed * 31 + 5));
  if (near_building(scene, x, y, 2.5) && std::abs(y) > g.street_half_width) {
    const long i = long(std::floor(x / 0.5)), j = long(std::floor(y / 0.5));
    const double fx = x / 0.5 - double(i), fy = y / 0.5 - double(j);
    if (fx < 0.06 || fy < 0.06) return g.paving * 0.6;  // grout
    return g.paving * (0.75 + 0.5 * cell_random(i, j, scene.seed * 31 + 7) + 0.1 * grain);
  }
  if (std::abs(y) < 0.1 && std::fmod(x + 100, 6) < 3) return {0.72, 0.72, 0.70};  // centre line
  const double a = 1 + 0.3 * (value_noise(x, y, 2.0, scene.seed * 31 + 3) - 0.5) + 0.25 * grain;
  return asphalt * a;
}

}  // namespace umbra::samples
