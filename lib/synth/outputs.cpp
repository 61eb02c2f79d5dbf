#include "synth/outputs.hpp"

#include <functional>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/statistics.hpp"
#include "geo/geotiff.hpp"
#include "shadow/shadow_buffer.hpp"
#include "synth/compare.hpp"
#include "io/image.hpp"

namespace umbra::synth {

namespace {

std::string lower_extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e;
}

Image<std::uint8_t> stretched(const Image<float>& image) {
  std::vector<double> values;
  for (float v : image.pixels)
    if (std::isfinite(v)) values.push_back(v);
  const double lo = values.empty() ? 0 : quantile(values, 0.005), hi = values.empty() ? 1 : quantile(values, 0.995);
  Image<std::uint8_t> out(image.width, image.height, image.channels, 0);
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    if (std::isfinite(image.pixels[i]))  // a constant layer (one sample everywhere) shows as mid grey
      out.pixels[i] = hi > lo ? std::uint8_t(std::lround(255 * std::clamp((image.pixels[i] - lo) / (hi - lo), 0.0, 1.0)))
                              : std::uint8_t(128);
  return out;
}

// A colour per small integer (0 black), for ids and source indices.
std::array<std::uint8_t, 3> colour_of(std::uint32_t v) {
  if (v == 0) return {0, 0, 0};
  std::uint32_t h = v * 2654435761u;
  return {std::uint8_t(64 + (h & 0x7f)), std::uint8_t(64 + ((h >> 8) & 0x7f)), std::uint8_t(64 + ((h >> 16) & 0x7f))};
}

Image<std::uint8_t> coloured(const Image<std::uint32_t>& ids) {
  Image<std::uint8_t> out(ids.width, ids.height, 3, 0);
  for (int y = 0; y < ids.height; ++y)
    for (int x = 0; x < ids.width; ++x) {
      const auto c = colour_of(ids.at(x, y));
      for (int k = 0; k < 3; ++k) out.at(x, y, k) = c[k];
    }
  return out;
}

}  // namespace

namespace {

// white: a source sees it; blue: default-filled; red: neighbourhood failed; yellow: tangential; black: none
Image<std::uint8_t> mask_colours(const Image<std::uint8_t>& mask) {
  Image<std::uint8_t> m(mask.width, mask.height, 3, 255);
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x) {
      const auto b = mask.at(x, y);
      std::array<std::uint8_t, 3> c{255, 255, 255};
      if (b & kTangential) c = {230, 200, 40};
      if (b & kNeighbourhoodFailed) c = {220, 60, 60};
      if (b & kDefaultFilled) c = {60, 90, 220};
      if (b & kNoInformation) c = {0, 0, 0};
      for (int k = 0; k < 3; ++k) m.at(x, y, k) = c[k];
    }
  return m;
}

Image<float> vector_lengths(const Image<float>& vectors) {
  Image<float> size(vectors.width, vectors.height, 1, NAN);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) size.at(x, y) = std::hypot(vectors.at(x, y, 0), vectors.at(x, y, 1));
  return size;
}

}  // namespace

namespace {

// Every file a render may write beside its image: layer name -> suffix of the image's name without extension.
const std::vector<std::pair<std::string, std::string>>& layer_suffixes() {
  static const std::vector<std::pair<std::string, std::string>> table = {
      {"depth", ".depth.tif"}, {"normal", ".normal.tif"}, {"face", ".face.tif"}, {"object", ".object.tif"},
      {"cos_incidence", ".cos.tif"}, {"shadow_mask", ".shadow.png"}, {"albedo", ".albedo.tif"},
      {"source", ".source.tif"}, {"source_pixel", ".source-pixel.tif"}, {"mask", ".mask.png"},
      {"ground", ".ground.tif"}, {"lonlath", ".lonlath.tif"}, {"ideal_pixel", ".ideal-pixel.tif"},
      {"displacement", ".displacement.tif"}, {"pair_pixel", ".pair-pixel.tif"}, {"disparity", ".disparity.tif"},
      {"pair_visibility", ".pair-visibility.png"}, {"samples", ".samples.tif"}};
  return table;
}

const std::vector<std::string>& preview_names() {
  static const std::vector<std::string> names = {"depth", "normal", "face", "object", "shadow", "albedo",
                                                 "source", "mask", "displacement", "disparity", "samples"};
  return names;
}

std::string base_of(const std::string& path) {
  return (std::filesystem::path(path).parent_path() / std::filesystem::path(path).stem()).string();
}

std::string preview_path(const std::string& base, const std::string& name) { return base + "." + name + ".preview.png"; }

class LayerWriter {
 public:
  LayerWriter(const std::string& path, const OutputOptions& options, nlohmann::json& out)
      : base_(base_of(path)), options_(options), out_(out) {}

  std::string layer(const std::string& name) {
    for (const auto& [layer_name, suffix] : layer_suffixes())
      if (layer_name == name) return out_["layers"][name] = base_ + suffix;
    throw Error("render outputs: no layer named " + name);
  }
  void preview(const std::string& name, const Image<std::uint8_t>& image) {
    if (!options_.previews) return;
    const std::string p = preview_path(base_, name);
    io::write_image(p, image);
    out_["previews"][name] = p;
  }

 private:
  std::string base_;
  const OutputOptions& options_;
  nlohmann::json& out_;
};

void write_geometry_layers(LayerWriter& w, const RenderResult& r, const Layers& L, const OutputOptions& o) {
  if (L.depth) {
    const std::string p = w.layer("depth");
    if (o.rpc) geo::write_rpc_tiff(p, r.depth, *o.rpc, NAN);
    else io::write_image(p, r.depth, L.depth_along_axis ? "umbra depth: z along the camera's optical axis (scene units), NaN: no model"
                                                        : "umbra depth: range along each pixel's ray from the sensor (scene units), NaN: no model");
    w.preview("depth", stretched(r.depth));
  }
  if (L.normal) {
    io::write_image(w.layer("normal"), r.normal);
    Image<std::uint8_t> n(r.normal.width, r.normal.height, 3, 0);
    for (std::size_t i = 0; i < r.normal.pixels.size(); ++i)
      if (std::isfinite(r.normal.pixels[i])) n.pixels[i] = std::uint8_t(std::lround(127.5 * (r.normal.pixels[i] + 1)));
    w.preview("normal", n);
  }
  if (L.face) {
    io::write_image(w.layer("face"), r.face, "umbra face: face index + 1 of the mesh (0: no model)");
    w.preview("face", coloured(r.face));
  }
  if (L.object) {
    io::write_image(w.layer("object"), r.object, "umbra object: object id + 1 of the mesh (0: no model)");
    w.preview("object", coloured(r.object));
  }
  if (!r.ground.pixels.empty()) io::write_image(w.layer("ground"), r.ground);
  if (!r.geodetic.pixels.empty()) io::write_image(w.layer("lonlath"), r.geodetic);
  if (!r.ideal_pixel.pixels.empty()) io::write_image(w.layer("ideal_pixel"), r.ideal_pixel);
  if (!r.displacement.pixels.empty()) {
    io::write_image(w.layer("displacement"), r.displacement);
    w.preview("displacement", stretched(vector_lengths(r.displacement)));
  }
  if (!r.pair_pixel.pixels.empty()) {
    io::write_image(w.layer("pair_pixel"), r.pair_pixel);
    io::write_image(w.layer("disparity"), r.disparity);
    io::write_image(w.layer("pair_visibility"), r.pair_visibility);
    w.preview("disparity", stretched(r.disparity));
  }
}

void write_light_layers(LayerWriter& w, const RenderResult& r, const Layers& L, bool relit) {
  if (L.shading) {
    io::write_image(w.layer("cos_incidence"), r.cos_incidence);
    io::write_image(w.layer("shadow_mask"), r.shadow_mask);
    Image<std::uint8_t> s(r.shadow_mask.width, r.shadow_mask.height, 1, 0);
    const std::uint8_t grey[8] = {255, 110, 40, 0, 180, 0, 0, 0};  // lit, attached, cast, no model, penumbra
    for (std::size_t i = 0; i < s.pixels.size(); ++i) s.pixels[i] = grey[r.shadow_mask.pixels[i] & 7];
    w.preview("shadow", s);
  }
  if (L.albedo) {
    io::write_image(w.layer("albedo"), r.albedo,
                    relit ? "umbra albedo: the pseudo-albedo mapped onto the model, before the new light"
                          : "umbra albedo: the sources' values mapped onto the model (the photos' own light, not an albedo)");
    w.preview("albedo", stretched(r.albedo));
  }
  if (L.source) {
    io::write_image(w.layer("source"), r.source);
    io::write_image(w.layer("source_pixel"), r.source_pixel);
    w.preview("source", coloured(r.source));
  }
  if (L.mask) {
    io::write_image(w.layer("mask"), r.mask);
    w.preview("mask", mask_colours(r.mask));
  }
  if (L.samples) {
    io::write_image(w.layer("samples"), r.samples);
    Image<float> f(r.samples.width, r.samples.height, 1);
    for (std::size_t i = 0; i < f.pixels.size(); ++i) f.pixels[i] = float(r.samples.pixels[i]);
    w.preview("samples", stretched(f));
  }
}

}  // namespace

std::vector<std::string> output_files(const std::string& path) {
  std::vector<std::string> files = {path};
  const std::string base = base_of(path);
  for (const auto& [name, suffix] : layer_suffixes()) files.push_back(base + suffix);
  for (const auto& name : preview_names()) files.push_back(preview_path(base, name));
  return files;
}

nlohmann::json write_outputs(const std::string& path, const RenderResult& r, const Layers& L, const OutputOptions& o) {
  const std::string ext = lower_extension(path);
  if (ext != ".png" && ext != ".tif" && ext != ".tiff" && ext != ".exr")
    fail(path, "", "the output must end in .png, .tif, .tiff or .exr");
  const int bits = o.bits ? o.bits : ext == ".png" ? 8 : 32;
  if (ext == ".png" && bits == 32) fail(path, "", "PNG stores 8 or 16 bits, not float");
  if (ext == ".exr" && bits != 32) fail(path, "", "EXR output is float (--bits 32)");
  if (!std::filesystem::path(path).parent_path().empty())
    create_folders(std::filesystem::path(path).parent_path());
  nlohmann::json out = {{"image", path}, {"layers", nlohmann::json::object()}, {"previews", nlohmann::json::object()}};
  LayerWriter writer(path, o, out);
  write_geometry_layers(writer, r, L, o);
  write_light_layers(writer, r, L, o.relit);
  // The image last: a run killed before the end leaves no image, so make (whose target it is) renders again.
  Image<float> image = r.image;
  if (o.srgb && bits != 32) io::linear_to_srgb(image);
  if (o.rpc && bits == 32 && ext != ".exr")
    geo::write_rpc_tiff(path, image, *o.rpc, NAN);
  else
    io::write_image(path, image, bits);
  return out;
}

namespace {

nlohmann::json agreement_json(const Agreement& a) {
  nlohmann::json j = {{"ncc", a.ncc}, {"psnr_db", a.psnr_db}, {"psnr_peak", a.peak}, {"rmse", a.rmse}, {"pixels", a.pixels}};
  if (a.peak_bits > 0) j["psnr_peak_bits"] = a.peak_bits;  // the peak is 2^bits - 1 in the data's own codes
  return j;
}

}  // namespace

nlohmann::json render_report(const RenderResult& r, const sensor::Sensor& target, const io::View& view,
                             const SourceSet& used, const std::vector<std::string>& left_out, bool relit,
                             const nlohmann::json& written) {
  nlohmann::json report = {{"view", view.name},
                           {"width", target.width()},
                           {"height", target.height()},
                           {"sources", nlohmann::json::array()},
                           {"left_out", left_out},
                           {"relit", relit},
                           {"rays", r.rays},
                           {"shadow_rays", r.shadow_rays},
                           {"samples_per_pixel", double(r.rays) / (double(target.width()) * target.height())},
                           {"pixels", {{"default_filled", r.pixels_default},
                                       {"neighbourhood_failed", r.pixels_neighbourhood_failed},
                                       {"tangential", r.pixels_tangential},
                                       {"no_information", r.pixels_no_information},
                                       {"refined", r.pixels_refined}}},
                           {"render_seconds", r.seconds},
                           {"outputs", written}};
  nlohmann::json origins = nlohmann::json::object();  // how the sources' item buffers were had, and how many
  for (const Source* s : used) {
    report["sources"].push_back(s->name);
    origins[s->buffer_origin] = origins.value(s->buffer_origin, 0) + 1;
  }
  report["source_buffers"] = origins;
  return report;
}

namespace {

// A source's own pixels at a position (umbra's convention: pixel centres at +0.5), bilinear; NaN outside.
float raw_bilinear(const Image<float>& image, const Eigen::Vector2d& pixel, int c) {
  const double x = pixel.x() - 0.5, y = pixel.y() - 0.5;
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= image.width || y0 + 1 >= image.height) return NAN;
  const double fx = x - x0, fy = y - y0;
  return float((1 - fy) * ((1 - fx) * image.at(x0, y0, c) + fx * image.at(x0 + 1, y0, c)) +
               fy * ((1 - fx) * image.at(x0, y0 + 1, c) + fx * image.at(x0 + 1, y0 + 1, c)));
}

struct WarpedBaseline {
  const Source* source = nullptr;
  double angle_deg = 0;
  Image<float> image;  // on the target's grid, NaN where the source has no pixel
};

// For targets whose grid no source shares (RPC, pushbroom, other sizes): the source that looks at the rendered
// surface from the nearest direction, its pixels carried to the target's through the model (each target pixel's
// surface point projected into it), with no visibility test and no change of light: the source as it is.
std::optional<WarpedBaseline> warped_baseline(const raycast::Scene& scene, const SourceSet& sources,
                                              const sensor::Sensor& target, const Image<std::uint8_t>& use, int channels,
                                              const std::function<Image<float>(const Source&)>& photo_of) {
  const int w = use.width, h = use.height;
  auto surface_point = [&](int x, int y) -> std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> {
    const auto ray = target.ray({x + 0.5, y + 0.5});
    const auto hit = ray ? scene.intersect(ray->origin, ray->direction) : std::nullopt;
    if (!hit) return std::nullopt;
    return std::pair{ray->origin + hit->distance * ray->direction, ray->direction};
  };
  // The viewing direction at the middle of what the target sees.
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), look = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (int y = 0; y < h; y += 8)
    for (int x = 0; x < w; x += 8)
      if (use.at(x, y))
        if (const auto p = surface_point(x, y)) sum += p->first, look += p->second, ++n;
  if (n == 0) return std::nullopt;
  const Eigen::Vector3d centre = sum / double(n), toward_target = -look.normalized();
  WarpedBaseline best;
  double best_cos = -2;
  for (const Source* s : sources) {
    if (s->image.channels != channels) continue;
    const auto pixel = s->sensor->project(centre);
    const auto ray = pixel ? s->sensor->ray(*pixel) : std::nullopt;
    if (!ray) continue;
    const double c = -ray->direction.dot(toward_target);
    if (c > best_cos) best_cos = c, best.source = s;
  }
  if (!best.source) return std::nullopt;
  best.angle_deg = std::acos(std::clamp(best_cos, -1.0, 1.0)) * 180 / M_PI;
  best.image = Image<float>(w, h, channels, NAN);
  const Image<float> photo = photo_of(*best.source);
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      if (!use.at(x, y)) continue;
      const auto p = surface_point(x, y);
      const auto pixel = p ? best.source->sensor->project(p->first) : std::nullopt;
      if (!pixel) continue;
      for (int c = 0; c < channels; ++c) best.image.at(x, y, c) = raw_bilinear(photo, *pixel, c);
    }
  });
  return best;
}

}  // namespace

namespace {

// The agreement in sun and in shade under the render's sun (its shadow mask), pixels whose 8 neighbours are all of
// their class: a relit view's self-check, where the old shadows show as the shade's error.
nlohmann::json light_class_agreement(const Image<float>& rendered, const Image<float>& real, const Image<std::uint8_t>& use,
                                     const Image<std::uint8_t>& shadow, int bits) {
  const int w = use.width, h = use.height;
  auto class_of = [&](int x, int y) {
    const auto m = shadow.at(x, y);
    return m == shadow::kLit ? 1 : m == shadow::kAttached || m == shadow::kCast ? 2 : 0;
  };
  Image<std::uint8_t> sunlit(w, h, 1, 0), shade(w, h, 1, 0);
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x) {
      const int c = class_of(x, y);
      if (!c || !use.at(x, y)) continue;
      bool interior = true;
      for (int dy = -1; dy <= 1 && interior; ++dy)
        for (int dx = -1; dx <= 1 && interior; ++dx) interior = class_of(x + dx, y + dy) == c && use.at(x + dx, y + dy);
      if (interior) (c == 1 ? sunlit : shade).at(x, y) = 1;
    }
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [name, m] : {std::pair{"sunlit", &sunlit}, std::pair{"shade", &shade}}) {
    std::size_t n = 0;
    for (const auto v : m->pixels) n += v;
    out[name] = n >= 2 ? agreement_json(compare_images(rendered, real, *m, bits)) : nlohmann::json(nullptr);
  }
  return out;
}

}  // namespace

nlohmann::json compare_with_view(const RenderResult& r, const io::View& view, const SourceSet& sources,
                                 const sensor::Sensor& target, const raycast::Scene& scene, bool srgb,
                                 const std::function<std::string(const std::string&)>& photo_path) {
  // The baseline is a photo as it is: a relit render's sources hold pseudo-albedo, so its photo is read again.
  auto photo_of = [&](const Source& s) {
    const std::string path = photo_path ? photo_path(s.name) : "";
    return path.empty() ? s.image.to_float() : io::read_image_float(path);
  };
  const mesh::TriangleMesh& mesh = scene.mesh();
  if (view.image.empty()) fail(view.name, "", "--compare needs a view with an image");
  if (r.mask.pixels.empty() || r.object.pixels.empty()) throw Error("compare: the render has no mask or object layer");
  const Image<float> real = io::read_image_float(view.image);
  const int bits = io::integer_bits(view.image);
  Image<std::uint8_t> use(r.image.width, r.image.height, 1, 0);
  for (std::size_t i = 0; i < use.pixels.size(); ++i)
    use.pixels[i] = (r.mask.pixels[i] & (kDefaultFilled | kNoInformation)) == 0;
  nlohmann::json out = {{"with", view.name}, {"render_srgb_encoded", srgb}};
  Image<float> rendered = r.image;
  if (srgb) io::linear_to_srgb(rendered);
  out["render"] = agreement_json(compare_images(rendered, real, use, bits));
  const ShiftSearch shift = best_shift(rendered, real, use);
  out["render"]["best_shift_px"] = {shift.best_dx, shift.best_dy};
  out["render"]["ncc_at_best_shift"] = shift.ncc_at_best;
  std::map<std::uint32_t, Image<std::uint8_t>> per_object;
  for (std::size_t i = 0; i < use.pixels.size(); ++i) {
    if (!use.pixels[i]) continue;
    auto& m = per_object.try_emplace(r.object.pixels[i] - 1, use.width, use.height, 1, std::uint8_t(0)).first->second;
    m.pixels[i] = 1;
  }
  // The nearest real photo (camera centre) as it is: what the render must beat.
  const auto* central = dynamic_cast<const sensor::CentralSensor*>(&target);
  const Source* nearest = nullptr;
  double best = INFINITY;
  for (const Source* s : sources) {
    const auto* c = dynamic_cast<const sensor::CentralSensor*>(s->sensor.get());
    if (!central || !c || s->image.width != real.width || s->image.height != real.height ||
        s->image.channels != real.channels || (photo_path && photo_path(s->name).empty()))
      continue;
    const double d = (c->centre() - central->centre()).norm();
    if (d < best) best = d, nearest = s;
  }
  if (nearest) {
    out["baseline"] = agreement_json(compare_images(photo_of(*nearest), real, use, bits));
    out["baseline"]["photo"] = nearest->name;
    out["baseline"]["centre_distance"] = best;
  } else if (const auto warped = warped_baseline(scene, sources, target, use, real.channels, photo_of)) {
    Image<std::uint8_t> covered = use;
    for (std::size_t i = 0; i < covered.pixels.size(); ++i)
      covered.pixels[i] = covered.pixels[i] && warped->image.pixels[i * std::size_t(real.channels)] ==
                                                   warped->image.pixels[i * std::size_t(real.channels)];
    out["baseline"] = agreement_json(compare_images(warped->image, real, covered, bits));
    out["baseline"]["photo"] = warped->source->name;
    out["baseline"]["resampled_through_model"] = true;
    out["baseline"]["direction_angle_deg"] = warped->angle_deg;
  } else {
    out["baseline"] = "none: no source sees what the render shows";
  }
  nlohmann::json objects = nlohmann::json::object();
  for (const auto& [id, m] : per_object) {
    std::size_t n = 0;
    for (auto v : m.pixels) n += v;
    if (n < 2) continue;
    nlohmann::json o = agreement_json(compare_images(rendered, real, m, bits));
    if (id < mesh.object_names.size() && !mesh.object_names[id].empty()) o["name"] = mesh.object_names[id];
    objects[std::to_string(id)] = o;
  }
  out["objects"] = objects;
  if (!r.shadow_mask.pixels.empty()) out["light_classes"] = light_class_agreement(rendered, real, use, r.shadow_mask, bits);
  return out;
}

}  // namespace umbra::synth
