#pragma once
// The real images a new view is textured from (paper sections 2.2-2.4): each with its sensor, its pixels (the
// photo as it is, or its pseudo-albedo) and its item buffer, the per-face default values they give, and the
// histogram normalisation that makes them agree before mapping.
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "geo/frame.hpp"
#include "core/image.hpp"
#include "io/views.hpp"
#include "mesh/mesh.hpp"
#include "raycast/item_buffer.hpp"
#include "raycast/scene.hpp"
#include "sensor/sensor.hpp"
#include "synth/source_image.hpp"

namespace umbra::synth {

// How a source's pixels are read between their centres. Bicubic (Catmull-Rom, kept within the four nearest
// pixels' range so that it never rings) keeps more of a texture's detail: bilinear blurs it once more on top of
// the camera's own pixel footprint, which costs 1-2 dB on textured ground against a path tracer (docs/light.md).
enum class Interpolation { Bilinear, Bicubic };
Interpolation parse_interpolation(const std::string& name);  // "bilinear", "bicubic"; throws umbra::Error

struct Source {
  std::string name;
  std::unique_ptr<sensor::Sensor> sensor;
  SourceImage image;        // values mapped onto the model (8-bit photos as bytes)
  raycast::ItemBuffer buffer;   // ids and range depth at the image's own pixels
  // How the buffer was had: "cast", "read" (umbra-itembuf's files), "cache" (read from the cache) or "cast and
  // cached" (cast, then stored in the cache).
  std::string buffer_origin = "cast";
  std::vector<double> gain, offset;  // per channel: value' = gain·value + offset (identity without normalisation)

  // Every channel at a pixel position (umbra's convention: the upper-left pixel's centre is 0.5, 0.5), clamped at
  // the image border, into values[0, channels): bilinear, or Catmull-Rom over the 4 x 4 pixels around the
  // position clamped to the range of the 2 x 2 nearest.
  void sample(const Eigen::Vector2d& pixel, Interpolation how, float* values) const;
};

// The sources one render uses (a leave-one-out run renders each source's view from the others).
using SourceSet = std::vector<const Source*>;
SourceSet all_of(const std::vector<Source>& sources);

// Which of the sensors can image at least one of the points (in front of it and inside its image): a photo
// that cannot see any point the new view sees is never loaded.
std::vector<bool> reaches(const std::vector<const sensor::Sensor*>& sensors, const std::vector<Eigen::Vector3d>& points);

// The paper's default value: per face the mean over every pixel of every source where the face is visible,
// and the global mean for faces no source sees.
struct FaceDefaults {
  int channels = 0;
  std::vector<float> mean;          // faces × channels, NaN where the face is seen nowhere
  std::vector<std::uint32_t> pixels;  // per face: how many source pixels the mean is over
  std::vector<float> global;        // per channel
  bool seen(std::uint32_t face) const { return pixels[face] > 0; }
};
FaceDefaults face_defaults(const SourceSet& sources, std::size_t faces);

enum class Normalisation { None, Gain, Affine };
Normalisation parse_normalisation(const std::string& name);  // "none", "gain", "affine"; throws umbra::Error

// Histogram normalisation across the sources before mapping: per source and channel, the gain (and offset)
// that brings its values at the faces' centres onto the median of all sources' values there, by least squares
// (Cauchy-weighted, alternated with the references until the transforms settle, at most 50 rounds) over the
// faces that two or more sources see clearly (the whole 3x3 neighbourhood on the face; of a large model an even
// spread of about 50,000 faces). The mean transform is made the identity. Sets Source::gain/offset;
// returns the transforms as data ([{name, gain, offset, faces, rounds, converged}]); a source sharing fewer than
// 10 faces is left as it is.
nlohmann::json normalise(const std::vector<Source*>& sources, const mesh::TriangleMesh& mesh, Normalisation mode);

// A real image made from a known texture (tests, benchmarks, checks against analytic truth): each pixel the
// texture where its centre ray meets the model (0 where it meets nothing), with its item buffer, gain 1, offset 0.
Source textured_source(const raycast::Scene& scene, std::unique_ptr<sensor::Sensor> sensor, const std::string& name,
                       const std::function<double(const Eigen::Vector3d&)>& texture);

// How the sources' item buffers are had: cast (k x k supersampled, or adaptively: k x k only where faces meet),
// read from umbra-itembuf's folder of NAME.ids.tif and NAME.depth.tif (range depth), or from a cache folder
// keyed by content (raycast/item_buffer_cache.hpp: read when there, cast and stored when not).
struct SourceBufferOptions {
  int supersampling = 1;
  bool adaptive = false;
  std::string itembuf_dir;  // umbra-itembuf's output folder
  std::string cache_dir;    // a content-keyed cache
};

// The sources of a render: of `views`, those that can see one of `points` (the new view's, visible_points()),
// each with its item buffer and the image `image_of(view)` names. The others are not loaded; their names go to
// `left_out`. Item buffers read from a folder or a cache are checked against 2000 freshly cast rays (same face
// and depth): a file of umbra-itembuf's that fails is refused as made from another mesh, pose or depth kind; a
// cache entry that fails is cast again (with a line on stderr). Throws umbra::Error naming the view whose image
// and camera differ in size.
std::vector<Source> load_sources(const raycast::Scene& scene, const std::vector<io::View>& views,
                                 const std::optional<geo::Frame>& frame,
                                 const std::function<std::string(const io::View&)>& image_of,
                                 const std::vector<Eigen::Vector3d>& points, const SourceBufferOptions& buffers,
                                 std::vector<std::string>& left_out);

// The sources of one render: all of `sources` but the one named `leave_out` (a leave-one-out run renders each
// view from the others), and of those only the ones that reach `points` (the target's visible_points()); the
// names of the others go to `left_out`.
std::vector<Source*> sources_for(std::vector<Source>& sources, const std::vector<Eigen::Vector3d>& points,
                                 const std::string& leave_out, std::vector<std::string>& left_out);

}  // namespace umbra::synth
