#include "ortho/ortho_job.hpp"

#include <cmath>

#include "core/error.hpp"
#include "geo/geotiff.hpp"
#include "io/image.hpp"
#include "io/views.hpp"
#include "ortho/ortho.hpp"
#include "sensor/view_sensor.hpp"

namespace umbra::ortho {

namespace {

geo::Crs crs_of(const OrthoOptions& o, const geo::Frame& frame, const mesh::TriangleMesh& mesh) {
  if (o.crs == "geographic") return geo::Crs::geographic();
  if (o.zone) {
    const bool north = o.hemisphere.empty() ? frame.geodetic_from_local({0, 0, 0}).lat_deg >= 0 : o.hemisphere == "north";
    return geo::Crs::utm(o.zone, north);
  }
  const auto [lo, hi] = mesh.bounds();
  return geo::Crs::utm_for(frame.geodetic_from_local(0.5 * (lo + hi)));
}

geo::MapGrid grid_of(const OrthoOptions& o, const geo::Frame& frame, const mesh::TriangleMesh& mesh) {
  if (!o.like_path.empty()) {
    const geo::MapGrid grid = geo::read_geotiff_info(o.like_path).grid;
    if (double(grid.width) * grid.height > 4e8) fail(o.like_path, "", "grid too large (over 4e8 cells)");
    return grid;
  }
  const geo::Crs crs = crs_of(o, frame, mesh);
  if (o.bounds) return grid_from_bounds(crs, *o.bounds, o.cell);
  return grid_over(mesh, frame, crs, o.cell);
}

// Object id + 1 per cell as uint32 (0: no model): float32 ids were exact only up to 2^24.
void write_objects(const std::string& path, const Products& products, const mesh::TriangleMesh& mesh,
                   const geo::MapGrid& grid) {
  Image<std::uint32_t> objects(grid.width, grid.height, 1, 0);
  for (std::size_t i = 0; i < objects.pixels.size(); ++i)
    if (const auto face = products.ids.pixels[i]) objects.pixels[i] = mesh.object_ids[face - 1] + 1;
  geo::write_geotiff(path, objects, grid);
}

}  // namespace

nlohmann::json run_ortho(const OrthoOptions& o) {
  if (o.dsm_path.empty() && o.ortho_path.empty() && o.objects_path.empty())
    throw UsageError("nothing to write: give --dsm, --objects and/or --ortho");
  const geo::Frame frame = geo::Frame::read(o.frame_path);
  if (!frame.georeferenced() || !frame.cartesian())
    fail(o.frame_path, "type", "products need a georeferenced Cartesian frame (enu or ecef); convert with umbra-georef");
  const mesh::TriangleMesh mesh = mesh::read_mesh(o.mesh_path);
  const raycast::Scene scene(mesh);
  const geo::MapGrid grid = grid_of(o, frame, mesh);

  std::unique_ptr<sensor::Sensor> source_sensor;
  Image<float> source_image;
  std::optional<Source> source;
  if (!o.ortho_path.empty()) {
    const io::View v = io::find_view(o.views_path, o.view_name);
    source_sensor = sensor::make_sensor(v, frame);
    // The values the image stores (a 12-bit count in 16-bit words stays that count), as GIS tools keep them.
    source_image = io::to_gray(io::read_image_values(v.image));
    if (source_image.width != v.width() || source_image.height != v.height())
      fail(v.image, "", "image size differs from its camera's");
    source = Source{source_sensor.get(), &source_image};
  }
  const Products products = render_products(scene, mesh, frame, grid, source);
  if (!o.dsm_path.empty()) geo::write_geotiff(o.dsm_path, products.dsm, grid, o.nodata);
  if (!o.ortho_path.empty()) geo::write_geotiff(o.ortho_path, products.ortho, grid, o.nodata);
  if (!o.objects_path.empty()) write_objects(o.objects_path, products, mesh, grid);
  nlohmann::json report = {{"crs", grid.crs.name()}, {"epsg", grid.crs.epsg()}, {"width", grid.width},
                           {"height", grid.height}, {"x0", grid.x0}, {"y0", grid.y0}, {"cell", grid.cell},
                           {"seconds", products.seconds}, {"cells_seen_by_source", products.cells_seen},
                           {"cells_hidden_from_source", products.cells_hidden}};
  if (!o.like_path.empty()) report["like"] = o.like_path;
  return report;
}

}  // namespace umbra::ortho
