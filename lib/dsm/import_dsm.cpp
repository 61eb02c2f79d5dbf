#include "dsm/import_dsm.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "dsm/grid_mesh.hpp"
#include "dsm/holes.hpp"
#include "dsm/simplify.hpp"
#include "geo/frame.hpp"
#include "mesh/mesh.hpp"
#include "raycast/scene.hpp"

namespace umbra::dsm {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Grid coordinates (column, row, height) to WGS84.
geo::Geodetic geodetic_of(const geo::MapGrid& grid, const Eigen::Vector3d& grid_point) {
  const Eigen::Vector2d xy(grid.x0 + grid_point.x() * grid.cell, grid.y0 - grid_point.y() * grid.cell);
  return grid.crs.to_geodetic(xy, grid_point.z());
}

std::vector<Eigen::Vector3d> in_frame(const std::vector<geo::Geodetic>& geodetic, const geo::Frame& frame) {
  std::vector<Eigen::Vector3d> points(geodetic.size());
  tbb::parallel_for(std::size_t(0), geodetic.size(), [&](std::size_t v) { points[v] = frame.local_from_geodetic(geodetic[v]); });
  return points;
}

geo::Geodetic centre_of(const DsmRaster& dsm) {
  double sum = 0;
  std::size_t count = 0;
  for (const float h : dsm.heights.pixels)
    if (h == h) sum += h, ++count;
  return geodetic_of(dsm.grid, {0.5 * dsm.grid.width, 0.5 * dsm.grid.height, sum / double(count)});
}

// The mesh's height over each cell centre with a height, cast straight down (along the ellipsoid's normal) in
// the working frame: what umbra-ortho will read back. Returns the report's "height_check".
nlohmann::json check_heights(const mesh::TriangleMesh& working, const geo::Frame& frame, const DsmRaster& dsm,
                             const Image<float>& heights) {
  const raycast::Scene scene(working);
  float top = -INFINITY;
  for (const float h : heights.pixels)
    if (h == h) top = std::max(top, h);
  const int w = heights.width;
  std::vector<double> errors(heights.pixels.size(), NAN);
  tbb::parallel_for(0, heights.height, [&](int j) {
    for (int i = 0; i < w; ++i) {
      const float h = heights.at(i, j);
      if (!(h == h)) continue;
      // A cell centre often lies on an edge of the simplified mesh (edges run between cell centres), and a ray
      // along an edge two faces share can slip between them in float: a miss is cast again a thousandth of a
      // cell away before it counts.
      for (const double nudge : {0.0, 1e-3}) {
        const geo::Geodetic g = geodetic_of(dsm.grid, {i + 0.5 + nudge, j + 0.5 + 0.7 * nudge, double(top) + 10});
        const Eigen::Vector3d origin = frame.local_from_geodetic(g);
        const Eigen::Vector3d below = frame.local_from_geodetic({g.lat_deg, g.lon_deg, g.h_m - 1});
        const Eigen::Vector3d down = (below - origin).normalized();
        const auto hit = scene.intersect(origin, down);
        errors[std::size_t(j) * std::size_t(w) + std::size_t(i)] =
            hit ? frame.geodetic_from_local(origin + hit->distance * down).h_m - h : INFINITY;
        if (hit) break;
      }
    }
  });
  std::vector<double> magnitudes;
  std::size_t missed = 0;
  for (const double e : errors) {
    if (std::isnan(e)) continue;
    if (std::isinf(e)) ++missed;
    else magnitudes.push_back(std::abs(e));
  }
  std::sort(magnitudes.begin(), magnitudes.end());
  auto quantile = [&](double q) {
    return magnitudes.empty() ? 0.0 : magnitudes[std::min(magnitudes.size() - 1, std::size_t(q * double(magnitudes.size())))];
  };
  return {{"cells", magnitudes.size() + missed}, {"missed", missed}, {"median_abs_error_m", quantile(0.5)},
          {"p99_abs_error_m", quantile(0.99)}, {"max_abs_error_m", magnitudes.empty() ? 0.0 : magnitudes.back()}};
}

// The cell under each face's centroid (grid coordinates), as the faces' source index.
std::vector<std::uint32_t> cells_under(const GridMesh& grid_mesh, const std::vector<std::array<std::uint32_t, 3>>& faces,
                                       int width, int height) {
  std::vector<std::uint32_t> cells(faces.size());
  for (std::size_t f = 0; f < faces.size(); ++f) {
    const Eigen::Vector3d c =
        (grid_mesh.points[faces[f][0]] + grid_mesh.points[faces[f][1]] + grid_mesh.points[faces[f][2]]) / 3;
    const int i = std::clamp(int(std::floor(c.x())), 0, width - 1), j = std::clamp(int(std::floor(c.y())), 0, height - 1);
    cells[f] = std::uint32_t(j) * std::uint32_t(width) + std::uint32_t(i);
  }
  return cells;
}

// The mesh over the vertices the faces use, in `frame`.
mesh::TriangleMesh mesh_in(const std::vector<Eigen::Vector3d>& points, const std::vector<std::array<std::uint32_t, 3>>& faces,
                           std::vector<std::uint32_t> source_faces) {
  mesh::TriangleMesh out;
  std::vector<std::uint32_t> index(points.size(), 0xFFFFFFFFu);
  out.faces.reserve(faces.size());
  for (const auto& f : faces) {
    std::array<std::uint32_t, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      std::uint32_t& i = index[f[std::size_t(k)]];
      if (i == 0xFFFFFFFFu) i = std::uint32_t(out.vertices.size()), out.vertices.push_back(points[f[std::size_t(k)]]);
      tri[std::size_t(k)] = i;
    }
    out.faces.push_back(tri);
  }
  out.object_ids.assign(faces.size(), 0);
  out.source_faces = std::move(source_faces);
  return out;
}

}  // namespace

nlohmann::json import_dsm(const ImportDsmOptions& options) {
  const auto start = Clock::now();
  if (options.frame_path.empty() == options.frame_out.empty())
    throw UsageError("give --frame (the output's frame) or --frame-out (a new ENU frame at the DSM's centre)");
  DsmRaster dsm = read_dsm(options.dsm_path, options.read);
  std::optional<geo::Frame> named;
  if (!options.frame_path.empty()) {
    named = geo::Frame::read(options.frame_path);
    if (!named->georeferenced()) fail(options.frame_path, "type", "a DSM's mesh needs a georeferenced frame (enu, utm or ecef)");
  }
  std::vector<Hole> holes = find_holes(dsm.heights);
  if (options.fill_holes) fill_holes(dsm.heights, holes, options.fill_max_cells);
  const double wall_step = options.wall_step_m.value_or(2 * dsm.cell_metres());
  const GridMesh grid_mesh = triangulate_grid(dsm.heights, wall_step);
  summary("triangulated " + std::to_string(grid_mesh.faces.size()) + " faces (" + std::to_string(grid_mesh.walls) +
          " cell edges with walls)");

  std::vector<geo::Geodetic> geodetic(grid_mesh.points.size());
  try {
    tbb::parallel_for(std::size_t(0), geodetic.size(), [&](std::size_t v) { geodetic[v] = geodetic_of(dsm.grid, grid_mesh.points[v]); });
  } catch (const Error& e) {  // a grid outside its own CRS (easting beyond the zone): the file's, say which
    fail(options.dsm_path, "", std::string(e.what()) + " (are the grid's coordinates in " + dsm.grid.crs.name() + "?)");
  }
  // Simplification and the check work in metres with z up: an ENU frame at the DSM's centre.
  const geo::Frame working_frame = geo::Frame::enu(centre_of(dsm));
  const std::vector<Eigen::Vector3d> working = in_frame(geodetic, working_frame);
  std::vector<std::array<std::uint32_t, 3>> faces = grid_mesh.faces;
  nlohmann::json report = {{"input", options.dsm_path}};
  if (options.max_height_error_m > 0) {
    SimplifyReport simplified;
    const auto tiles = options.simplify_tile_cells > 0
                           ? tiles_of_grid(grid_mesh.face_cells, dsm.grid.width, options.simplify_tile_cells)
                           : std::vector<std::uint32_t>{};
    faces = simplify_heightfield(working, faces, grid_mesh.fixed, options.max_height_error_m, &simplified, tiles);
    summary("simplified to " + std::to_string(faces.size()) + " faces in " + shown(simplified.seconds) + " s");
    report["simplification"] = simplified.to_json();
  }
  const std::vector<std::uint32_t> cells =
      options.max_height_error_m > 0 ? cells_under(grid_mesh, faces, dsm.grid.width, dsm.grid.height) : grid_mesh.face_cells;
  report["height_check"] = check_heights(mesh_in(working, faces, cells), working_frame, dsm, dsm.heights);
  // The bound holds at every vertex by construction; the cast rays check it independently, in float.
  const double bound = options.max_height_error_m > 0 ? options.max_height_error_m : 0.0;
  const double worst = report["height_check"]["max_abs_error_m"].get<double>();
  if (worst > bound + 1e-3 || report["height_check"]["missed"].get<std::size_t>() > 0) {
    const std::string warning = "the mesh's height over some cell centres is off by up to " + shown(worst) + " m (" +
                                std::to_string(report["height_check"]["missed"].get<std::size_t>()) + " missed)";
    log("warning: " + warning);
    report["warnings"] = {warning};
  }

  const geo::Frame frame = named ? *named : working_frame;
  mesh::TriangleMesh out = mesh_in(in_frame(geodetic, frame), faces, cells);
  out.validate(options.output);
  mesh::write_ply(options.output, out);
  if (!options.frame_out.empty()) try {
      frame.write(options.frame_out);
    } catch (...) {
      std::filesystem::remove(options.output);  // a mesh without its frame is no output
      throw;
    }

  const auto& g = dsm.grid;
  report["grid"] = {{"crs", g.crs.name()}, {"epsg", g.crs.epsg()}, {"width", g.width}, {"height", g.height},
                    {"cell", g.cell}, {"cell_m", dsm.cell_metres()}, {"x0", g.x0}, {"y0", g.y0}};
  report["nodata_cells"] = dsm.nodata_cells;
  report["geoid_undulation_m"] = dsm.geoid_undulation;
  if (dsm.vertical_cs) report["vertical_cs"] = *dsm.vertical_cs;
  report["holes"] = holes_report(holes, dsm.cell_metres() * dsm.cell_metres());
  report["wall_step_m"] = wall_step;
  report["walls"] = {{"cell_edges", grid_mesh.walls}, {"faces", grid_mesh.wall_faces}};
  report["faces"] = out.num_faces();
  report["vertices"] = out.vertices.size();
  report["frame"] = frame.to_json();
  report["seconds"] = since(start);
  return report;
}

}  // namespace umbra::dsm
