#include "common/scene_options.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/json_reader.hpp"
#include "sun/sun.hpp"

namespace umbra::cli {

Option* SceneOptions::add_views(Command& app, bool required, const std::string& help) {
  views = app.add_option("--views", views_path, help);
  if (required) views->required();
  return views;
}

Option* SceneOptions::add_mesh(Command& app, bool required, const std::string& help) {
  mesh = app.add_option("--mesh", mesh_path, help);
  if (required) mesh->required();
  return mesh;
}

Option* SceneOptions::add_frame(Command& app, const std::string& help) {
  frame = app.add_option("--frame", frame_path, help);
  return frame;
}

Option* SceneOptions::add_view(Command& app, bool repeatable, const std::string& help) {
  view = app.add_option("--view", view_names, help + (repeatable ? " (repeatable)" : ""));
  if (!repeatable) view->expected(1);
  if (views) view->needs(views);
  return view;
}

Option* SceneOptions::add_up(Command& app, const std::string& help) {
  up_option = app.add_option("--up", up, help)->expected(3);
  return up_option;
}

void SceneOptions::add_sun(Command& app, const std::string& purpose) {
  const std::string lead = purpose.empty() ? "" : purpose + ": ";
  toward = app.add_option("--toward-sun", toward_sun, lead + "direction toward the sun in the frame (x y z); default each view's utc_time")
               ->expected(3);
  sun = app.add_option("--sun", sun_path, lead + "sun file: umbra-sun's JSON (its toward_sun_frame)");
  sun->excludes(toward);
}

std::optional<geo::Frame> SceneOptions::read_frame() const {
  if (frame_path.empty()) return std::nullopt;
  return geo::Frame::read(frame_path);
}

std::vector<io::View> SceneOptions::read_views() const {
  std::vector<io::View> all = io::read_views(views_path);
  if (view_names.empty()) return all;
  std::vector<io::View> selected;
  for (const auto& name : view_names) {
    const auto it = std::find_if(all.begin(), all.end(), [&](const io::View& v) { return v.name == name; });
    if (it == all.end()) fail(views_path, "", "no view named '" + name + "' (--view)");
    selected.push_back(*it);
  }
  return selected;
}

io::View SceneOptions::read_view() const {
  if (view_names.size() != 1) throw UsageError("name one view with --view");
  return read_views().front();
}

std::unique_ptr<LoadedMesh> SceneOptions::read_mesh() const {
  auto loaded = std::make_unique<LoadedMesh>();
  loaded->mesh = mesh::read_mesh(mesh_path);
  loaded->scene = std::make_unique<raycast::Scene>(loaded->mesh);
  return loaded;
}

std::optional<Eigen::Vector3d> SceneOptions::given_up() const {
  if (up.size() != 3) return std::nullopt;
  const Eigen::Vector3d u(up[0], up[1], up[2]);
  if (!(u.norm() > 0) || !u.allFinite()) throw UsageError("--up: expected a non-zero direction");
  return u.normalized();
}

Eigen::Vector3d SceneOptions::up_or_default(const std::optional<geo::Frame>& f) const {
  if (const auto u = given_up()) return *u;
  return f ? f->up() : Eigen::Vector3d::UnitZ();
}

Eigen::Vector3d SceneOptions::toward_sun_for(const io::View& v, const std::optional<geo::Frame>& f) const {
  if (toward_sun.size() == 3 && !(Eigen::Vector3d(toward_sun[0], toward_sun[1], toward_sun[2]).norm() > 0))
    throw UsageError("--toward-sun 0 0 0: expected a non-zero direction toward the sun");
  const Eigen::Vector3d d =
      sun_path.empty() ? sun::toward_sun_given_or_of_view(toward_sun, v.name, v.utc_time, f) : read_sun_file(sun_path);
  // A sun given as a direction below the horizon would light the walls that face it through the Earth: the
  // mesh cannot cast the Earth's shadow, so there is no direct light to render (a time does the same check).
  const Eigen::Vector3d up = up_or_default(f);
  const double elevation_deg = std::asin(std::clamp(d.dot(up), -1.0, 1.0)) * 180 / M_PI;
  if (elevation_deg + sun::kSunRadiusDeg <= 0)
    throw Error(std::string(sun_path.empty() ? "--toward-sun" : sun_path) + ": the sun is " + shown(-elevation_deg) +
                " deg below the horizon of up (" + shown(up.x()) + ", " + shown(up.y()) + ", " +
                shown(up.z()) + "): no direct light (give --up if the scene's up is another direction)");
  return d;
}

Eigen::Vector3d read_sun_file(const std::string& path) {
  const nlohmann::json j = read_json_file(path);
  JsonRecord record(j, path);
  const Eigen::Vector3d d = record.vector3("toward_sun_frame");
  if (!(d.norm() > 0)) record.fail("toward_sun_frame", "expected a non-zero direction");
  return d.normalized();
}

Option* add_sun_disc(Command& app, shadow::SunDisc& disc, const std::string& purpose) {
  const std::string prefix = purpose.empty() ? "" : purpose + ": ";
  auto* diameter = app.add_option("--sun-disc", disc.diameter_deg,
                                  prefix + "the sun's angular diameter in degrees, for soft shadow edges (the real sun's:\n"
                                  "0.53); 0: a point, the paper's hard edges")
                       ->check(cli::Range(0.0, 5.0));
  auto* rays = app.add_option("--sun-rays", disc.rays, prefix + "shadow rays over the sun's disc where its centre and rim disagree")
                   ->check(cli::Range(4, 1024));
  if (disc.is_point()) rays->needs(diameter);  // without a disc by default, rays alone would say nothing
  return diameter;
}

Option* add_sky_cache(Command& app, std::string& dir, const std::string& purpose) {
  return app.add_option("--sky-cache", dir,
                        (purpose.empty() ? "" : purpose + ": ") +
                            "folder of sky fields keyed by mesh and sky terms, shared by umbra-fit-light,\n"
                            "umbra-albedo and umbra-render: read when there (checked), cast and stored when not");
}

}  // namespace umbra::cli
