// umbra-render: a new view of the real scene, textured from the real images, under their light or a new sun,
// with ground truth beside it (synth/render_job.hpp).
#include <filesystem>

#include "common/selection_options.hpp"
#include "common/scene_options.hpp"
#include "common/tool_app.hpp"
#include "core/error.hpp"
#include "io/view_files.hpp"
#include "synth/render_job.hpp"

using namespace umbra;


int main(int argc, char** argv) {
  cli::ToolApp app("umbra-render",
                   "Renders a new view: each pixel's ray meets the model, the hit takes its value from the real images\n"
                   "whose item buffer shows it (priority, orientation, neighbourhood, default value; or a blend), and is\n"
                   "lit by the images' own light or, from pseudo-albedo images (umbra-albedo), by a new sun with shadow rays.");
  app.example("umbra-render --views demo-out/views.jsonl --mesh demo-out/mesh.ply --like view2.png --exclude view2.png \\\n"
              "      -o demo-out/loo-view2.png --compare view2.png");
  app.example("umbra-render --views demo-out/views.jsonl --mesh demo-out/mesh.ply --leave-one-out --out-dir demo-out/loo --stats");
  app.example("umbra-render --views demo-out/views.jsonl --mesh demo-out/mesh.ply --new demo-out/new.jsonl \\\n"
              "      --albedo-dir demo-out/relit/albedo --light demo-out/light.json --toward-sun 0.6 0.5 0.6 \\\n"
              "      -o demo-out/relit-east.png --output-encoding srgb --truth all --previews");
  app.example("umbra-render --views demo-out/views.jsonl --mesh demo-out/mesh.ply --new demo-out/plan-pair.jsonl \\\n"
              "      --new-view plan-left --pair plan-right -o demo-out/pair-left.png --previews");
  app.example("umbra-render --views demo-out/views.jsonl --mesh demo-out/mesh.ply --new demo-out/plan-pair.jsonl \\\n"
              "      --new-view plan-right -o demo-out/pair-right.png");
  app.example("umbra-render --views demo-out/giza-registered.jsonl --mesh demo-out/pyramid.ply --frame demo-out/pyramid-frame.json \\\n"
              "      --new demo-out/giza-pair.jsonl --only img1.tif --new-view giza-left --pair giza-right -o demo-out/giza-pair-left.tif");
  app.example("umbra-render --views demo-out/giza-registered.jsonl --mesh demo-out/pyramid.ply --frame demo-out/pyramid-frame.json \\\n"
              "      --new demo-out/giza-pair.jsonl --only img1.tif --new-view giza-right -o demo-out/giza-pair-right.tif \\\n"
              "      --noise-sigma 5 --noise-gain 0.1");
  app.example("umbra-render --views demo-out/views.jsonl --mesh demo-out/mesh.ply --new demo-out/plan-path.jsonl --sequence \\\n"
              "      --out-dir demo-out/movie");
  cli::SceneOptions scene;
  synth::RenderJob job;
  std::string new_path, new_view, like, albedo_dir, light_path, truth, visibility = "depth", texture_filter = "footprint";
  std::vector<double> ab;
  bool leave_one_out = false, sky_view = false;
  scene.add_views(app, true, "views file of the real images");
  scene.add_mesh(app);
  scene.add_frame(app, "the scene's frame file (RPC views, sun from a time)");
  auto* new_opt = app.add_option("--new", new_path, "views file of the new view(s) (virtual views)");
  app.add_option("--new-view", new_view, "which view of --new (default: its only one)")->needs(new_opt);
  std::string pair_name;
  auto* pair = app.add_option("--pair", pair_name, "another view of --new: where each pixel's point falls in it, visibility, disparity")
      ->needs(new_opt);
  std::string pair_axis = "x";
  app.add_option("--pair-axis", pair_axis, "the pair's disparity: x (column difference) or y (row: an along-track pushbroom pair)")
      ->check(cli::IsMember({"x", "y"}))->needs(pair);
  app.add_option("--noise-sigma", job.noise.read_sigma, "sensor noise: read noise sigma (image units)")->check(cli::NonNegativeNumber);
  app.add_option("--noise-gain", job.noise.shot_gain, "sensor noise: shot noise, variance = gain x value (1/electrons per unit)")
      ->check(cli::NonNegativeNumber);
  app.add_option("--noise-seed", job.noise.seed, "sensor noise: seed (each view's noise is its own)");
  auto* like_opt = app.add_option("--like", like, "the new view is the camera of this real view")->excludes(new_opt);
  app.add_option("--exclude", job.exclude, "real views not used as sources (repeatable)");
  app.add_option("--only", job.only, "use only these real views as sources (repeatable)");
  auto* out_opt = app.add_option("-o,--output", job.output, "image: .png/.tif (8, 16 bits or float), .exr; truth beside it");
  auto* loo = app.add_flag("--leave-one-out", leave_one_out, "render every real view from the others and compare (--out-dir)");
  auto* dir = app.add_option("--out-dir", job.leave_one_out_dir, "folder for --leave-one-out or --sequence renders (NAME.png and truth)");
  loo->needs(dir)->excludes(new_opt)->excludes(like_opt)->excludes(out_opt);
  bool sequence = false;
  app.add_flag("--sequence", sequence, "render every view of --new into --out-dir, the sources loaded once (a movie, a dataset)")
      ->needs(new_opt)->needs(dir)->excludes(out_opt)->excludes(loo)->excludes(pair);
  auto* bits = app.add_option("--bits", job.outputs.bits, "8, 16 or 32 (float); default 8 for .png, 32 for .tif/.exr")->check(cli::IsMember({8, 16, 32}));
  app.add_flag("--source-bits", job.outputs.source_bits,
               "write the image in the sources' own container (8 or 16 bit codes, as they are stored: a 12-bit count\n"
               "stays a count; float if a source is float)")->excludes(bits);
  app.add_option("--output-encoding", job.output_encoding,
                 "auto (a relit render of 8-bit photos is sRGB-encoded like them; otherwise the values as computed),\n"
                 "linear (as computed) or srgb (encode 8/16-bit output for display)")
      ->check(cli::IsMember({"auto", "linear", "srgb"}));
  app.add_option("--truth", truth, "ground-truth layers: depth,normal,face,object,shading,albedo,source,mask,samples,ground,\n"
                 "displacement (SENSOR views: against the same sensor without errors) or all (all but displacement)");
  app.add_flag("--previews", job.outputs.previews, "PNG previews of the ground-truth layers");
  std::string depth_kind = "range";
  app.add_option("--depth", depth_kind, "the depth layer: range (along each pixel's ray) or z (along the optical axis)")
      ->check(cli::IsMember({"range", "z"}));
  app.add_option("--albedo-dir", albedo_dir, "relight: sources are DIR/NAME.albedo-filtered.tif (umbra-albedo)");
  auto* light = app.add_option("--light", light_path, "relight: light file (umbra-fit-light)");
  app.add_option("--ab", ab, "relight: new a and b for every channel (the shade's v scaled with a, u kept)")->expected(2)->needs(light);
  scene.add_sun(app, "relight");
  scene.toward->needs(light);
  scene.sun->needs(light);
  scene.add_up(app, "the scene's up (sky view); default the frame's, else +z");
  shadow::SunDisc sun_disc;
  auto* sun_disc_option = cli::add_sun_disc(app, sun_disc, "relight (default the light file's)")->needs(light);
  app.add_flag("--sky-view", sky_view, "relight: ambient light scaled by the sky a face sees, as umbra-albedo --sky-view")->needs(light);
  app.add_option("-k,--supersampling", job.render.supersampling, "k: k x k samples per pixel (adaptive: the most)")->check(cli::Range(1, 32));
  app.add_flag("--adaptive", job.render.adaptive, "corners and centre first, refined where they disagree in face, depth or colour");
  app.add_option("--colour-tolerance", job.render.colour_tolerance, "adaptive: samples disagree beyond this value");
  app.add_option("--source-buffers", job.source_buffers.itembuf_dir, "reuse the real views' item buffers umbra-itembuf wrote in this folder");
  app.add_option("--buffer-cache", job.source_buffers.cache_dir,
                 "folder of the real views' item buffers keyed by mesh, sensor and sampling: read when there\n"
                 "(checked), cast and stored when not");
  app.add_option("--source-supersampling", job.source_buffers.supersampling, "k x k samples per pixel of the real images' item buffers")->check(cli::Range(1, 16));
  app.add_flag("--source-adaptive", job.source_buffers.adaptive, "the real images' item buffers: k x k only where faces meet");
  cli::add_selection_options(app, job.render.selection, visibility, texture_filter);
  app.add_option("--normalise", job.normalisation, "histogram normalisation of the sources: none, gain, affine")
      ->check(cli::IsMember({"none", "gain", "affine"}));
  cli::add_sky_cache(app, job.sky_cache, "relight")->needs(light);
  app.add_option("--interpolation", job.interpolation,
                 "how the sources are read between their pixels: bicubic (Catmull-Rom within the nearest four\n"
                 "pixels' range: sharper texture) or bilinear")
      ->check(cli::IsMember({"bicubic", "bilinear"}));
  app.add_option("--transforms", job.transforms_path, "write the normalisation's per-image transforms (JSON)")->excludes(loo);
  app.add_option("--compare", job.compare_with, "compare with this real view's image where other images see the scene")->excludes(loo);
  app.add_flag("--stats", job.stats, "time and memory per stage in the JSON report");
  app.add_option("--background", job.render.background, "value where no model is seen");
  app.outputs({"-o", "--transforms"});
  app.output_folders({"--out-dir"});
  return app.run(argc, argv, [&] {
    job.real_views_path = scene.views_path;
    job.real = io::read_views(scene.views_path);
    job.frame = scene.read_frame();
    if (!job.leave_one_out_dir.empty() && !leave_one_out && !sequence)
      throw UsageError("--out-dir goes with --leave-one-out or --sequence");
    if (sequence) {
      job.sequence = io::read_views(new_path);
      job.sequence_dir = job.leave_one_out_dir;
    } else if (!leave_one_out) {
      if (job.output.empty()) throw UsageError("where to write the image: -o FILE");
      const std::string ext = std::filesystem::path(job.output).extension().string();
      if (ext != ".png" && ext != ".tif" && ext != ".tiff" && ext != ".exr" && ext != ".PNG" && ext != ".TIF" &&
          ext != ".TIFF" && ext != ".EXR")
        throw UsageError("-o " + job.output + ": the output must end in .png, .tif, .tiff or .exr (a lossy format "
                         "would change the values the truth describes)");
      if (like.empty() && new_path.empty()) throw UsageError("the new view: --like NAME or --new FILE");
      if (!like.empty()) job.target = io::pick_view(job.real, scene.views_path, like, "--like");
      if (!new_path.empty()) {
        const auto all = io::read_views(new_path);
        job.target = io::pick_view(all, new_path, new_view, "--new-view");
        if (!pair_name.empty()) job.pair = io::pick_view(all, new_path, pair_name, "--pair");
        job.pair_rows = pair_axis == "y";
      }
    }
    try {
      job.render.layers = synth::Layers::parse(truth);
    } catch (const Error& e) {
      throw UsageError(std::string("--truth ") + truth + ": " + e.what());
    }
    job.render.layers.depth_along_axis = depth_kind == "z";
    if (depth_kind == "z" && !job.render.layers.depth) throw UsageError("--depth z is the depth layer's kind: ask for it with --truth depth");
    if (!job.compare_with.empty() || leave_one_out) job.render.layers.mask = job.render.layers.object = true;
    job.render.selection.visibility = visibility == "face" ? synth::Visibility::Face : synth::Visibility::FaceOrDepth;
    job.render.selection.filter = synth::parse_texture_filter(texture_filter);
    if (albedo_dir.empty() != light_path.empty()) throw UsageError("relighting needs both --albedo-dir and --light");
    if (!light_path.empty()) {
      synth::Relight r;
      r.light = light::LightModel::read(light_path);
      // New a and b: the shade's ambient slope v changes with a (u, the light that does not depend on the albedo,
      // is kept), so that shade and sun stay one light.
      if (!ab.empty())
        for (auto& c : r.light.channels) {
          c.v = c.a > 0 ? c.v * ab[0] / c.a : ab[0];
          c.a = ab[0], c.b = ab[1];
        }
      const io::View& lit = job.target ? *job.target : sequence ? job.sequence.front() : job.real.front();
      r.toward_sun = scene.toward_sun_for(lit, job.frame);
      if (sky_view && r.light.terms.sky == "none") r.light.terms.sky = "up";
      if (sun_disc_option->count()) r.light.terms.sun_disc = sun_disc;
      r.up = scene.up_or_default(job.frame);
      job.render.relight = r;
      job.image_of = [albedo_dir](const io::View& v) { return io::ViewFiles(albedo_dir, v.name).albedo_filtered(); };
    } else if (truth.find("shading") == std::string::npos) {
      job.render.layers.shading = false;  // "all" under the sources' own light: there is no new sun to shade with
    }
    cli::resolve_blend(job.render.selection, job.render.relight.has_value());
    const auto loaded = scene.read_mesh();
    const auto summary = synth::run_render_job(*loaded->scene, job, cli::print_line);
    if (!summary.is_null()) cli::print_line(summary);
  });
}
