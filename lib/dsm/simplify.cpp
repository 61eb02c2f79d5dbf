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
#include <tbb/parallel_for.h>
#include <unordered_map>

#include "core/error.hpp"
#include "core/progress.hpp"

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
  // The removed vertices that lie over face f (seeded after initialize when an earlier pass removed some).
  std::vector<Point>& samples(typename MeshT::FaceHandle f) { return mesh_.property(samples_, f); }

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
          {"vertices_before", vertices_before}, {"vertices_after", vertices_after}, {"tiles", tiles},
          {"faces_after_tiles", faces_after_tiles}, {"tile_seconds", tile_seconds}, {"seam_seconds", seam_seconds},
          {"seconds", seconds}};
}

namespace {

using Face = std::array<std::uint32_t, 3>;

// A simplified piece: its faces over the caller's vertex indices, and per face the removed vertices over it.
struct Piece {
  std::vector<Face> faces;
  std::vector<std::vector<Point>> samples;
};

struct Bound {
  double tolerance = 0, min_area2 = 0;
};

// Simplifies `faces` (with `seeds`: the samples each face carries from an earlier pass, or none), holding the
// vertices `locked` marks.
Piece simplify_piece(const std::vector<Eigen::Vector3d>& points, const std::vector<Face>& faces,
                     const std::vector<std::vector<Point>>* seeds, const std::vector<bool>& locked, const Bound& bound) {
  HeightMesh mesh;
  OpenMesh::VPropHandleT<std::uint32_t> original;
  mesh.add_property(original);
  std::unordered_map<std::uint32_t, HeightMesh::VertexHandle> handles;
  handles.reserve(faces.size());
  auto handle_of = [&](std::uint32_t v) {
    const auto [it, inserted] = handles.try_emplace(v);
    if (inserted) {
      it->second = mesh.add_vertex(Point(points[v].x(), points[v].y(), points[v].z()));
      mesh.property(original, it->second) = v;
      if (locked[v]) mesh.status(it->second).set_locked(true);
    }
    return it->second;
  };
  for (const auto& f : faces)
    if (!mesh.add_face(handle_of(f[0]), handle_of(f[1]), handle_of(f[2])).is_valid())
      throw Error("simplification: the mesh is not a manifold (face " + std::to_string(&f - faces.data()) + ")");

  OpenMesh::Decimater::DecimaterT<HeightMesh> decimater(mesh);
  OpenMesh::Decimater::ModQuadricT<HeightMesh>::Handle quadric;
  typename ModVerticalErrorT<HeightMesh>::Handle vertical;
  decimater.add(quadric);
  decimater.add(vertical);
  decimater.module(quadric).unset_max_err();
  auto& module = decimater.module(vertical);
  module.set_bound(bound.tolerance, bound.min_area2);
  if (!decimater.initialize()) throw Error("simplification: OpenMesh's decimater did not initialise");
  if (seeds)
    for (std::size_t f = 0; f < faces.size(); ++f) module.samples(mesh.face_handle(int(f))) = (*seeds)[f];
  decimater.decimate();
  mesh.garbage_collection();

  Piece piece;
  piece.faces.reserve(mesh.n_faces());
  piece.samples.reserve(mesh.n_faces());
  for (const auto f : mesh.faces()) {
    Face tri{};
    int k = 0;
    for (const auto v : mesh.fv_range(f)) tri[std::size_t(k++)] = mesh.property(original, v);
    piece.faces.push_back(tri);
    piece.samples.push_back(std::move(module.samples(f)));
  }
  return piece;
}

// Each tile's faces, and which vertices more than one tile uses.
std::vector<std::vector<Face>> split_into_tiles(const std::vector<Face>& faces, const std::vector<std::uint32_t>& face_tiles,
                                               std::size_t vertices, std::vector<bool>& shared) {
  shared.assign(vertices, false);
  if (face_tiles.empty()) return {};
  std::vector<std::vector<Face>> by_tile(*std::max_element(face_tiles.begin(), face_tiles.end()) + 1);
  constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> tile_of_vertex(vertices, kNone);
  for (std::size_t f = 0; f < faces.size(); ++f) {
    by_tile[face_tiles[f]].push_back(faces[f]);
    for (const auto v : faces[f]) {
      if (tile_of_vertex[v] == kNone) tile_of_vertex[v] = face_tiles[f];
      else if (tile_of_vertex[v] != face_tiles[f]) shared[v] = true;
    }
  }
  by_tile.erase(std::remove_if(by_tile.begin(), by_tile.end(), [](const auto& t) { return t.empty(); }), by_tile.end());
  return by_tile;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

std::vector<std::uint32_t> tiles_of_grid(const std::vector<std::uint32_t>& face_cells, int width, int tile) {
  if (width <= 0 || tile <= 0) throw Error("simplification: tiles need a positive grid width and tile size");
  const std::uint32_t across = std::uint32_t((width + tile - 1) / tile);
  std::vector<std::uint32_t> tiles(face_cells.size());
  for (std::size_t f = 0; f < face_cells.size(); ++f) {
    const std::uint32_t i = face_cells[f] % std::uint32_t(width), j = face_cells[f] / std::uint32_t(width);
    tiles[f] = (j / std::uint32_t(tile)) * across + i / std::uint32_t(tile);
  }
  return tiles;
}

std::vector<Face> simplify_heightfield(const std::vector<Eigen::Vector3d>& points, const std::vector<Face>& faces,
                                       const std::vector<bool>& fixed, double max_height_error, SimplifyReport* report,
                                       const std::vector<std::uint32_t>& face_tiles) {
  if (!(max_height_error > 0)) throw Error("simplification: the height error bound must be positive");
  if (!face_tiles.empty() && face_tiles.size() != faces.size()) throw Error("simplification: one tile per face expected");
  for (const auto& f : faces)
    for (const auto v : f)
      if (v >= points.size()) throw Error("simplification: face " + std::to_string(&f - faces.data()) + " names no vertex");
  const auto start = std::chrono::steady_clock::now();
  // The smallest ground area a face may keep: far below any cell's, far above rounding.
  Eigen::Vector2d lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
  for (const auto& p : points) lo = lo.cwiseMin(p.head<2>()), hi = hi.cwiseMax(p.head<2>());
  const double extent = (hi - lo).norm();
  const Bound bound{max_height_error, 1e-10 * extent * extent / std::max<double>(1.0, double(points.size()))};

  std::vector<bool> shared;
  const auto tiles = split_into_tiles(faces, face_tiles, points.size(), shared);
  Piece whole;
  std::size_t faces_after_tiles = faces.size();
  double tile_seconds = 0;
  if (tiles.size() > 1) {
    std::vector<bool> held = shared;
    for (std::size_t v = 0; v < held.size(); ++v) held[v] = held[v] || fixed[v];
    std::vector<Piece> pieces(tiles.size());
    Progress progress("simplifying tiles", tiles.size(), "tiles");
    tbb::parallel_for(std::size_t(0), tiles.size(), std::size_t(1), [&](std::size_t t) {
      pieces[t] = simplify_piece(points, tiles[t], nullptr, held, bound);
      progress.advance();
    });
    progress.done();
    std::vector<Face> joined;
    std::vector<std::vector<Point>> seeds;
    for (auto& piece : pieces) {
      joined.insert(joined.end(), piece.faces.begin(), piece.faces.end());
      for (auto& s : piece.samples) seeds.push_back(std::move(s));
    }
    faces_after_tiles = joined.size();
    tile_seconds = seconds_since(start);
    // The tiles have done their insides: only the seams they held move now, which costs a fiftieth of a
    // pass over every vertex (Giza, 600 x 600 cells: 0.6 s against 11 s) for 2% more faces.
    std::vector<bool> inside = fixed;
    for (std::size_t v = 0; v < inside.size(); ++v) inside[v] = inside[v] || !shared[v];
    whole = simplify_piece(points, joined, &seeds, inside, bound);
  } else {
    whole = simplify_piece(points, faces, nullptr, fixed, bound);
  }

  if (report) {
    std::vector<bool> used(points.size(), false);
    for (const auto& f : whole.faces)
      for (const auto v : f) used[v] = true;
    report->faces_before = faces.size();
    report->faces_after = whole.faces.size();
    report->vertices_before = points.size();
    report->vertices_after = std::size_t(std::count(used.begin(), used.end(), true));
    report->max_height_error = max_height_error;
    report->tiles = std::max<std::size_t>(1, tiles.size());
    report->faces_after_tiles = faces_after_tiles;
    report->seconds = seconds_since(start);
    report->tile_seconds = tile_seconds;
    report->seam_seconds = report->seconds - tile_seconds;
  }
  return whole.faces;
}

}  // namespace umbra::dsm
