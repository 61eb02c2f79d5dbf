#pragma once
// umbra-render's work: which view(s) to render (one new view, or every real view from the others), which real
// images texture it, their normalisation, the render itself (render.hpp), its outputs and ground truth
// (outputs.hpp), and the comparison with a real photo (compare.hpp). One report per render.
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "geo/frame.hpp"
#include "io/views.hpp"
#include "synth/sensor_noise.hpp"
#include "synth/sources.hpp"
#include "synth/outputs.hpp"
#include "synth/render.hpp"

namespace umbra::synth {

struct RenderJob {
  std::vector<io::View> real;         // the real views (the views file)
  std::string real_views_path;        // for messages
  std::optional<io::View> target;     // the new view; none: leave one out
  std::optional<io::View> pair;       // the other view of a pair: correspondence truth toward it (pair_truth.hpp)
  bool pair_rows = false;             // its disparity is a row difference (a pair rectified along columns)
  SensorNoise noise;                  // added to each image after its truth is taken
  std::string output;                 // the image (one target)
  std::string leave_one_out_dir;      // leave one out: DIR/NAME.png per real view
  std::vector<io::View> sequence;     // or every one of these views, sources loaded once: DIR/NAME.png each
  std::string sequence_dir;
  std::vector<std::string> exclude, only;
  std::optional<geo::Frame> frame;
  std::string compare_with;           // a real view's name (one target)
  // Relighting: each source's image is its pseudo-albedo; `image_of` names it (the views' images otherwise).
  std::function<std::string(const io::View&)> image_of;
  SourceBufferOptions source_buffers;  // how the sources' item buffers are cast, read or cached
  int footprint_step = 8;
  std::string normalisation = "affine";
  std::string interpolation = "bicubic";
  std::string sky_cache;  // folder of sky fields keyed by mesh and terms (light/sky_field_cache.hpp); "" none  // how the sources are read between pixels (sources.hpp)
  std::string transforms_path;        // where the normalisation's transforms go (one target)
  bool stats = false;
  // "auto": a relit render of photos (8-bit sources, which umbra-albedo decoded from sRGB) is sRGB-encoded again
  // in 8/16-bit outputs, like its photos; a render under the sources' own light keeps their values as they are.
  // "linear": as computed. "srgb": encoded (8/16-bit outputs).
  std::string output_encoding = "auto";
  OutputOptions outputs;
  RenderOptions render;
};

// Renders every target and hands each report to `on_report` as it is done; returns the leave-one-out summary
// (median NCC against the baseline) or the sequence's (frames, seconds, frames per second), null for a single
// target.
nlohmann::json run_render_job(const raycast::Scene& scene, RenderJob job, const std::function<void(const nlohmann::json&)>& on_report);

}  // namespace umbra::synth
