#include "synth/render_job.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <filesystem>
#include <chrono>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/input_files.hpp"
#include "core/output_names.hpp"
#include "core/progress.hpp"
#include "core/stage_log.hpp"
#include "core/statistics.hpp"
#include "io/image.hpp"
#include "io/view_files.hpp"
#include "sensor/rpc_fit.hpp"
#include "sensor/view_sensor.hpp"
#include "synth/compare.hpp"
#include "synth/ground_truth_points.hpp"
#include "synth/pair_truth.hpp"

namespace umbra::synth {

namespace {

bool listed(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

// Every name given to --exclude or --only must be a view of the file: a typo would otherwise leave a target
// among its own sources, and a comparison with it would look like a new view's.
void check_listed_names(const RenderJob& job) {
  for (const auto& [option, names] : {std::pair{"--exclude", &job.exclude}, std::pair{"--only", &job.only}})
    for (const auto& name : *names)
      if (std::none_of(job.real.begin(), job.real.end(), [&](const io::View& v) { return v.name == name; })) {
        std::string known;
        for (std::size_t i = 0; i < job.real.size() && i < 8; ++i) known += (i ? ", " : "") + job.real[i].name;
        if (job.real.size() > 8) known += ", ...";
        fail(job.real_views_path, "", std::string(option) + " names '" + name + "', which is no view of this file (" +
                                          known + ")");
      }
}

// The real views that may texture: not excluded, in --only when it is given, with an image.
std::vector<io::View> candidates_of(const RenderJob& job) {
  check_listed_names(job);
  std::vector<io::View> out;
  for (const auto& v : job.real)
    if (!listed(job.exclude, v.name) && (job.only.empty() || listed(job.only, v.name)) && !v.image.empty()) out.push_back(v);
  if (out.empty()) fail(job.real_views_path, "", "no real view left to texture from (--exclude / --only)");
  return out;
}

const io::View& real_view(const RenderJob& job, const std::string& name) {
  const auto it = std::find_if(job.real.begin(), job.real.end(), [&](const io::View& v) { return v.name == name; });
  if (it == job.real.end()) fail(job.real_views_path, "", "no view named '" + name + "' to compare with");
  return *it;
}

void write_transforms(const std::string& path, const nlohmann::json& transforms) {
  TextOutput out(path);
  out.stream() << transforms.dump(2) << '\n';
  out.commit();
}

// The RPC of a simulated image is fitted over the scene's ellipsoidal heights (its bounds' corners), a metre
// beyond them.
sensor::RpcFitOptions rpc_fit_options(const mesh::TriangleMesh& mesh, const geo::Frame& frame) {
  const auto [lo, hi] = mesh.bounds();
  sensor::RpcFitOptions o;
  o.min_height_m = INFINITY;
  o.max_height_m = -INFINITY;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d corner(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z());
    const double h = frame.geodetic_from_local(corner).h_m;
    o.min_height_m = std::min(o.min_height_m, h - 1);
    o.max_height_m = std::max(o.max_height_m, h + 1);
  }
  return o;
}

// Where the render of `view` goes: the one output, or the view's file in the leave-one-out or sequence folder.
std::string output_path_of(const RenderJob& job, const io::View& view) {
  if (job.target) return job.output;
  return io::ViewFiles(job.sequence.empty() ? job.leave_one_out_dir : job.sequence_dir, view.name).render();
}

// Every file the job may write, claimed before the first render: two views must not share one, and none may be a
// file the job reads (a source's image or pseudo-albedo, its item buffer and depth).
void claim_outputs(const RenderJob& job, const std::vector<io::View>& targets) {
  for (const auto& view : job.real) {
    const std::string role = " of view '" + view.name + "'";
    declare_input(job.image_of ? job.image_of(view) : view.image, "the source image" + role);
    if (job.source_buffers.itembuf_dir.empty()) continue;
    const io::ViewFiles buffers(job.source_buffers.itembuf_dir, view.name);
    declare_input(buffers.ids(), "the item buffer" + role);
    declare_input(buffers.depth(), "the depth buffer" + role);
  }
  OutputNames names;
  for (const auto& view : targets)
    for (const auto& path : output_files(output_path_of(job, view))) names.claim(path, "view '" + view.name + "'");
  if (!job.transforms_path.empty() && job.target) names.claim(job.transforms_path, "--transforms");
}

// The normalisation and default values of the last set of sources a render used: they depend on that set alone,
// and a sequence's frames mostly use the same one.
struct PreparedSources {
  SourceSet set;
  nlohmann::json transforms;
  FaceDefaults defaults;
};

// The widest integer container of the sources a render used (so that their codes survive: a 12-bit count in 16-bit
// words is written in 16-bit words), 32 (float) when any source is float.
int container_bits(const RenderJob& job, const SourceSet& used) {
  int bits = 8;
  for (const Source* s : used)
    for (const io::View& v : job.real)
      if (v.name == s->name) {
        const int b = io::integer_bits(job.image_of ? job.image_of(v) : v.image);
        bits = b == 0 ? 32 : std::max(bits, std::min(b, 16));
      }
  return bits;
}

// Whether the image is written sRGB-encoded (RenderJob::output_encoding).
bool output_srgb(const RenderJob& job, const std::string& path, int bits) {
  const std::string ext = std::filesystem::path(path).extension().string();
  const bool integer = bits ? bits != 32 : ext == ".png";
  if (job.output_encoding == "srgb") return integer;
  if (job.output_encoding != "auto" || !job.render.relight || !integer) return false;
  for (const io::View& v : job.real)
    if (!v.image.empty() && io::integer_bits(v.image) != 8) return false;
  return true;
}

// The depth layer as z along the optical axis (after the truth that needs the range has been had from it);
// NaN for sensors without an axis.
void depth_to_axial(const sensor::Sensor& target, Image<float>& depth) {
  tbb::parallel_for(0, depth.height, [&](int y) {
    for (int x = 0; x < depth.width; ++x) {
      float& d = depth.at(x, y);
      if (!std::isfinite(d)) continue;
      const auto ray = target.ray({x + 0.5, y + 0.5});
      const auto z = ray ? target.axial_depth(*ray, d) : std::nullopt;
      d = z ? float(*z) : NAN;
    }
  });
}

// The sky field and the light bounced under the new sun, where the relight's terms need them: the reflectance on
// the model from the sources (pseudo-albedo images, reflectances when the light has a white level).
std::optional<light::Environment> relight_environment(const raycast::Scene& scene, const RenderJob& job,
                                                      const std::vector<Source>& sources, StageLog& stages) {
  if (!job.render.relight || !job.render.relight->light.terms.needs_field()) return std::nullopt;
  const Relight& r = *job.render.relight;
  stages.start("sky field and bounced light");
  std::optional<light::Environment> environment;
  environment.emplace(scene, r.light.terms, r.up, job.sky_cache);
  if (environment->wants_bounce()) {
    std::vector<light::AlbedoView> views;
    std::vector<Image<float>> as_float;  // 8-bit sources, converted for the light's surface grid
    as_float.reserve(sources.size());
    for (const Source& s : sources) {
      const Image<float>* albedo = &s.image.floats;
      if (s.image.holds_bytes()) albedo = &as_float.emplace_back(s.image.to_float());
      views.push_back({s.sensor.get(), albedo, &s.buffer.ids, 1.0});
    }
    environment->set_albedo(views, sources.front().image.channels);
    environment->set_sun(r.toward_sun);
  }
  return environment;
}

// One render of `view` from the sources that reach it, written and reported.
nlohmann::json render_target(const raycast::Scene& scene, const RenderJob& job, const io::View& view,
                             const sensor::Sensor& target, const std::vector<Eigen::Vector3d>& points,
                             std::vector<Source>& sources, const std::vector<std::string>& left_out, StageLog& stages,
                             std::optional<PreparedSources>& prepared, const light::Environment* environment) {
  const bool leave_one_out = !job.target && job.sequence.empty();
  const bool single = job.target.has_value();
  std::vector<std::string> unused = left_out;
  const std::vector<Source*> mutable_used = sources_for(sources, points, leave_one_out ? view.name : "", unused);
  const SourceSet used(mutable_used.begin(), mutable_used.end());
  if (used.empty()) fail(job.real_views_path, view.name, "no other real image can see what this view sees");
  stages.start("normalisation and default values");
  if (!prepared || prepared->set != used) {
    // Normalised for this set: renders run one after another over the same sources, setting their transforms.
    auto transforms = normalise(mutable_used, scene.mesh(), parse_normalisation(job.normalisation));
    if (!transforms.empty() && transforms[0].contains("converged") && !transforms[0]["converged"].get<bool>())
      log("warning: the normalisation did not converge in " + transforms[0]["rounds"].dump() +
          " rounds; the transforms are the last round's");
    prepared = PreparedSources{used, std::move(transforms), face_defaults(used, scene.mesh().num_faces())};
  }
  const auto& transforms = prepared->transforms;
  const auto& defaults = prepared->defaults;
  if (!job.transforms_path.empty() && single) write_transforms(job.transforms_path, transforms);
  stages.start("render");
  RenderOptions options = job.render;
  options.interpolation = parse_interpolation(job.interpolation);
  if (options.relight) options.relight->environment = environment;
  const bool points_wanted = options.layers.ground || options.layers.displacement;
  options.layers.depth |= points_wanted || job.pair.has_value();  // the ground points and the pair truth come from it
  options.layers.face |= points_wanted;
  auto result = render_view(scene, target, used, defaults, options);
  if (points_wanted) {
    stages.start("ground truth points");
    const auto ideal = options.layers.displacement ? sensor::make_sensor(view, job.frame, sensor::SensorErrors::None)
                                                   : nullptr;
    auto points = ground_truth_points(scene, target, ideal.get(), result.face, result.depth, job.frame);
    result.ground = std::move(points.ground);
    result.geodetic = std::move(points.geodetic);
    result.ideal_pixel = std::move(points.ideal_pixel);
    result.displacement = std::move(points.displacement);
  }
  std::optional<PairTruth> pair;
  if (job.pair && single) {
    stages.start("pair truth");
    pair = pair_truth(scene, target, *sensor::make_sensor(*job.pair, job.frame), result.depth,
                      job.pair_rows ? DisparityAxis::Rows : DisparityAxis::Columns);
    result.pair_pixel = std::move(pair->position_in_b);
    result.disparity = std::move(pair->disparity);
    result.pair_visibility = std::move(pair->visibility);
  }
  if (job.noise.active()) {
    stages.start("sensor noise");
    add_sensor_noise(result.image, job.noise, view.name);
  }
  if (options.layers.depth_along_axis && !result.depth.pixels.empty()) depth_to_axial(target, result.depth);
  stages.start("write");
  OutputOptions out_options = job.outputs;
  out_options.relit = job.render.relight.has_value();
  if (out_options.source_bits) out_options.bits = container_bits(job, used);
  out_options.srgb = output_srgb(job, output_path_of(job, view), out_options.bits);
  if (view.rpc) out_options.rpc = view.rpc->image_coefficients(view.rpc_image_shift);
  std::optional<sensor::RpcFit> rpc_fit;
  if (view.platform_camera && job.frame && job.frame->georeferenced() && job.frame->cartesian()) {
    stages.start("RPC fit");
    rpc_fit = sensor::fit_rpc(target, *job.frame, rpc_fit_options(scene.mesh(), *job.frame));
    out_options.rpc = rpc_fit->rpc;
  }
  const auto written = write_outputs(output_path_of(job, view), result, job.render.layers, out_options);
  nlohmann::json report = render_report(result, target, view, used, unused, job.render.relight.has_value(), written);
  report["interpolation"] = job.interpolation;
  report["texture_filter"] = job.render.selection.filter == TextureFilter::Footprint ? "footprint" : "point";
  report["blend"] = job.render.selection.blend;  // sources per pixel (1: the best alone)
  if (environment) report["light_terms"] = environment->report();
  report["output_encoding"] = out_options.srgb ? "srgb" : "as computed";
  if (rpc_fit) report["rpc_fit"] = rpc_fit->json();
  if (pair)
    report["pair"] = {{"with", job.pair->name}, {"visible", pair->visible}, {"hidden", pair->hidden},
                      {"outside", pair->outside}};
  const std::string compare_name = leave_one_out ? view.name : single ? job.compare_with : "";
  if (!compare_name.empty()) {
    stages.start("compare");
    std::function<std::string(const std::string&)> photo_path;
    if (job.render.relight) photo_path = [&job](const std::string& name) { return real_view(job, name).image; };
    report["compare"] = compare_with_view(result, real_view(job, compare_name), used, target, scene, out_options.srgb, photo_path);
  }
  if (job.stats && single) report["stats"] = stages.json();
  return report;
}

}  // namespace

nlohmann::json run_render_job(const raycast::Scene& scene, RenderJob job, const std::function<void(const nlohmann::json&)>& on_report) {
  StageLog stages;
  stages.start("footprint test");
  const auto clock = std::chrono::steady_clock::now();
  const bool sequence = !job.sequence.empty();
  const bool leave_one_out = !job.target && !sequence;
  const std::vector<io::View> candidates = candidates_of(job);
  const std::vector<io::View> targets = leave_one_out ? candidates
                                        : sequence    ? job.sequence
                                                      : std::vector<io::View>{*job.target};
  claim_outputs(job, targets);
  std::vector<Eigen::Vector3d> points;  // of all targets: which sources to load
  std::vector<std::vector<Eigen::Vector3d>> target_points;  // per target: which sources each render uses
  std::vector<std::unique_ptr<sensor::Sensor>> target_sensors;
  for (const io::View& t : targets) {  // before the footprints
    try {
      check_render_memory(t.width(), t.height(), 3);
    } catch (const Error& e) {
      throw Error("view '" + t.name + "': " + e.what());
    }
  }
  for (const io::View& t : targets) {
    if (job.render.layers.displacement && !t.platform_camera)
      fail(t.name, "", "the displacement layer needs a sensor view (camera model SENSOR): other cameras have no "
                       "errors to measure");
    target_sensors.push_back(sensor::make_sensor(t, job.frame));
    target_points.push_back(visible_points(scene, *target_sensors.back(), job.footprint_step));
    points.insert(points.end(), target_points.back().begin(), target_points.back().end());
  }
  stages.start("load sources and their item buffers");
  std::vector<std::string> left_out;
  const auto image_of = job.image_of ? job.image_of : [](const io::View& v) { return v.image; };
  std::vector<Source> sources = load_sources(scene, candidates, job.frame, image_of, points, job.source_buffers, left_out);
  if (sources.empty()) fail(job.real_views_path, "", "no real image can see what the new view sees");
  const std::optional<light::Environment> environment = relight_environment(scene, job, sources, stages);
  nlohmann::json summary = {{"leave_one_out", nlohmann::json::array()}};
  std::vector<double> nccs, baselines;
  Progress progress(leave_one_out ? "leave-one-out renders" : sequence ? "sequence" : "render", targets.size(), "views");
  const double setup_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock).count();
  std::optional<PreparedSources> prepared;
  for (std::size_t t = 0; t < targets.size(); ++t) {
    const nlohmann::json report =
        render_target(scene, job, targets[t], *target_sensors[t], target_points[t], sources, left_out, stages, prepared,
                      environment ? &*environment : nullptr);
    if (report.contains("compare")) {
      nccs.push_back(report["compare"]["render"]["ncc"]);
      if (report["compare"]["baseline"].is_object()) baselines.push_back(report["compare"]["baseline"]["ncc"]);
      summary["leave_one_out"].push_back({{"view", targets[t].name}, {"ncc", report["compare"]["render"]["ncc"]},
                                          {"psnr_db", report["compare"]["render"]["psnr_db"]},
                                          {"baseline", report["compare"]["baseline"]}});
    }
    on_report(report);
    progress.advance();
  }
  if (sequence) {
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock).count();
    return {{"sequence", {{"frames", targets.size()}, {"seconds", total}, {"setup_seconds", setup_s},
                          {"frames_per_second", double(targets.size()) / (total - setup_s)},
                          {"frames_per_second_overall", double(targets.size()) / total}}}};
  }
  if (!leave_one_out) return nullptr;
  summary["median_ncc"] = median(nccs);
  summary["median_baseline_ncc"] = baselines.empty() ? NAN : median(baselines);
  if (job.stats) summary["stats"] = stages.json();
  return summary;
}

}  // namespace umbra::synth
