// umbra-itembuf: item buffer (face id + 1) and depth of real or virtual views, with the paper's model check.
#include <filesystem>
#include <iostream>

#include "core/error.hpp"
#include "core/tool.hpp"
#include "geo/geotiff.hpp"
#include "io/views.hpp"
#include "mesh/mesh.hpp"
#include "raycast/item_buffer.hpp"
#include "register/edge_alignment.hpp"
#include "register/edges.hpp"
#include "register/registration.hpp"
#include "sensor/view_sensor.hpp"

namespace {

using namespace umbra;

std::string stem_of(const std::string& name) { return std::filesystem::path(name).stem().string(); }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Casts one ray per pixel (or k x k) of each view into the mesh and writes the item buffer (uint32 TIFF:\n"
      "0 = nothing, else face index + 1) and the depth (float32 TIFF, NaN = nothing). With --register it scores\n"
      "how the model's boundaries meet the photo's edges at small shifts (JSON on stdout, a line per view).\n"
      "Example:\n"
      "  umbra-itembuf --views views.jsonl --mesh scene.ply --out-dir buffers --register --overlays\n"
      "  umbra-itembuf --views views.jsonl --mesh scene.ply --view 100_7100.JPG --out-dir b --overlay o.png",
      "umbra-itembuf"};
  std::string views_path, mesh_path, out_dir, only_view, overlay_path, depth_kind = "range", frame_path, score = "oriented", kinds = "all";
  int supersampling = 1, radius = 6;
  bool do_register = false, overlays = false, no_packets = false;
  registration::BoundaryOptions boundary;
  app.add_option("--views", views_path, "views file (JSON Lines; '-' for stdin)")->required();
  app.add_option("--mesh", mesh_path, "triangle mesh (umbra-import-mesh output or any mesh it reads)")->required();
  app.add_option("--out-dir", out_dir, "folder for NAME.ids.tif and NAME.depth.tif")->required();
  app.add_option("--view", only_view, "only the view with this name");
  app.add_option("--frame", frame_path, "the scene's frame file (needed by RPC views)");
  app.add_option("-k,--supersample", supersampling, "k x k samples per pixel")->check(CLI::Range(1, 16));
  bool adaptive = false;
  app.add_flag("--adaptive", adaptive, "one ray a pixel, k x k only where a neighbour shows another face");
  app.add_option("--depth", depth_kind, "range (along the ray) or z (camera frame)")->check(CLI::IsMember({"range", "z"}));
  app.add_flag("--register", do_register, "score model boundaries against the photo's gradients");
  app.add_option("--radius", radius, "largest shift tried by --register, pixels")->check(CLI::Range(1, 100));
  app.add_option("--score", score, "registration score: oriented (photo gradient across the model's boundaries) or "
                                   "ncc (correlation of gradient magnitude and edge strength over the footprint)")
      ->check(CLI::IsMember({"oriented", "ncc"}));
  app.add_option("--boundaries", kinds, "which model boundaries --register uses: all, creases (folds of one object), "
                                        "outlines (silhouettes, occlusions, object changes), creases-under (creases next "
                                        "to a face turned down, with --up) or creases-other")
      ->check(CLI::IsMember({"all", "creases", "outlines", "creases-under", "creases-other"}));
  std::vector<double> up;
  std::vector<int> box;
  app.add_option("--boundary-box", box,
                 "--register scores only the boundaries in columns X0..X1 and rows Y0..Y1 (X0 Y0 X1 Y1, exclusive):\n"
                 "where in the image an offset comes from (a zoom error flips sign across the principal point)")
      ->expected(4);
  app.add_option("--up", up, "the scene's up (x y z) for creases-under / creases-other (umbra-estimate-up)")->expected(3);
  app.add_option("--crease-deg", boundary.crease_deg, "angle between faces that draws a boundary");
  app.add_flag("--mesh-ends", boundary.mesh_ends,
               "also count outlines where the mesh itself ends (its open border): where a reconstruction stopped,\n"
               "not an edge of the scene, so left out by default");
  app.add_option("--overlay", overlay_path, "PNG of the photo with the model's boundaries (needs --view)");
  app.add_flag("--overlays", overlays, "write OUT_DIR/NAME.overlay.png for every view (the --boundaries kinds)");
  app.add_flag("--no-packets", no_packets, "trace one ray at a time (benchmark baseline)");

  return run_tool(app, argc, argv, [&] {
    if (!overlay_path.empty() && only_view.empty()) throw Error("--overlay needs --view (or use --overlays)");
    std::vector<io::View> views = io::read_views(views_path);
    if (!only_view.empty()) {
      std::vector<io::View> selected;
      for (auto& v : views)
        if (v.name == only_view) selected.push_back(v);
      if (selected.empty()) fail(views_path, "", "no view named '" + only_view + "'");
      views = selected;
    }
    std::optional<geo::Frame> frame;
    if (!frame_path.empty()) frame = geo::Frame::read(frame_path);
    const mesh::TriangleMesh mesh = mesh::read_mesh(mesh_path);
    const raycast::Scene scene(mesh);
    const std::vector<bool> border_faces = mesh::faces_at_open_border(mesh);
    boundary.border_faces = &border_faces;
    std::filesystem::create_directories(out_dir);
    raycast::ItemBufferOptions options;
    options.supersampling = supersampling;
    options.adaptive = adaptive;
    options.depth = depth_kind == "z" ? raycast::DepthKind::Z : raycast::DepthKind::Range;
    options.packets = !no_packets;
    registration::BoundaryOptions scored = boundary;
    if (kinds == "creases" || kinds == "creases-under" || kinds == "creases-other")
      scored.silhouettes = scored.object_changes = false;
    if (kinds == "creases-under" || kinds == "creases-other") {
      if (up.size() != 3) throw UsageError("--boundaries " + kinds + " needs --up");
      scored.up = Eigen::Vector3d(up[0], up[1], up[2]);
      scored.crease_side = kinds == "creases-under" ? registration::BoundaryOptions::CreaseSide::NextToUnderside
                                                    : registration::BoundaryOptions::CreaseSide::AwayFromUnderside;
    }
    if (kinds == "outlines") scored.creases = false;

    for (const auto& view : views) {
      const auto sensor = sensor::make_sensor(view, frame);
      const raycast::ItemBuffer buffer = raycast::render_item_buffer(scene, *sensor, options);
      const std::string base = out_dir + "/" + stem_of(view.name);
      std::size_t visible = 0;
      for (auto id : buffer.ids.pixels) visible += id != 0;
      nlohmann::json line = {{"name", view.name},
                             {"ids", base + ".ids.tif"},
                             {"depth", base + ".depth.tif"},
                             {"width", view.width()},
                             {"height", view.height()},
                             {"supersampling", supersampling},
                             {"adaptive", adaptive},
                             {"pixels_refined", buffer.pixels_refined},
                             {"rays", buffer.rays},
                             {"seconds", buffer.seconds},
                             {"visible_fraction", double(visible) / double(buffer.ids.pixels.size())},
                             {"pixels_without_ray", buffer.pixels_without_ray}};
      const bool wants_overlay = overlays || !overlay_path.empty();
      if (do_register || wants_overlay) {
        if (view.image.empty()) fail(views_path, view.name, "the view has no image to compare with");
        const io::Image<float> strength = registration::model_edge_strength(buffer.ids, buffer.depth, mesh, boundary);
        io::Image<float> other_kinds;  // only when --boundaries scores a subset
        if (kinds != "all") other_kinds = registration::model_edge_strength(buffer.ids, buffer.depth, mesh, scored);
        const io::Image<float>& scored_strength = kinds == "all" ? strength : other_kinds;
        if (do_register) {
          const io::Image<float> photo = io::to_gray(io::read_image_float(view.image));
          if (photo.width != view.width() || photo.height != view.height())
            fail(view.image, "", "image is " + std::to_string(photo.width) + "x" + std::to_string(photo.height) +
                                     " but its camera is " + std::to_string(view.width()) + "x" +
                                     std::to_string(view.height()));
          if (score == "oriented") {
            io::Image<float> scored_boundaries = registration::model_boundaries(scored_strength);
            if (box.size() == 4)  // only the boundaries inside this part of the image
              for (int y = 0; y < scored_boundaries.height; ++y)
                for (int x = 0; x < scored_boundaries.width; ++x)
                  if (x < box[0] || y < box[1] || x >= box[2] || y >= box[3]) scored_boundaries.at(x, y) = 0;
            const auto r = registration::align_edges(photo, scored_boundaries, radius);
            line["registration"] = {{"score", "oriented"},
                                    {"score_at_zero", r.score_at_zero},
                                    {"best_shift_px", {r.best_dx, r.best_dy}},
                                    {"sigma_px", {r.sigma_dx, r.sigma_dy}},
                                    {"best_score", r.best_score},
                                    {"peak_ratio", r.peak_ratio},
                                    {"edge_pixels", r.edge_pixels},
                                    {"boundaries", kinds},
                                    {"search_radius_px", r.search_radius}};
          } else {
            io::Image<float> footprint(buffer.ids.width, buffer.ids.height, 1, 0.f);
            for (std::size_t i = 0; i < footprint.pixels.size(); ++i) footprint.pixels[i] = buffer.ids.pixels[i] != 0;
            footprint = registration::blur(footprint, 3);
            const auto result = registration::register_edges(registration::gradient_magnitude(registration::blur(photo)),
                                                             registration::blur(strength), footprint, radius);
            line["registration"] = {{"score", "ncc"},
                                    {"score_at_zero", result.score_at_zero},
                                    {"best_shift_px", {result.best_dx, result.best_dy}},
                                    {"best_score", result.best_score},
                                    {"search_radius_px", result.search_radius}};
          }
        }
        if (wants_overlay) {
          const std::string path = overlay_path.empty() ? base + ".overlay.png" : overlay_path;
          io::write_image(path, registration::overlay(io::read_image_preview(view.image),
                                                              registration::model_boundaries(scored_strength)));
          line["overlay"] = path;
        }
      }
      io::write_image(base + ".ids.tif", buffer.ids);
      if (view.rpc) {
        // Simulated through an RPC camera: the depth keeps the RPC (for this image's pixels), so GIS tools can
        // orthorectify it.
        geo::write_rpc_tiff(base + ".depth.tif", buffer.depth, view.rpc->image_coefficients(view.rpc_image_shift), NAN);
      } else {
        io::write_image(base + ".depth.tif", buffer.depth);
      }
      std::cout << line.dump() << std::endl;
    }
  });
}
