#pragma once
// COLMAP sparse models (cameras, images, points3D) in COLMAP 3.8's binary and text forms.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "camera/camera.hpp"
#include "core/rigid.hpp"

namespace umbra::io {

inline constexpr std::uint64_t kNoPoint3D = std::numeric_limits<std::uint64_t>::max();

struct ColmapCamera {
  std::uint32_t id = 0;
  camera::Camera camera;
};

struct ColmapPoint2D {
  Eigen::Vector2d xy;
  std::uint64_t point3d_id = kNoPoint3D;
};

struct ColmapImage {
  std::uint32_t id = 0;
  Rigid3 cam_from_world;
  std::uint32_t camera_id = 0;
  std::string name;
  std::vector<ColmapPoint2D> points2d;
};

struct ColmapTrackElement {
  std::uint32_t image_id = 0;
  std::uint32_t point2d_idx = 0;
};

// COLMAP's ERROR of a point whose error it never computed.
inline constexpr double kNoColmapError = -1;

struct ColmapPoint3D {
  std::uint64_t id = 0;
  Eigen::Vector3d xyz;
  std::array<std::uint8_t, 3> rgb{0, 0, 0};
  double error = -1;  // COLMAP's stored mean reprojection error over the track, in pixels; -1: none computed
  std::vector<ColmapTrackElement> track;
};

struct ColmapModel {
  std::map<std::uint32_t, ColmapCamera> cameras;
  std::map<std::uint32_t, ColmapImage> images;
  std::map<std::uint64_t, ColmapPoint3D> points3d;
  std::string source;  // the folder it was read from, for messages
};

enum class ColmapFormat { Binary, Text };

// Reads MODEL_DIR/{cameras,images,points3D}.{bin,txt}; the binary form wins when both are there.
// Throws umbra::Error naming the file and the record on any malformed or inconsistent content.
ColmapModel read_colmap_model(const std::filesystem::path& dir);
ColmapModel read_colmap_model(const std::filesystem::path& dir, ColmapFormat format);

ColmapModel read_colmap_binary(const std::filesystem::path& dir);
ColmapModel read_colmap_text(const std::filesystem::path& dir);

// Cross-references: every image's camera exists, every track names an existing image and observation,
// and that observation points back at the 3D point.
void check_consistency(const ColmapModel& model);

// Text form, as COLMAP writes it (17 significant digits, so binary -> text -> binary is exact).
void write_colmap_text(const ColmapModel& model, const std::filesystem::path& dir);

}  // namespace umbra::io
