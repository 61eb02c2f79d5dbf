#pragma once
// The options most tools share, declared once with one meaning and one help text: the views, the mesh, the
// frame, which views, the scene's up and the sun. Each tool adds the ones it takes; `load` reads them with errors
// that name the file.
#include "common/command.hpp"
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "geo/frame.hpp"
#include "io/views.hpp"
#include "mesh/mesh.hpp"
#include "raycast/scene.hpp"
#include "shadow/sun_disc.hpp"

namespace umbra::cli {

// The mesh with its ray caster.
struct LoadedMesh {
  mesh::TriangleMesh mesh;
  std::unique_ptr<raycast::Scene> scene;  // over `mesh`, which must not move: hold LoadedMesh by pointer/reference
};

struct SceneOptions {
  std::string views_path, mesh_path, frame_path, sun_path;
  std::vector<std::string> view_names;  // --view: only these (repeatable)
  std::vector<double> up, toward_sun;   // 3 numbers when given

  Option* views = nullptr;
  Option* mesh = nullptr;
  Option* frame = nullptr;
  Option* view = nullptr;
  Option* up_option = nullptr;
  Option* toward = nullptr;
  Option* sun = nullptr;

  Option* add_views(Command& app, bool required = true, const std::string& help = "views file (JSON Lines; '-' for stdin)");
  Option* add_mesh(Command& app, bool required = true, const std::string& help = "the model: a triangle mesh (umbra-import-mesh output or any mesh it reads)");
  Option* add_frame(Command& app, const std::string& help = "the scene's frame file (needed by RPC views, and for a sun from a time)");
  // --view NAME; `repeatable` lets several be named.
  Option* add_view(Command& app, bool repeatable, const std::string& help = "only the view with this name");
  Option* add_up(Command& app, const std::string& help = "the scene's up (x y z); default the frame's, else +z");
  // --toward-sun x y z or --sun FILE (umbra-sun's JSON); neither: each view's utc_time in the frame.
  void add_sun(Command& app, const std::string& purpose = "");

  std::optional<geo::Frame> read_frame() const;
  // The views file, filtered by --view (each name must exist).
  std::vector<io::View> read_views() const;
  // The one view --view names (required by the caller).
  io::View read_view() const;
  std::unique_ptr<LoadedMesh> read_mesh() const;
  // --up, else the frame's up, else +z.
  Eigen::Vector3d up_or_default(const std::optional<geo::Frame>& frame) const;
  std::optional<Eigen::Vector3d> given_up() const;
  // The direction toward the sun for a view: --toward-sun, the sun file, or the view's time in the frame.
  Eigen::Vector3d toward_sun_for(const io::View& view, const std::optional<geo::Frame>& frame) const;
  bool sun_given() const { return !toward_sun.empty() || !sun_path.empty(); }
};

// A direction toward the sun from a sun file: umbra-sun's JSON, a single object with "toward_sun_frame".
Eigen::Vector3d read_sun_file(const std::string& path);

// --sun-disc (the sun's angular diameter: a penumbra) and --sun-rays; returns --sun-disc.
Option* add_sun_disc(Command& app, shadow::SunDisc& disc, const std::string& purpose = "");

// --sky-cache: the folder of sky fields umbra-fit-light, umbra-albedo and umbra-render share.
Option* add_sky_cache(Command& app, std::string& dir, const std::string& purpose = "");

}  // namespace umbra::cli
