#include <catch2/catch.hpp>

#include "mesh/shapes.hpp"
#include "ortho/ortho.hpp"

using namespace umbra;
using Eigen::Vector3d;

namespace {

// A 100 m ground square with a 20 x 20 x 30 m tower in its middle, in the ENU frame of a Giza-like origin.
mesh::TriangleMesh ground_and_tower() { return mesh::box_on_ground(50, 10, 30); }

}  // namespace

TEST_CASE("DSM of a tower on flat ground: exact heights, georeferenced grid", "[ortho]") {
  const auto mesh = ground_and_tower();
  const raycast::Scene scene(mesh);
  const auto frame = geo::Frame::enu({29.97, 31.13, 70});
  const auto crs = geo::Crs::utm_for(frame.origin());
  const auto grid = ortho::grid_over(mesh, frame, crs, 1.0);
  CHECK(grid.width >= 100);
  CHECK(grid.width <= 104);  // 100 m and the turn of the UTM grid against true north
  const auto products = ortho::render_products(scene, mesh, frame, grid, std::nullopt);
  const Eigen::Vector2d centre = crs.from_geodetic(frame.origin());
  const auto cell_of = [&](const Eigen::Vector2d& xy) {
    return std::pair{int((xy.x() - grid.x0) / grid.cell), int((grid.y0 - xy.y()) / grid.cell)};
  };
  const auto [ci, cj] = cell_of(centre);
  CHECK(products.dsm.at(ci, cj) == Approx(100.0).margin(1e-3));  // tower top: 70 + 30 above the ellipsoid
  const auto [gi, gj] = cell_of(centre + Eigen::Vector2d(30, -25));
  // The ground plane is the tangent plane at the origin: 30-40 m away it lies below the ellipsoid by d²/2R.
  const double drop = (30.0 * 30 + 25.0 * 25) / (2 * 6.371e6);
  CHECK(products.dsm.at(gi, gj) == Approx(70.0 + drop).margin(2e-4));
  std::size_t valid = 0;
  for (const float h : products.dsm.pixels) valid += std::isfinite(h);
  CHECK(valid == Approx(100 * 100).epsilon(0.02));  // the 100 m square, 1 m cells
  CHECK(products.ortho.pixels.empty());
}

TEST_CASE("orthoimage: the tower hides ground from an oblique view, which is left as nodata", "[ortho]") {
  const auto mesh = ground_and_tower();
  const raycast::Scene scene(mesh);
  const auto frame = geo::Frame::enu({29.97, 31.13, 70});
  const auto grid = ortho::grid_over(mesh, frame, geo::Crs::utm_for(frame.origin()), 1.0);
  // A camera 200 m east and 150 m up, looking at the tower's foot; image: its column index.
  const Vector3d eye(200, 0, 150), target(0, 0, 0);
  const Vector3d z = (target - eye).normalized(), x = Vector3d(0, 1, 0).cross(z).normalized(), y = z.cross(x);
  Eigen::Matrix3d r;
  r << x.transpose(), y.transpose(), z.transpose();
  const sensor::CentralSensor camera(camera::Camera(camera::Model::SimplePinhole, 400, 300, {300, 200, 150}),
                                     Rigid3{Eigen::Quaterniond(r), -(r * eye)});
  Image<float> image(400, 300, 1);
  for (int v = 0; v < 300; ++v)
    for (int u = 0; u < 400; ++u) image.at(u, v) = float(u);
  const auto products = ortho::render_products(scene, mesh, frame, grid, ortho::Source{&camera, &image});
  CHECK(products.cells_hidden > 200);  // the ground west of the tower
  CHECK(products.cells_seen > 5000);
  // A seen cell carries the image value where its surface point projects.
  int checked = 0;
  for (int j = 0; j < grid.height; j += 7)
    for (int i = 0; i < grid.width; i += 7) {
      if (std::isnan(products.ortho.at(i, j))) continue;
      const auto ray = sensor::OrthoSensor(grid, frame, 200, -50).ray({i + 0.5, j + 0.5});
      const auto hit = scene.intersect(ray->origin, ray->direction);
      REQUIRE(hit);
      const auto pixel = camera.project(ray->origin + hit->distance * ray->direction);
      REQUIRE(pixel);
      CHECK(products.ortho.at(i, j) == Approx(pixel->x() - 0.5).margin(1e-3));
      ++checked;
    }
  CHECK(checked > 50);
}
