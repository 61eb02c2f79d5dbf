#pragma once
// The light reference's scenes (issues 14 and 33): what umbra-make-light-scene writes for Blender's Cycles to
// render. The classic scene is the one the light model was tuned on; the family (one scene per seed) varies the
// streets, heights, roofs, albedos, textures, skies, suns and views widely, so that the model can be tuned on some
// scenes and reported on others it never saw.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mesh/mesh.hpp"

namespace umbra::samples {

struct LightBuilding {
  Eigen::Vector3d lo, hi;  // the walls' box; a gable roof rises above hi.z()
  std::string name;
  Eigen::Vector3d wall, roof;  // linear reflectances
  double gable_pitch_deg = 0;  // 0: a flat roof
  bool ridge_along_x = true;
  double wall_texture_contrast = 0;  // the walls' albedo varies by +-contrast (relative) ...
  double wall_texture_scale = 0;     // ... with features this size (metres); Blender's noise texture
};

struct LightSun {
  std::string name;
  double elevation_deg, azimuth_deg;  // azimuth from +y (north) toward +x (east)
};

struct LightCamera {
  std::string name;
  std::string role;  // "source" (a photo umbra takes as input) or "novel" (a view umbra renders)
  double elevation_deg, azimuth_deg, distance;
  double resolution = 1;  // the image's size and focal length against kLightWidth x kLightHeight and kLightFocal
};

// The ground of a family scene: a street along x, paving along the buildings, a patch of lawn or sand.
struct GroundStyle {
  double street_half_width = 0;
  double asphalt = 0.13;
  Eigen::Vector3d paving{0.28, 0.27, 0.25};
  Eigen::Vector3d patch{0.07, 0.17, 0.05};
  Eigen::Vector4d patch_box{15, -25, 28, -8};  // x0, y0, x1, y1
};

struct LightScene {
  std::uint64_t seed = 0;  // 0: the classic scene
  std::vector<LightBuilding> buildings;
  std::vector<LightSun> suns;
  std::vector<LightCamera> cameras;
  GroundStyle ground;
  double sun_irradiance = 4.0;
  Eigen::Vector3d sky_radiance{0.30, 0.34, 0.42};
  std::string pixel_filter = "BOX";  // Cycles' pixel filter: BOX (as umbra's k x k) or BLACKMAN_HARRIS
  double filter_width = 1.0;         // pixels
};

// The scene the light model was tuned on: four boxes, one 3 m street, three suns from 60 to 8 degrees.
LightScene classic_light_scene();
// One scene of the family (seed >= 1): 5-12 buildings along a street 3-14 m wide, flat and gable roofs,
// albedos 0.05-0.8, coloured and textured walls, three suns 5-70 degrees, new views from nadir to 10 degrees.
LightScene family_light_scene(std::uint64_t seed);

constexpr double kLightGroundHalf = 100;  // the ground plane's half size: no camera sees its edge
constexpr double kLightTextureHalf = 40;  // the texture covers [-40, 40]², stretched beyond (uniform there)
constexpr double kLightTexel = 0.1;
constexpr int kLightWidth = 320, kLightHeight = 240;
constexpr double kLightFocal = 300;

Eigen::Vector3d toward(const LightSun& s);
mesh::TriangleMesh build_light_mesh(const LightScene& scene);
// The ground's albedo (linear RGB) at (x, y).
Eigen::Vector3d ground_albedo(const LightScene& scene, double x, double y);
Eigen::Vector3d family_ground_albedo(const LightScene& scene, double x, double y);
// Whether (x, y) lies within `margin` of a building's footprint.
bool near_building(const LightScene& scene, double x, double y, double margin);
// A reproducible value in [0, 1) per integer cell and seed, and smooth noise of cells `size` metres wide.
double cell_random(long i, long j, std::uint64_t seed);
double value_noise(double x, double y, double size, std::uint64_t seed);

}  // namespace umbra::samples
