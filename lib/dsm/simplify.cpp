#include "dsm/simplify.hpp"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModBaseT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

#include "core/error.hpp"

namespace umbra::dsm {

namespace {

struct DoubleTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Status);
  EdgeAttributes(OpenMesh::Attributes::Status);
  FaceAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal);
};
using HeightMesh = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;
using Point = HeightMesh::Point;

// Twice the signed area of the triangle's shadow on the ground (positive: counter-clockwise from above).
double ground_area2(const Point& a, const Point& b, const Point& c) {
  return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

// A triangle seen from above, set up for many point queries: two barycentric coordinates and the height are
// linear functions of the ground position.
struct GroundTriangle {
  OpenMesh::FaceHandle face;
  std::array<double, 3> wa{}, wb{}, z{};  // value = k[0] + k[1] x + k[2] y
  bool usable = false;                    // not standing on its edge

  GroundTriangle(OpenMesh::FaceHandle f, const Point& a, const Point& b, const Point& c, double min_area2) : face(f) {
    const double area = ground_area2(a, b, c);
    if (!(area > min_area2)) return;
    usable = true;
    // wa = ((b - p) x (c - p)) / area, wb = ((c - p) x (a - p)) / area, expanded in p = (x, y).
    wa = {(b[0] * c[1] - b[1] * c[0]) / area, (b[1] - c[1]) / area, (c[0] - b[0]) / area};
    wb = {(c[0] * a[1] - c[1] * a[0]) / area, (c[1] - a[1]) / area, (a[0] - c[0]) / area};
    for (int k = 0; k < 3; ++k) {
      const double wc = (k == 0 ? 1.0 : 0.0) - wa[std::size_t(k)] - wb[std::size_t(k)];
      z[std::size_t(k)] = wa[std::size_t(k)] * a[2] + wb[std::size_t(k)] * b[2] + wc * c[2];
    }
  }
  static double at(const std::array<double, 3>& k, const Point& p) { return k[0] + k[1] * p[0] + k[2] * p[1]; }
  // The surface's height over p, or nothing when p is not over this triangle.
  std::optional<double> height_over(const Point& p) const {
    if (!usable) return std::nullopt;
    constexpr double slack = -1e-9;
    const double a = at(wa, p), b = at(wb, p);
    if (a < slack || b < slack || 1 - a - b < slack) return std::nullopt;
    return at(z, p);
  }
};

// The vertical-error bound as a binary decimation module: each face carries the removed vertices that lie over
// it; a collapse is legal when, with v0 moved onto v1, no new face folds over or is a needle and each of those
// vertices (and v0 itself) lies over one of the new faces within the bound.
template <class MeshT>
class ModVerticalErrorT : public OpenMesh::Decimater::ModBaseT<MeshT> {
 public:
  DECIMATING_MODULE(ModVerticalErrorT, MeshT, VerticalError);

  explicit ModVerticalErrorT(MeshT& mesh) : Base(mesh, true), mesh_(Base::mesh()) { mesh_.add_property(samples_); }
  ~ModVerticalErrorT() override { mesh_.remove_property(samples_); }

  void set_bound(double tolerance, double min_area2) { tolerance_ = tolerance, min_area2_ = min_area2; }

  void initialize() override {
    for (const auto f : mesh_.faces()) mesh_.property(samples_, f).clear();
  }

  float collapse_priority(const CollapseInfo& ci) override {
    ring_.clear();
    bool legal = true;
    for (const auto f : mesh_.vf_range(ci.v0)) {
      if (f == ci.fl || f == ci.fr) continue;
      const auto corners = corners_of(f, ci.v0, ci.p1);
      if (!well_shaped(corners)) {
        legal = false;
        break;
      }
      ring_.emplace_back(f, corners[0], corners[1], corners[2], min_area2_);
    }
    // Each face's samples are tried first against that face, which usually still lies under them; the search
    // over the whole ring is for the few that moved.
    for (auto f = mesh_.vf_iter(ci.v0); legal && f.is_valid(); ++f) {
      const GroundTriangle* own = nullptr;
      for (const auto& t : ring_)
        if (t.face == *f) own = &t;
      for (const Point& p : mesh_.property(samples_, *f))
        if (!(own && within_bound(p, *own)) && !within_bound(p)) {
          legal = false;
          break;
        }
    }
    if (legal) legal = within_bound(ci.p0);
    return legal ? float(Base::LEGAL_COLLAPSE) : float(Base::ILLEGAL_COLLAPSE);
  }

  void postprocess_collapse(const CollapseInfo& ci) override {
    pending_.clear();
    ring_.clear();
    for (const auto f : mesh_.vf_range(ci.v1)) {
      const auto corners = corners_of(f, ci.v1, mesh_.point(ci.v1));
      ring_.emplace_back(f, corners[0], corners[1], corners[2], min_area2_);
      take_samples(f);
    }
    for (const auto f : {ci.fl, ci.fr})
      if (f.is_valid()) take_samples(f);
    pending_.push_back(ci.p0);
    for (const Point& p : pending_) mesh_.property(samples_, face_under(p)).push_back(p);
  }

 private:
  // The face's corners with `moved` standing at `at`.
  std::array<Point, 3> corners_of(typename MeshT::FaceHandle f, typename MeshT::VertexHandle moved, const Point& at) const {
    std::array<Point, 3> corners;
    int k = 0;
    for (const auto v : mesh_.fv_range(f)) corners[std::size_t(k++)] = v == moved ? at : mesh_.point(v);
    return corners;
  }
  void take_samples(typename MeshT::FaceHandle f) {
    auto& samples = mesh_.property(samples_, f);
    pending_.insert(pending_.end(), samples.begin(), samples.end());
    samples.clear();
  }
  // Counter-clockwise from above and no needle: twice the ground area at least kMinShape times the longest
  // ground edge squared. Needles make the barycentric test unstable and let a fan wind over itself.
  bool well_shaped(const std::array<Point, 3>& t) const {
    constexpr double kMinShape = 1e-3;
    auto squared = [](const Point& p, const Point& q) { return (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]); };
    const double longest = std::max({squared(t[0], t[1]), squared(t[1], t[2]), squared(t[2], t[0])});
    return ground_area2(t[0], t[1], t[2]) > std::max(min_area2_, kMinShape * longest);
  }
  bool within_bound(const Point& p, const GroundTriangle& t) const {
    const auto z = t.height_over(p);
    return z && std::abs(*z - p[2]) <= tolerance_;
  }
  bool within_bound(const Point& p) const {
    for (const auto& t : ring_)
      if (within_bound(p, t)) return true;
    return false;
  }
  // The face over which p lies (rounding: the one whose barycentric coordinates it misses least).
  typename MeshT::FaceHandle face_under(const Point& p) const {
    typename MeshT::FaceHandle best = ring_.front().face;
    double best_miss = -std::numeric_limits<double>::infinity();
    for (const auto& t : ring_) {
      if (!t.usable) continue;
      const double a = GroundTriangle::at(t.wa, p), b = GroundTriangle::at(t.wb, p);
      const double miss = std::min({a, b, 1 - a - b});
      if (miss >= 0) return t.face;
      if (miss > best_miss) best_miss = miss, best = t.face;
    }
    return best;
  }

  MeshT& mesh_;
  double tolerance_ = 0, min_area2_ = 0;
  OpenMesh::FPropHandleT<std::vector<Point>> samples_;
  std::vector<Point> pending_;
  std::vector<GroundTriangle> ring_;
};

}  // namespace

nlohmann::json SimplifyReport::to_json() const {
  return {{"max_height_error_m", max_height_error}, {"faces_before", faces_before}, {"faces_after", faces_after},
          {"vertices_before", vertices_before}, {"vertices_after", vertices_after}, {"seconds", seconds}};
}

std::vector<std::array<std::uint32_t, 3>> simplify_heightfield(const std::vector<Eigen::Vector3d>& points,
                                                               const std::vector<std::array<std::uint32_t, 3>>& faces,
                                                               const std::vector<bool>& fixed, double max_height_error,
                                                               SimplifyReport* report) {
  if (!(max_height_error > 0)) throw Error("simplification: the height error bound must be positive");
  const auto start = std::chrono::steady_clock::now();
  HeightMesh mesh;
  OpenMesh::VPropHandleT<std::uint32_t> original;
  mesh.add_property(original);
  std::vector<HeightMesh::VertexHandle> handles(points.size());
  for (std::size_t v = 0; v < points.size(); ++v) {
    handles[v] = mesh.add_vertex(Point(points[v].x(), points[v].y(), points[v].z()));
    mesh.property(original, handles[v]) = std::uint32_t(v);
    if (fixed[v]) mesh.status(handles[v]).set_locked(true);
  }
  for (const auto& f : faces)
    if (!mesh.add_face(handles[f[0]], handles[f[1]], handles[f[2]]).is_valid())
      throw Error("simplification: the mesh is not a manifold (face " + std::to_string(&f - faces.data()) + ")");
  // The smallest ground area a face may keep: far below any cell's, far above rounding.
  Eigen::Vector2d lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
  for (const auto& p : points) lo = lo.cwiseMin(p.head<2>()), hi = hi.cwiseMax(p.head<2>());
  const double extent = (hi - lo).norm();
  const double min_area2 = 1e-10 * extent * extent / std::max<double>(1.0, double(points.size()));

  OpenMesh::Decimater::DecimaterT<HeightMesh> decimater(mesh);
  OpenMesh::Decimater::ModQuadricT<HeightMesh>::Handle quadric;
  typename ModVerticalErrorT<HeightMesh>::Handle vertical;
  decimater.add(quadric);
  decimater.add(vertical);
  decimater.module(quadric).unset_max_err();
  decimater.module(vertical).set_bound(max_height_error, min_area2);
  if (!decimater.initialize()) throw Error("simplification: OpenMesh's decimater did not initialise");
  decimater.decimate();
  mesh.garbage_collection();

  std::vector<std::array<std::uint32_t, 3>> kept;
  kept.reserve(mesh.n_faces());
  for (const auto f : mesh.faces()) {
    std::array<std::uint32_t, 3> tri{};
    int k = 0;
    for (const auto v : mesh.fv_range(f)) tri[std::size_t(k++)] = mesh.property(original, v);
    kept.push_back(tri);
  }
  if (report) {
    report->faces_before = faces.size();
    report->faces_after = kept.size();
    report->vertices_before = points.size();
    report->vertices_after = mesh.n_vertices();
    report->max_height_error = max_height_error;
    report->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return kept;
}

}  // namespace umbra::dsm
