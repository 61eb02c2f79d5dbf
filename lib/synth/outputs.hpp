#pragma once
// What umbra-render writes and checks: the image (8/16-bit or float, sRGB-encoded on request, a GeoTIFF with
// RPC for an RPC camera), the ground-truth layers beside it with PNG previews, and the comparison of a render
// with a real image against the baseline of the nearest real photo as it is.
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "camera/rpc.hpp"
#include "io/views.hpp"
#include "mesh/mesh.hpp"
#include "synth/render.hpp"

namespace umbra::synth {

struct OutputOptions {
  int bits = 0;        // 8, 16, 32 (float); 0: 8 for .png, 32 otherwise
  bool source_bits = false;  // instead: the sources' own container (8 or 16 bits; float sources: float)
  bool srgb = false;   // encode 8/16-bit output with the sRGB transfer function
  bool previews = false;
  std::optional<camera::RpcCoefficients> rpc;  // the new view's RPC, stored in its float TIFFs
  bool relit = false;  // the render has a new light (its albedo layer is a pseudo-albedo)
};

// `path`'s extension picks the format; layers go to the same name with .depth.tif, .normal.tif, .face.tif,
// .object.tif, .cos.tif, .shadow.png, .albedo.tif, .source.tif, .source-pixel.tif, .mask.png, .samples.tif, and
// (float64) .ground.tif, .lonlath.tif, .ideal-pixel.tif with (float) .displacement.tif; with a pair,
// .pair-pixel.tif (float64), .disparity.tif and .pair-visibility.png (synth/pair_truth.hpp).
// Returns {"image": path, "layers": {name: path}, "previews": {...}}. The image is written last, after its layers.
nlohmann::json write_outputs(const std::string& path, const RenderResult& result, const Layers& layers,
                             const OutputOptions& options);
// Every file a render to `path` may write (the image, each layer, each preview), for checking before a run
// that no two renders of it share a name.
std::vector<std::string> output_files(const std::string& path);

// What a render did, as the tool reports it: size, sources used and left out, rays, shadow rays, samples per
// pixel, pixel counts per mask bit, time, and the files written.
nlohmann::json render_report(const RenderResult& result, const sensor::Sensor& target, const io::View& view,
                             const SourceSet& used, const std::vector<std::string>& left_out, bool relit,
                             const nlohmann::json& written);

// NCC and PSNR of the render against the real image of `view`, on the pixels some source sees (mask without
// default or no-information bits), overall and per object; and the same for the nearest source photo (camera
// centres) taken as it is, the baseline a render must beat; for a target whose grid no source shares (RPC,
// pushbroom, another size), the source that sees the surface from the nearest direction carried onto the target's
// pixels through the model, with no visibility test and no change of light. Needs the mask and object layers. `srgb`: the render
// is linear light and the real image sRGB-encoded (a photo): the render is encoded before the comparison.
// `photo_path`: a source's photo by name, where the sources' pixels are not the photos (relighting maps
// pseudo-albedo): the baseline is always a photo as it is.
nlohmann::json compare_with_view(const RenderResult& result, const io::View& view, const SourceSet& sources,
                                 const sensor::Sensor& target, const raycast::Scene& scene, bool srgb = false,
                                 const std::function<std::string(const std::string&)>& photo_path = {});

}  // namespace umbra::synth
