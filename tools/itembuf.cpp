// umbra-itembuf: item buffer (face id + 1) and depth of real or virtual views (raycast/item_buffer.hpp), with the
// paper's model check (register/view_score.hpp).
#include <filesystem>

#include "common/edge_options.hpp"
#include "common/scene_options.hpp"
#include "common/tool_app.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/memory_budget.hpp"
#include "core/progress.hpp"
#include "geo/geotiff.hpp"
#include "io/image.hpp"
#include "io/view_files.hpp"
#include "register/multi_view.hpp"
#include "register/predicted_edges.hpp"
#include "register/registration.hpp"
#include "register/view_score.hpp"
#include "sensor/view_sensor.hpp"

using namespace umbra;

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-itembuf",
                   "Casts one ray per pixel (or k x k) of each view into the mesh and writes the item buffer (uint32 TIFF:\n"
                   "0 = nothing, else face index + 1) and the depth (float32 TIFF, NaN = nothing). With --register it\n"
                   "scores how the model's boundaries meet the photo's edges at small shifts (JSON, a line per view).");
  app.example("umbra-itembuf --views demo-out/views.jsonl --mesh demo-out/mesh.ply --out-dir demo-out/buffers \\\n"
              "      --register --overlays");
  app.example("umbra-itembuf --views demo-out/views.jsonl --mesh demo-out/mesh.ply --view view1.png \\\n"
              "      --out-dir demo-out/buffers-k4 --overlay demo-out/view1-overlay.png -k 4 --adaptive");
  app.example("umbra-itembuf --views demo-out/giza-registered.jsonl --mesh demo-out/pyramid.ply \\\n"
              "      --frame demo-out/pyramid-frame.json --out-dir demo-out/giza-buffers --register --radius 5 --overlays");
  cli::SceneOptions scene;
  std::string out_dir, overlay_path, depth_kind = "range", score = "oriented";
  raycast::ItemBufferOptions buffer_options;
  registration::ViewScoreOptions score_options;
  registration::BoundaryOptions boundary;
  bool do_register = false, overlays = false, no_packets = false;
  std::vector<int> box;
  scene.add_views(app);
  scene.add_mesh(app);
  app.add_option("--out-dir", out_dir, "folder for NAME.ids.tif and NAME.depth.tif")->required();
  auto* view_option = scene.add_view(app, true);
  scene.add_frame(app);
  app.add_option("-k,--supersample", buffer_options.supersampling, "k x k samples per pixel")->check(cli::Range(1, 16));
  app.add_flag("--adaptive", buffer_options.adaptive, "one ray a pixel, k x k only where a neighbour shows another face");
  app.add_option("--depth", depth_kind, "range (along the ray) or z (camera frame)")->check(cli::IsMember({"range", "z"}));
  auto* reg = app.add_flag("--register", do_register, "score model boundaries against the photo's gradients");
  app.add_option("--radius", score_options.radius, "largest shift tried by --register, pixels")->check(cli::Range(1, 100))->needs(reg);
  app.add_option("--score", score, "registration score: oriented (photo gradient across the model's boundaries) or\n"
                                   "ncc (correlation of gradient magnitude and edge strength over the footprint)")
      ->check(cli::IsMember({"oriented", "ncc"}))->needs(reg);
  cli::EdgeOptions edges;
  edges.add(app);
  auto* kinds_option = app.add_option("--boundaries", score_options.kinds,
                 "which model boundaries --register uses: all, creases (folds of one object), outlines (silhouettes,\n"
                 "occlusions, object changes), creases-under (creases next to a face turned down, with --up) or creases-other;\n"
                 "geometric edges only (with --edges auto, a kind other than all makes them geometric)")
      ->check(cli::IsMember({"all", "creases", "outlines", "creases-under", "creases-other"}));
  app.add_option("--boundary-box", box,
                 "--register scores only the boundaries in columns X0..X1 and rows Y0..Y1 (X0 Y0 X1 Y1, exclusive):\n"
                 "where in the image an offset comes from (a zoom error flips sign across the principal point)")
      ->expected(4)->needs(reg);
  scene.add_up(app, "the scene's up (x y z) for creases-under / creases-other (umbra-estimate-up)");
  app.add_option("--crease-deg", boundary.crease_deg, "angle between faces that draws a boundary")->check(cli::Range(0.0, 180.0));
  app.add_flag("--mesh-ends", boundary.mesh_ends,
               "also count outlines where the mesh itself ends (its open border): where a reconstruction stopped,\n"
               "not an edge of the scene, so left out by default");
  app.add_option("--overlay", overlay_path, "PNG of the photo with the model's boundaries (needs --view)")->needs(view_option);
  app.add_flag("--overlays", overlays, "write OUT_DIR/NAME.overlay.png for every view (the edges --register scores)");
  app.add_flag("--no-packets", no_packets, "trace one ray at a time (benchmark baseline)");
  app.outputs({"--overlay"});
  app.output_folders({"--out-dir"});
  return app.run(argc, argv, [&] {
    if (!overlay_path.empty() && scene.view_names.size() != 1) throw UsageError("--overlay needs exactly one --view");
    const auto views = scene.read_views();
    const auto frame = scene.read_frame();
    const auto loaded = scene.read_mesh();
    const mesh::TriangleMesh& mesh = loaded->mesh;
    const std::vector<bool> border_faces = mesh::faces_at_open_border(mesh);
    boundary.border_faces = &border_faces;
    buffer_options.depth = depth_kind == "z" ? raycast::DepthKind::Z : raycast::DepthKind::Range;
    buffer_options.packets = !no_packets;
    score_options.score = score == "ncc" ? registration::Score::Ncc : registration::Score::Oriented;
    score_options.up = scene.given_up();
    if (box.size() == 4 && !(box[0] < box[2] && box[1] < box[3]))
      throw UsageError("--boundary-box " + std::to_string(box[0]) + " " + std::to_string(box[1]) + " " +
                       std::to_string(box[2]) + " " + std::to_string(box[3]) + ": expected X0 < X1 and Y0 < Y1");
    if (box.size() == 4) score_options.box = std::array<int, 4>{box[0], box[1], box[2], box[3]};
    const auto scored = registration::boundaries_of_kind(boundary, score_options.kinds, score_options.up);
    const bool wants_overlay = overlays || !overlay_path.empty();
    const bool geometric_kinds = kinds_option->count() > 0 && score_options.kinds != "all";
    if (geometric_kinds && edges.model() == registration::EdgeModel::Shading)
      throw UsageError("--boundaries " + score_options.kinds + " selects geometric boundaries: not with --edges shading");
    const auto edge_model = geometric_kinds ? registration::EdgeModel::Geometric : edges.model();
    const auto toward_sun = edges.toward_sun();
    OutputNames names;  // every file of the run claimed before the first is written
    for (const auto& view : views) {
      const io::ViewFiles files(out_dir, view.name);
      files.claim(names, files.ids());
      files.claim(names, files.depth());
      if (wants_overlay) files.claim(names, overlay_path.empty() ? files.overlay() : overlay_path);
    }
    // Every view's sensor (its sensor and platform files checked) and photo before the first file is written.
    std::vector<std::unique_ptr<sensor::Sensor>> sensors;
    for (const auto& view : views) {
      sensors.push_back(sensor::make_sensor(view, frame));
      check_memory(double(view.width()) * view.height() * 8, scene.views_path + ": view '" + view.name + "': a " +
                                                                std::to_string(view.width()) + " x " +
                                                                std::to_string(view.height()) + " item buffer");
      if ((do_register || wants_overlay) && view.image.empty())
        fail(scene.views_path, view.name, "the view has no image to compare with");
    }
    create_folders(out_dir);
    Progress progress("item buffers", views.size(), "views");
    for (std::size_t v = 0; v < views.size(); ++v) {
      const io::View& view = views[v];
      const auto& sensor = sensors[v];
      const raycast::ItemBuffer buffer = raycast::render_item_buffer(*loaded->scene, *sensor, buffer_options);
      const io::ViewFiles files(out_dir, view.name);
      files.create_folder();
      std::size_t visible = 0;
      for (auto id : buffer.ids.pixels) visible += id != 0;
      nlohmann::json line = {{"name", view.name}, {"ids", files.ids()}, {"depth", files.depth()},
                             {"width", view.width()}, {"height", view.height()},
                             {"supersampling", buffer_options.supersampling}, {"adaptive", buffer_options.adaptive},
                             {"pixels_refined", buffer.pixels_refined}, {"rays", buffer.rays}, {"seconds", buffer.seconds},
                             {"visible_fraction", double(visible) / double(buffer.ids.pixels.size())},
                             {"pixels_without_ray", buffer.pixels_without_ray}};
      // Under a known sun the image's edges are where the model's shading changes (register/predicted_edges.hpp).
      std::optional<Image<float>> predicted;
      if (do_register || wants_overlay)
        if (const auto sun = registration::sun_for_edges(view, frame, edge_model, toward_sun))
          predicted = registration::predicted_edges(*loaded->scene, mesh, *sensor, buffer, *sun).boundaries;
      if (do_register) {
        const Image<float> photo = io::to_gray(io::read_image_float(view.image));
        try {
          line["registration"] = predicted ? registration::score_view_on_edges(buffer, photo, *predicted, score_options)
                                           : registration::score_view(buffer, mesh, photo, boundary, scored, score_options);
          for (const auto& w : line["registration"]["warnings"]) log("warning: " + view.name + ": " + w.get<std::string>());
        } catch (const Error& e) {
          fail(view.image, "", e.what());
        }
      }
      if (wants_overlay) {
        const std::string path = overlay_path.empty() ? files.overlay() : overlay_path;
        io::write_preview_image(path, registration::overlay(io::read_image_preview(view.image),
                                                            predicted ? *predicted : registration::scored_boundary_map(buffer, mesh, scored)));
        line["overlay"] = path;
      }
      if (view.rpc) {
        // Simulated through an RPC camera: the depth keeps the RPC (for this image's pixels), so GIS tools can
        // orthorectify it.
        geo::write_rpc_tiff(files.depth(), buffer.depth, view.rpc->image_coefficients(view.rpc_image_shift), NAN);
      } else {
        io::write_image(files.depth(), buffer.depth);
      }
      io::write_image(files.ids(), buffer.ids);  // the item buffer last: it stands for the view's set being whole
      cli::print_line(line);
      progress.advance();
    }
  });
}
