// CGAL stays in this one translation unit: its templates are slow to compile.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>

#include <map>

#include "core/error.hpp"
#include "mesh/mesh.hpp"

namespace umbra::mesh {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;

// A triangle identified by its three corner positions, independent of vertex numbering and winding.
using TriangleKey = std::array<std::array<double, 3>, 3>;

TriangleKey key_of(const std::array<Point, 3>& corners) {
  TriangleKey key;
  for (int i = 0; i < 3; ++i) key[i] = {corners[i].x(), corners[i].y(), corners[i].z()};
  std::sort(key.begin(), key.end());
  return key;
}

}  // namespace

RepairReport repair_mesh(TriangleMesh& mesh) {
  namespace PMP = CGAL::Polygon_mesh_processing;
  RepairReport report;
  report.input_vertices = mesh.vertices.size();
  report.input_faces = mesh.faces.size();

  std::vector<Point> points;
  points.reserve(mesh.vertices.size());
  for (const auto& v : mesh.vertices) points.emplace_back(v.x(), v.y(), v.z());

  // Zero-area triangles (exactly collinear corners) go first: the soup repair only sees combinatorial defects.
  std::vector<std::vector<std::size_t>> polygons;
  std::map<TriangleKey, std::size_t> first_face_with_key;
  std::vector<std::size_t> kept_faces;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const auto& t = mesh.faces[f];
    const std::array<Point, 3> corners{points[t[0]], points[t[1]], points[t[2]]};
    if (CGAL::collinear(corners[0], corners[1], corners[2])) {
      ++report.degenerate_faces_removed;
      continue;
    }
    polygons.push_back({t[0], t[1], t[2]});
    first_face_with_key.emplace(key_of(corners), f);
    kept_faces.push_back(f);
  }
  const std::size_t before_polygons = polygons.size();
  const std::size_t before_points = points.size();

  // Merges identical points, removes duplicate polygons (either winding) and points no polygon uses.
  PMP::merge_duplicate_points_in_polygon_soup(points, polygons);
  const std::size_t after_merge_points = points.size();
  report.duplicate_vertices_merged = before_points - after_merge_points;
  PMP::merge_duplicate_polygons_in_polygon_soup(points, polygons);
  report.duplicate_faces_removed = before_polygons - polygons.size();
  PMP::remove_isolated_points_in_polygon_soup(points, polygons);
  report.unreferenced_vertices_removed = after_merge_points - points.size();

  // CGAL may reorder: find each surviving triangle's input face by its corners, then restore input order.
  std::vector<std::pair<std::size_t, std::array<std::uint32_t, 3>>> survivors;
  survivors.reserve(polygons.size());
  for (const auto& poly : polygons) {
    if (poly.size() != 3) throw Error("mesh repair: CGAL returned a polygon that is not a triangle");
    const std::array<Point, 3> corners{points[poly[0]], points[poly[1]], points[poly[2]]};
    const auto it = first_face_with_key.find(key_of(corners));
    if (it == first_face_with_key.end()) throw Error("mesh repair: a repaired triangle matches no input face");
    survivors.push_back({it->second, {std::uint32_t(poly[0]), std::uint32_t(poly[1]), std::uint32_t(poly[2])}});
  }
  std::sort(survivors.begin(), survivors.end(), [](const auto& a, const auto& b) { return a.first < b.first; });

  TriangleMesh out;
  out.object_names = mesh.object_names;
  out.vertices.reserve(points.size());
  for (const auto& p : points) out.vertices.emplace_back(p.x(), p.y(), p.z());
  for (const auto& [source, tri] : survivors) {
    out.faces.push_back(tri);
    out.object_ids.push_back(mesh.object_ids[source]);
    out.source_faces.push_back(mesh.source_faces[source]);
  }
  mesh = std::move(out);
  report.output_vertices = mesh.vertices.size();
  report.output_faces = mesh.faces.size();
  return report;
}

}  // namespace umbra::mesh
