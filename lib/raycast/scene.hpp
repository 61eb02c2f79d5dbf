#pragma once
// The Embree scene of a triangle mesh. Geometry stays in double in the mesh; Embree gets float coordinates
// relative to a local origin (the median vertex: where the bulk of the model is), so that UTM or ECEF magnitudes
// lose no precision.
#include <Eigen/Core>
#include <array>
#include <limits>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "core/rigid.hpp"
#include "mesh/mesh.hpp"

namespace umbra::raycast {

struct Hit {
  std::uint32_t face;  // index into the mesh's faces
  double distance;     // along the unit ray direction, world units
  Eigen::Vector3d geometric_normal;  // unit, from the triangle's winding
};

class Scene {
 public:
  explicit Scene(const mesh::TriangleMesh& mesh);
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  // First hit of the ray origin + t·direction (direction unit, world frame), t in [t_near, t_far].
  std::optional<Hit> intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_near = 0,
                               double t_far = std::numeric_limits<double>::infinity()) const;
  // Up to 16 rays at once (Embree's packet path); `valid` marks the lanes in use.
  void intersect16(const std::array<Eigen::Vector3d, 16>& origins, const std::array<Eigen::Vector3d, 16>& directions,
                   const std::array<bool, 16>& valid, std::array<std::optional<Hit>, 16>& hits) const;

  // The same query where only the face and the distance count (item buffers): `faces` gets kNoFace on the lanes
  // that hit nothing or are not in use.
  static constexpr std::uint32_t kNoFace = 0xFFFFFFFFu;
  void intersect16(const std::array<Eigen::Vector3d, 16>& origins, const std::array<Eigen::Vector3d, 16>& directions,
                   const std::array<bool, 16>& valid, std::array<std::uint32_t, 16>& faces,
                   std::array<float, 16>& distances) const;
  // Whether anything is hit along origin + t·direction, t in [t_near, t_far]: Embree's any-hit query, cheaper
  // than intersect() where only the answer counts (shadow rays).
  bool occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_near = 0,
                double t_far = std::numeric_limits<double>::infinity()) const;
  // Up to 16 of them at once; `blocked` is false on the lanes not in use.
  void occluded16(const std::array<Eigen::Vector3d, 16>& origins, const std::array<Eigen::Vector3d, 16>& directions,
                  const std::array<bool, 16>& valid, double t_near, std::array<bool, 16>& blocked) const;

  // Where origin + t·direction meets the plane of `face`, in double from the mesh's own vertices: Embree's
  // float hit is good to about 1e-7 of the range (0.1 m at 700 km), this to the doubles' precision. Returns
  // `near_distance` where the ray runs along the plane or the plane's answer is not near it (a sliver face).
  double exact_distance(std::uint32_t face, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                        double near_distance) const;

  const LocalOrigin& local_origin() const { return origin_; }
  const mesh::TriangleMesh& mesh() const { return mesh_; }

 private:
  // The packet query behind both intersect16: the face and its exact_distance per lane.
  void trace16(const std::array<Eigen::Vector3d, 16>& origins, const std::array<Eigen::Vector3d, 16>& directions,
               const std::array<bool, 16>& valid, std::array<std::uint32_t, 16>& faces,
               std::array<double, 16>& distances) const;

  struct Impl;
  std::unique_ptr<Impl> impl_;
  const mesh::TriangleMesh& mesh_;
  // Per face, its plane n·(x - local origin) = offset: a hit's normal and exact distance cost one load and two
  // dot products, not three vertex loads and a cross product (32 bytes, half a cache line).
  struct FacePlane {
    Eigen::Vector3d normal;
    double offset = 0;
  };
  std::vector<FacePlane> planes_;
  LocalOrigin origin_;
  double extent_ = 0;  // the diagonal of the mesh's bounds
};

}  // namespace umbra::raycast
