// umbra-render: a new view of the real scene, textured from the real images, under their light or a new sun,
// with ground truth beside it.
#include <algorithm>
#include <filesystem>
#include <iostream>

#include "core/error.hpp"
#include "core/statistics.hpp"
#include "core/stage_log.hpp"
#include "core/tool.hpp"
#include "geo/geotiff.hpp"
#include "io/views.hpp"
#include "synth/compare.hpp"
#include "synth/outputs.hpp"
#include "synth/render.hpp"
#include "sensor/view_sensor.hpp"
#include "sun/sun.hpp"

using namespace umbra;

int main(int argc, char** argv) {
  CLI::App app{
      "Renders a new view: each pixel's ray meets the model, the hit takes its value from the real images whose\n"
      "item buffer shows it (priority, orientation, neighbourhood, default value; or a blend), and is lit by the\n"
      "images' own light or, from pseudo-albedo images (umbra-albedo), by a new sun with shadow rays.\n"
      "Examples:\n"
      "  umbra-render --views views.jsonl --mesh mesh.ply --like 100_7104.JPG --exclude 100_7104.JPG \\\n"
      "      -o loo/100_7104.png --compare 100_7104.JPG\n"
      "  umbra-render --views views.jsonl --mesh mesh.ply --leave-one-out --out-dir loo\n"
      "  umbra-render --views registered.jsonl --mesh pyramid.ply --frame frame.json --like img1.tif \\\n"
      "      --albedo-dir albedo --light light1.json --toward-sun -0.8 0.1 0.6 -o relit.tif --truth all",
      "umbra-render"};
  std::string out_dir, buffers_dir;
  std::string views_path, mesh_path, frame_path, new_path, new_view, like, out_path, albedo_dir, light_path;
  std::string truth = "", encoding = "linear", normalisation = "affine", visibility = "depth", compare_with,
              stats_path, transforms_path;
  std::vector<std::string> exclude, only;
  std::vector<double> toward, up, ab;
  bool leave_one_out = false, adaptive = false, adaptive_sources = false, sky_view = false, previews = false, stats = false;
  bool no_priority = false, no_orientation = false, no_neighbourhood = false, no_defaults = false;
  int bits = 0, source_k = 1, footprint_step = 8;
  synth::RenderOptions options;
  app.add_option("--views", views_path, "views file of the real images")->required();
  app.add_option("--mesh", mesh_path, "the model")->required();
  app.add_option("--frame", frame_path, "the scene's frame file (RPC views, sun from a time)");
  auto* new_opt = app.add_option("--new", new_path, "views file of the new view(s) (virtual views)");
  app.add_option("--new-view", new_view, "which view of --new (default: its only one)");
  app.add_option("--like", like, "the new view is the camera of this real view")->excludes(new_opt);
  app.add_option("--exclude", exclude, "real views not used as sources (repeatable)");
  app.add_option("--only", only, "use only these real views as sources (repeatable)");
  app.add_option("-o,--output", out_path, "image: .png/.tif (8, 16 bits or float), .exr; truth beside it");
  app.add_flag("--leave-one-out", leave_one_out, "render every real view from the others and compare (--out-dir)");
  app.add_option("--out-dir", out_dir, "folder for --leave-one-out renders (NAME.png and truth)");
  app.add_option("--bits", bits, "8, 16 or 32 (float); default 8 for .png, 32 for .tif/.exr")->check(CLI::IsMember({8, 16, 32}));
  app.add_option("--output-encoding", encoding, "linear (as computed) or srgb (encode 8/16-bit output for display)")
      ->check(CLI::IsMember({"linear", "srgb"}));
  app.add_option("--truth", truth, "ground-truth layers: depth,normal,face,object,shading,albedo,source,mask,samples or all");
  app.add_flag("--previews", previews, "PNG previews of the ground-truth layers");
  app.add_option("--albedo-dir", albedo_dir, "relight: sources are DIR/NAME.albedo-filtered.tif (umbra-albedo)");
  app.add_option("--light", light_path, "relight: light file (umbra-fit-light)");
  app.add_option("--ab", ab, "relight: new a and b for every channel (u, v kept)")->expected(2);
  app.add_option("--toward-sun", toward, "relight: direction toward the new sun (x y z); default the view's time")->expected(3);
  app.add_option("--up", up, "the scene's up (sky view); default the frame's, else +z")->expected(3);
  app.add_flag("--sky-view", sky_view, "relight: ambient light scaled by the sky a face sees, as umbra-albedo --sky-view");
  app.add_option("-k,--supersampling", options.supersampling, "k: k x k samples per pixel (adaptive: the most)")->check(CLI::Range(1, 16));
  app.add_flag("--adaptive", adaptive, "corners and centre first, refined where they disagree in face, depth or colour");
  app.add_option("--colour-tolerance", options.colour_tolerance, "adaptive: samples disagree beyond this value");
  app.add_option("--source-buffers", buffers_dir, "reuse the real views' item buffers umbra-itembuf wrote in this folder");
  app.add_option("--source-supersampling", source_k, "k x k samples per pixel of the real images' item buffers")->check(CLI::Range(1, 16));
  app.add_flag("--source-adaptive", adaptive_sources, "the real images' item buffers: k x k only where faces meet");
  app.add_flag("--no-priority", no_priority, "selection: ignore the view direction");
  app.add_option("--priority-weight", options.selection.priority_weight, "selection: weight of the view direction");
  app.add_flag("--no-orientation", no_orientation, "selection: ignore how frontal the source sees the surface");
  app.add_option("--orientation-weight", options.selection.orientation_weight, "selection: weight of the orientation");
  app.add_flag("--no-neighbourhood", no_neighbourhood, "selection: no neighbourhood test");
  app.add_flag("--no-defaults", no_defaults, "selection: unseen points stay empty instead of their face's mean");
  app.add_option("--blend", options.selection.blend, "1: best source; n: blend the n best (unstructured lumigraph)")->check(CLI::Range(1, 8));
  app.add_option("--resolution-weight", options.selection.resolution_weight, "blend: weight of the resolution penalty");
  app.add_option("--visibility", visibility, "face (the paper's test) or depth (same face or same depth)")
      ->check(CLI::IsMember({"face", "depth"}));
  app.add_option("--depth-tolerance", options.selection.depth_tolerance, "depth visibility: relative tolerance");
  app.add_option("--normalise", normalisation, "histogram normalisation of the sources: none, gain, affine (default)")
      ->check(CLI::IsMember({"none", "gain", "affine"}));
  app.add_option("--transforms", transforms_path, "write the normalisation's per-image transforms (JSON)");
  app.add_option("--compare", compare_with, "compare with this real view's image where other images see the scene");
  app.add_flag("--stats", stats, "time and memory per stage in the JSON report");
  app.add_option("--background", options.background, "value where no model is seen");
  return run_tool(app, argc, argv, [&] {
    StageLog stages;
    stages.start("load model and views");
    std::optional<geo::Frame> frame;
    if (!frame_path.empty()) frame = geo::Frame::read(frame_path);
    const mesh::TriangleMesh mesh = mesh::read_mesh(mesh_path);
    const raycast::Scene scene(mesh);
    const std::vector<io::View> real = io::read_views(views_path);
    io::View target_view;
    if (leave_one_out) {
      if (!like.empty() || !new_path.empty()) throw UsageError("--leave-one-out renders every real view: no --like or --new");
      if (out_dir.empty()) throw UsageError("--leave-one-out writes to --out-dir");
    } else if (out_path.empty()) {
      throw UsageError("where to write the image: -o FILE");
    } else if (!like.empty()) {
      const auto it = std::find_if(real.begin(), real.end(), [&](const io::View& v) { return v.name == like; });
      if (it == real.end()) fail(views_path, "", "no view named '" + like + "' (--like)");
      target_view = *it;
    } else if (!new_path.empty()) {
      const auto all = io::read_views(new_path);
      if (new_view.empty() && all.size() != 1)
        fail(new_path, "", "has " + std::to_string(all.size()) + " views: say which with --new-view");
      target_view = new_view.empty() ? all.front() : io::find_view(new_path, new_view);
    } else {
      throw UsageError("the new view: --like NAME or --new FILE");
    }
    std::vector<io::View> candidates;
    for (const auto& v : real) {
      if (std::find(exclude.begin(), exclude.end(), v.name) != exclude.end()) continue;
      if (!only.empty() && std::find(only.begin(), only.end(), v.name) == only.end()) continue;
      if (v.image.empty()) continue;
      candidates.push_back(v);
    }
    if (candidates.empty()) fail(views_path, "", "no real view left to texture from (--exclude / --only)");
    options.adaptive = adaptive;
    options.layers = synth::Layers::parse(truth);
    if (!compare_with.empty() || leave_one_out) options.layers.mask = options.layers.object = true;
    auto& sel = options.selection;
    sel.priority = !no_priority, sel.orientation = !no_orientation, sel.neighbourhood = !no_neighbourhood;
    sel.defaults = !no_defaults;
    sel.visibility = visibility == "face" ? synth::Visibility::Face : synth::Visibility::FaceOrDepth;
    const bool relight = !albedo_dir.empty() || !light_path.empty();
    if (relight && (albedo_dir.empty() || light_path.empty()))
      throw UsageError("relighting needs both --albedo-dir and --light");
    if (relight) {
      synth::Relight r;
      r.light = light::LightModel::read(light_path);
      if (!ab.empty())
        for (auto& c : r.light.channels) c.a = ab[0], c.b = ab[1];
      r.toward_sun = sun::toward_sun_given_or_of_view(toward, target_view.name, target_view.utc_time, frame);
      r.sky_view = sky_view;
      r.up = up.size() == 3 ? Eigen::Vector3d(up[0], up[1], up[2]) : frame ? frame->up() : Eigen::Vector3d::UnitZ();
      options.relight = r;
    } else if (!toward.empty() || !ab.empty()) {
      throw UsageError("--toward-sun and --ab relight: give --albedo-dir and --light too");
    } else if (truth.find("shading") == std::string::npos) {
      options.layers.shading = false;  // "all" under the sources' own light: there is no new sun to shade with
    }

    stages.start("footprint test");
    std::vector<const io::View*> targets;
    if (leave_one_out) {
      for (const auto& v : candidates) targets.push_back(&v);
    } else {
      targets.push_back(&target_view);
    }
    std::vector<Eigen::Vector3d> points;  // of all targets: which sources to load
    std::vector<std::vector<Eigen::Vector3d>> target_points;  // per target: which sources each render uses
    std::vector<std::unique_ptr<sensor::Sensor>> target_sensors;
    for (const io::View* t : targets) {
      target_sensors.push_back(sensor::make_sensor(*t, frame));
      target_points.push_back(synth::visible_points(scene, *target_sensors.back(), footprint_step));
      points.insert(points.end(), target_points.back().begin(), target_points.back().end());
    }
    stages.start("load sources and their item buffers");
    std::vector<std::string> left_out;
    auto image_of = [&](const io::View& v) {
      return relight ? albedo_dir + "/" + std::filesystem::path(v.name).stem().string() + ".albedo-filtered.tif"
                     : v.image;
    };
    std::vector<synth::Source> sources =
        synth::load_sources(scene, candidates, frame, image_of, points, source_k, left_out, buffers_dir, adaptive_sources);
    if (sources.empty()) fail(views_path, "", "no real image can see what the new view sees");
    nlohmann::json summary = {{"leave_one_out", nlohmann::json::array()}};
    std::vector<double> nccs, baselines;
    for (std::size_t t = 0; t < targets.size(); ++t) {
      const io::View& view = *targets[t];
      const sensor::Sensor& target = *target_sensors[t];
      std::vector<std::string> unused = left_out;
      const std::vector<synth::Source*> mutable_used = synth::sources_for(
          sources, target_points[t], leave_one_out ? view.name : "", unused);
      const synth::SourceSet used(mutable_used.begin(), mutable_used.end());
      if (used.empty()) fail(views_path, view.name, "no other real image can see what this view sees");
      stages.start("normalisation and default values");
      // Normalised for this render: renders run one after another over the same sources.
      const auto transforms = synth::normalise(mutable_used, mesh, synth::parse_normalisation(normalisation));
      if (!transforms_path.empty() && !leave_one_out) write_report(transforms_path, transforms);
      if (!transforms.empty() && transforms[0].contains("converged") && !transforms[0]["converged"].get<bool>())
        log("warning: the normalisation did not converge in " + transforms[0]["rounds"].dump() +
            " rounds; the transforms are the last round's");
      const auto defaults = synth::face_defaults(used, mesh.num_faces());
      stages.start("render");
      const auto result = synth::render_view(scene, target, used, defaults, options);
      stages.start("write");
      synth::OutputOptions out_options;
      out_options.bits = bits;
      out_options.srgb = encoding == "srgb";
      out_options.previews = previews;
      if (view.rpc) out_options.rpc = view.rpc->image_coefficients(view.rpc_image_shift);
      const std::string path =
          leave_one_out ? out_dir + "/" + std::filesystem::path(view.name).stem().string() + ".png" : out_path;
      const auto written = synth::write_outputs(path, result, options.layers, out_options);
      nlohmann::json report = synth::render_report(result, target, view, used, unused, relight, written);
      const std::string compare_name = leave_one_out ? view.name : compare_with;
      if (!compare_name.empty()) {
        stages.start("compare");
        const auto real_view = std::find_if(real.begin(), real.end(), [&](const io::View& v) { return v.name == compare_name; });
        if (real_view == real.end()) fail(views_path, "", "no view named '" + compare_name + "' to compare with");
        report["compare"] = synth::compare_with_view(result, *real_view, used, target,
                                                     mesh, encoding == "srgb");
        nccs.push_back(report["compare"]["render"]["ncc"]);
        if (report["compare"]["baseline"].is_object()) baselines.push_back(report["compare"]["baseline"]["ncc"]);
        summary["leave_one_out"].push_back({{"view", view.name}, {"ncc", report["compare"]["render"]["ncc"]},
                                            {"psnr_db", report["compare"]["render"]["psnr_db"]},
                                            {"baseline", report["compare"]["baseline"]}});
      }
      if (stats && !leave_one_out) report["stats"] = stages.json();
      std::cout << report.dump() << std::endl;
    }
    if (leave_one_out) {
      summary["median_ncc"] = median(nccs);
      summary["median_baseline_ncc"] = baselines.empty() ? NAN : median(baselines);
      if (stats) summary["stats"] = stages.json();
      std::cout << summary.dump() << std::endl;
    }
  });
}
