// umbra-bench-speed: umbra's ray stages against a minimal Embree + TBB loop doing the same work on the same
// scene in the same process (reference_loop.hpp): each stage's time, its ratio to the reference, rays per
// second, the bytes each pixel's outputs take and the peak memory over the stage. JSON lines on stdout, or a
// Markdown table with --table. Timings, not a test: run it on the machine you want numbers for.
#include <chrono>
#include <fstream>
#include <iostream>
#include <optional>
#include <tuple>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/tool_app.hpp"
#include "core/error.hpp"
#include "raycast/item_buffer.hpp"
#include "shadow/shadow_buffer.hpp"
#include "speed_scenes.hpp"
#include "synth/render.hpp"

namespace {

using namespace umbra;
using Clock = std::chrono::steady_clock;

// The peak resident memory since the last reset (Linux: VmHWM, reset by writing 5 to clear_refs).
void reset_peak_memory() { std::ofstream("/proc/self/clear_refs") << "5"; }
double peak_memory_mb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return NAN;
}

// The fastest of `repeat` runs of umbra's stage and of the reference's, taken in turns so that a machine that
// gets busier or quieter during the run affects both alike; in seconds.
template <class U, class R>
std::pair<double, double> fastest(int repeat, U&& umbra_stage, R&& reference_stage) {
  double best_umbra = 1e300, best_reference = 1e300;
  for (int r = 0; r < repeat; ++r) {
    auto t0 = Clock::now();
    umbra_stage();
    best_umbra = std::min(best_umbra, std::chrono::duration<double>(Clock::now() - t0).count());
    t0 = Clock::now();
    reference_stage();
    best_reference = std::min(best_reference, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  return {best_umbra, best_reference};
}

double texture_at(const Eigen::Vector3d& x) {
  return 0.5 + 0.25 * std::sin(3.1 * x.x()) * std::cos(2.3 * x.y()) + 0.15 * std::sin(1.7 * x.z() + 0.5 * x.x());
}

struct Row {
  explicit Row(std::string name) : stage(std::move(name)) {}
  std::string stage;
  double umbra_s = NAN, reference_s = NAN;
  double rays = 0, reference_rays = 0, pixels = 0, output_bytes = 0, peak_mb = NAN;
  // How alike the two outputs are: the share of pixels with the same face (rays), or the mean absolute
  // difference of the images (frames: umbra's selection criteria are not the reference's one).
  std::optional<double> same_face_share, mean_abs_difference;
  nlohmann::json to_json(const std::string& scene, std::size_t faces) const {
    nlohmann::json j = {{"bench", "speed"}, {"scene", scene}, {"faces", faces}, {"stage", stage}, {"umbra_s", umbra_s},
            {"reference_s", reference_s}, {"ratio_to_reference", umbra_s / reference_s},
            {"umbra_mrays_per_s", rays / umbra_s / 1e6}, {"reference_mrays_per_s", reference_rays / reference_s / 1e6},
            {"output_bytes_per_pixel", pixels > 0 ? output_bytes / pixels : 0.0}, {"peak_mb", peak_mb}};
    if (same_face_share) j["same_face_share"] = *same_face_share;
    if (mean_abs_difference) j["mean_abs_difference"] = *mean_abs_difference;
    return j;
  }
};

class SpeedRun {
 public:
  SpeedRun(bench::SpeedScene& s, int repeat) : s_(s), repeat_(repeat) {}

  // The stages whose names contain one of `only` (comma-separated; empty: all).
  std::vector<Row> run(const std::string& only) {
    std::vector<Row> rows;
    build(rows);
    const auto wanted = [&](const std::string& stage) {
      if (only.empty()) return true;
      std::stringstream list(only);
      std::string item;
      while (std::getline(list, item, ','))
        if (!item.empty() && stage.find(item) != std::string::npos) return true;
      return false;
    };
    const synth::Layers truth = synth::Layers::parse("depth,normal,face,object,shading,albedo,source,mask");
    if (wanted("source_item_buffers")) rows.push_back(sources());
    if (wanted("primary_rays")) rows.push_back(primary());
    if (wanted("primary_and_shadow_rays")) rows.push_back(shadows());
    if (wanted("frame_same_sun")) rows.push_back(frame(false, {}));
    if (wanted("frame_relit")) rows.push_back(frame(true, {}));
    if (wanted("frame_relit_bilinear")) rows.push_back(frame(true, {}, synth::Interpolation::Bilinear));
    if (wanted("frame_relit_with_truth")) rows.push_back(frame(true, truth));
    if (wanted("sequence_relit_per_frame")) rows.push_back(sequence());
    if (wanted("sequence_relit_bilinear_per_frame")) rows.push_back(sequence(synth::Interpolation::Bilinear));
    return rows;
  }

 private:
  void build(std::vector<Row>& rows) {
    Row r{"bvh_build"};
    reset_peak_memory();
    const auto t0 = Clock::now();
    scene_ = std::make_unique<raycast::Scene>(s_.mesh);
    r.umbra_s = std::chrono::duration<double>(Clock::now() - t0).count();
    std::vector<Eigen::Vector3f> vertices;
    for (const auto& v : s_.mesh.vertices) vertices.push_back(scene_->local_origin().to_local(v));
    const auto t1 = Clock::now();
    loop_ = std::make_unique<bench::reference::Loop>(vertices, s_.mesh.faces);
    r.reference_s = std::chrono::duration<double>(Clock::now() - t1).count();
    r.peak_mb = peak_memory_mb();
    rows.push_back(r);
    for (const auto& p : s_.photos)
      sources_.push_back(synth::textured_source(*scene_, bench::umbra_sensor(p), "photo", texture_at));
    set_ = synth::all_of(sources_);
    defaults_ = synth::face_defaults(set_, s_.mesh.num_faces());
    for (std::size_t i = 0; i < s_.photos.size(); ++i) {
      bench::reference::Photo photo;
      photo.camera = bench::reference_camera(s_.photos[i], scene_->local_origin());
      photo.pixels = sources_[i].image.floats.pixels.data();
      loop_->item_buffer(photo.camera, photo.ids, photo.range);
      photos_.push_back(std::move(photo));
    }
    target_ = bench::umbra_sensor(s_.targets.front());
    reference_target_ = bench::reference_camera(s_.targets.front(), scene_->local_origin());
    shading_.toward_sun = s_.toward_sun.cast<float>();
    shading_.offset = float(shadow::shadow_ray_offset(s_.mesh, 1e-5));
  }

  Row sources() {
    Row r{"source_item_buffers"};
    reset_peak_memory();
    std::vector<std::uint32_t> ids;
    std::vector<float> range;
    std::tie(r.umbra_s, r.reference_s) = fastest(
        repeat_,
        [&] {
          for (const auto& s : sources_)
            r.output_bytes = double(raycast::render_item_buffer(*scene_, *s.sensor).ids.pixels.size()) * 8;
        },
        [&] {
          for (const auto& p : photos_) loop_->item_buffer(p.camera, ids, range);
        });
    for (const auto& p : s_.photos) r.rays += double(p.width) * p.height;
    r.reference_rays = r.rays;
    r.pixels = r.rays / double(s_.photos.size());
    r.peak_mb = peak_memory_mb();
    return r;
  }

  Row primary() {
    Row r{"primary_rays"};
    reset_peak_memory();
    raycast::ItemBuffer buffer;
    std::vector<std::uint32_t> ids;
    std::vector<float> range;
    std::tie(r.umbra_s, r.reference_s) = fastest(
        repeat_,
        [&] {
          buffer = raycast::render_item_buffer(*scene_, *target_);
          r.rays = double(buffer.rays);
        },
        [&] { loop_->item_buffer(reference_target_, ids, range); });
    std::size_t same = 0;
    for (std::size_t i = 0; i < ids.size(); ++i) same += ids[i] == buffer.ids.pixels[i];
    r.same_face_share = double(same) / double(ids.size());
    // The two differ only where a ray meets an edge shared by two faces; more than that and the reference does
    // other work than umbra, so its time is no limit.
    if (*r.same_face_share < 0.999)
      throw Error("speed benchmark: umbra's item buffer and the reference's disagree on " +
                  std::to_string(100 * (1 - *r.same_face_share)) + "% of the pixels of " + s_.name);
    r.pixels = r.reference_rays = double(target_->width()) * target_->height();
    r.output_bytes = r.pixels * 8;
    r.peak_mb = peak_memory_mb();
    return r;
  }

  Row shadows() {
    Row r{"primary_and_shadow_rays"};
    reset_peak_memory();
    std::tie(r.umbra_s, r.reference_s) = fastest(
        repeat_,
        [&] {
          const auto b = shadow::render_shadow_buffer(*scene_, *target_, s_.toward_sun);
          r.rays = double(b.ids.pixels.size() + b.shadow_rays);
        },
        [&] {
          std::vector<std::uint8_t> lit;
          r.reference_rays = double(loop_->shadow_buffer(reference_target_, shading_, lit) + lit.size());
        });
    r.pixels = double(target_->width()) * target_->height();
    r.output_bytes = r.pixels * (4 + 4 + 4 + 4 + 4 + 1);  // ids, depth, three cosines, the mask
    r.peak_mb = peak_memory_mb();
    return r;
  }

  synth::RenderOptions render_options(bool relight, const synth::Layers& layers,
                                      synth::Interpolation how = synth::Interpolation::Bicubic) const {
    synth::RenderOptions o;
    o.layers = layers;
    o.interpolation = how;
    if (relight) {
      light::LightModel model;
      model.cos_theta1 = s_.toward_sun.z();
      light::ChannelLight c;
      c.a = shading_.a, c.b = shading_.b, c.u = 0, c.v = shading_.a;
      model.channels = {c};
      o.relight = synth::Relight{s_.toward_sun, model};
    }
    return o;
  }

  static double output_bytes(const synth::RenderResult& r) {
    return double(r.image.pixels.size() * 4 + r.depth.pixels.size() * 4 + r.normal.pixels.size() * 4 +
                  r.face.pixels.size() * 4 + r.object.pixels.size() * 4 + r.cos_incidence.pixels.size() * 4 +
                  r.shadow_mask.pixels.size() + r.albedo.pixels.size() * 4 + r.source.pixels.size() * 4 +
                  r.source_pixel.pixels.size() * 4 + r.mask.pixels.size());
  }

  // umbra reads its sources with Catmull-Rom by default; `_bilinear` reads them as the reference does.
  Row frame(bool relight, const synth::Layers& layers, synth::Interpolation how = synth::Interpolation::Bicubic) {
    Row r{std::string(relight ? "frame_relit" : "frame_same_sun") + (layers.depth ? "_with_truth" : "") +
          (how == synth::Interpolation::Bilinear ? "_bilinear" : "")};
    const auto options = render_options(relight, layers, how);
    reset_peak_memory();
    synth::RenderResult out;
    std::vector<float> image;
    std::tie(r.umbra_s, r.reference_s) = fastest(
        repeat_,
        [&] {
          out = synth::render_view(*scene_, *target_, set_, defaults_, options);
          r.rays = double(out.rays + out.shadow_rays);
          r.output_bytes = output_bytes(out);
        },
        [&] { loop_->frame(reference_target_, photos_, shading_, relight, image); });
    double sum = 0;
    for (std::size_t i = 0; i < image.size(); ++i) sum += std::abs(double(image[i]) - out.image.pixels[i]);
    r.mean_abs_difference = sum / double(image.size());
    r.pixels = double(target_->width()) * target_->height();
    r.reference_rays = r.rays;  // the same primary and shadow rays
    r.peak_mb = peak_memory_mb();
    return r;
  }

  // Frames along the camera path, everything else made once: umbra's render_view per frame (what
  // umbra-render --sequence does after its setup) against the reference frame per frame.
  Row sequence(synth::Interpolation how = synth::Interpolation::Bicubic) {
    Row r{how == synth::Interpolation::Bilinear ? "sequence_relit_bilinear_per_frame" : "sequence_relit_per_frame"};
    const auto options = render_options(true, {}, how);
    reset_peak_memory();
    std::vector<float> image;
    double umbra_total = 0, reference_total = 0;
    for (const auto& pose : s_.targets) {  // the two in turns, as fastest() does
      auto t0 = Clock::now();
      const auto target = bench::umbra_sensor(pose);
      const auto out = synth::render_view(*scene_, *target, set_, defaults_, options);
      umbra_total += std::chrono::duration<double>(Clock::now() - t0).count();
      r.rays += double(out.rays + out.shadow_rays);
      r.pixels += double(out.image.pixels.size());
      t0 = Clock::now();
      loop_->frame(bench::reference_camera(pose, scene_->local_origin()), photos_, shading_, true, image);
      reference_total += std::chrono::duration<double>(Clock::now() - t0).count();
    }
    const double frames = double(s_.targets.size());
    r.umbra_s = umbra_total / frames;
    r.reference_s = reference_total / frames;
    r.rays /= frames;
    r.reference_rays = r.rays;
    r.pixels /= frames;
    r.output_bytes = r.pixels * 4;
    r.peak_mb = peak_memory_mb();
    return r;
  }

  bench::SpeedScene& s_;
  int repeat_;
  std::unique_ptr<raycast::Scene> scene_;
  std::unique_ptr<bench::reference::Loop> loop_;
  std::vector<synth::Source> sources_;
  synth::SourceSet set_;
  synth::FaceDefaults defaults_;
  std::vector<bench::reference::Photo> photos_;
  std::unique_ptr<sensor::Sensor> target_;
  bench::reference::Pinhole reference_target_;
  bench::reference::Shading shading_;
};

void print_table(const std::vector<nlohmann::json>& rows) {
  std::cout << "| scene | faces | stage | umbra s | reference s | ratio | umbra Mrays/s | reference Mrays/s | "
               "bytes/px | peak MB | agreement |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  char line[512];
  for (const auto& j : rows) {
    char agreement[64] = "";
    if (j.contains("same_face_share"))
      std::snprintf(agreement, sizeof agreement, "%.3f%% same face", 100 * j["same_face_share"].get<double>());
    if (j.contains("mean_abs_difference"))
      std::snprintf(agreement, sizeof agreement, "mean abs diff %.4f", j["mean_abs_difference"].get<double>());
    std::snprintf(line, sizeof line, "| %s | %zu | %s | %.4f | %.4f | %.2f | %.1f | %.1f | %.0f | %.0f | %s |\n",
                  j["scene"].get<std::string>().c_str(), j["faces"].get<std::size_t>(), j["stage"].get<std::string>().c_str(),
                  j["umbra_s"].get<double>(), j["reference_s"].get<double>(), j["ratio_to_reference"].get<double>(),
                  j["umbra_mrays_per_s"].get<double>(), j["reference_mrays_per_s"].get<double>(),
                  j["output_bytes_per_pixel"].get<double>(), j["peak_mb"].get<double>(), agreement);
    std::cout << line;
  }
}

}  // namespace

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-bench-speed",
                   "Times umbra's ray stages against a minimal Embree + TBB loop doing the same work on the same scene, in\n"
                   "the same process: generated scenes of about 400 and 1M triangles, and a real one with --mesh/--views.");
  app.example("umbra-bench-speed --scenes small --repeat 1 --table");
  std::string scenes = "small,large", mesh_path, views_path, stages;
  int repeat = 3, frames = 20;
  bool table = false;
  app.add_option("--scenes", scenes, "generated scenes: small (~400 triangles), large (~1M), none");
  app.add_option("--mesh", mesh_path, "a real scene's mesh (with --views)");
  app.add_option("--views", views_path, "its views: their poses and sizes become pinhole photos");
  app.add_option("--repeat", repeat, "timed runs per stage (the fastest counts)")->check(cli::Range(1, 20));
  app.add_option("--frames", frames, "frames of the sequence stage")->check(cli::Range(1, 1000));
  app.add_option("--stages", stages, "only the stages whose names contain one of these (comma-separated)");
  app.add_flag("--table", table, "print a Markdown table instead of JSON lines");
  return app.run(argc, argv, [&] {
    if (mesh_path.empty() != views_path.empty()) throw UsageError("--mesh and --views go together");
    std::vector<bench::SpeedScene> list;
    if (scenes.find("small") != std::string::npos) list.push_back(bench::generated_scene("small", 10, 16, frames));
    if (scenes.find("large") != std::string::npos) list.push_back(bench::generated_scene("large", 707, 25, frames));
    if (!mesh_path.empty()) list.push_back(bench::real_scene(mesh_path, views_path, frames));
    std::vector<nlohmann::json> rows;
    for (auto& s : list) {
      std::cerr << "umbra-bench-speed: " << s.name << " (" << s.mesh.num_faces() << " faces)\n";
      for (const auto& row : SpeedRun(s, repeat).run(stages)) {
        rows.push_back(row.to_json(s.name, s.mesh.num_faces()));
        if (!table) std::cout << rows.back().dump() << std::endl;
      }
    }
    if (table) print_table(rows);
  });
}
