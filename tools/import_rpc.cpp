// umbra-import-rpc: satellite images with RPC cameras -> views file (one JSON line per image).
#include <filesystem>
#include <iostream>

#include "camera/rpc.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "common/tool_app.hpp"
#include "geo/geotiff.hpp"
#include "io/image.hpp"
#include "io/views.hpp"
#include "sun/sun.hpp"

using namespace umbra;

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-import-rpc",
                   "Reads satellite images (GeoTIFF) and their RPC (an OSSIM .geom beside the image, or the TIFF's RPC tag)\n"
                   "and writes the views file. A crop's offset in its full product comes from the TIFF's ModelTransformation\n"
                   "or tie point.");
  app.example("umbra-import-rpc ../shared/data/giza/img1.tif ../shared/data/giza/img2.tif \\\n"
              "      --utc 2013-02-08T08:36:09.1Z --utc 2013-02-08T08:36:00Z -o demo-out/giza-views.jsonl");
  std::vector<std::string> images, geoms;
  std::string output = "-";
  std::vector<std::string> times;
  bool rpc_of_image = false;
  app.add_option("IMAGES", images, "satellite images (TIFF)")->required();
  app.add_option("--geom", geoms, "OSSIM keyword lists, one per image (default: IMAGE with .geom, else the TIFF tag)");
  app.add_option("--utc", times, "acquisition time per image (ISO 8601 with the time of day and the zone), written to the views");
  app.add_flag("--rpc-of-image,--full-product", rpc_of_image,
               "the RPCs apply to the images' own pixels (whole products, or crops whose RPCs were re-based):\n"
               "no crop offset is read from the TIFF");
  app.add_option("-o,--output", output, "views file ('-' for stdout)");
  app.outputs({"-o"});
  return app.run(argc, argv, [&] {
    using namespace umbra;
    if (!geoms.empty() && geoms.size() != images.size()) throw UsageError("--geom: give one per image or none");
    if (!times.empty() && times.size() != images.size()) throw UsageError("--utc: give one per image or none");
    // A date alone would put the sun wherever midnight has it: the time of day and the zone are required.
    for (const auto& t : times) try {
        sun::parse_time(t);
      } catch (const Error& e) {
        throw UsageError("--utc " + t + ": an acquisition time needs the date, the time of day and the zone "
                         "(2013-02-08T08:36:09.1Z); " + e.what());
      }
    std::vector<io::View> views;
    for (std::size_t i = 0; i < images.size(); ++i) {
      const std::string& image = images[i];
      if (!std::filesystem::exists(image)) fail(image, "", "image not found");
      std::string geom = geoms.empty() ? std::filesystem::path(image).replace_extension(".geom").string() : geoms[i];
      std::optional<camera::RpcCoefficients> rpc;
      if (std::filesystem::exists(geom)) {
        rpc = camera::read_ossim_geom(geom);
      } else {
        if (!geoms.empty()) fail(geom, "", "RPC file not found");
        rpc = geo::read_tiff_rpc(image);
        if (!rpc) fail(image, "", "no RPC: neither " + geom + " nor an RPC tag in the TIFF");
      }
      const auto [width, height] = io::image_size(image);
      Eigen::Vector2d offset(0, 0);
      if (!rpc_of_image) try {
          offset = geo::sensor_crop_offset(image);
        } catch (const Error& e) {
          throw Error(std::string(e.what()) + " (if its RPC already applies to this image's own pixels, as for a whole "
                      "product or a re-based crop, say so with --rpc-of-image)");
        }
      io::View view{std::filesystem::path(image).filename().string(), image, std::nullopt, Rigid3{},
                    camera::RpcCamera(*rpc, width, height, offset, true), {0, 0}, std::nullopt, std::nullopt};
      if (!times.empty()) view.utc_time = times[i];
      views.push_back(view);
    }
    TextOutput out(output);
    io::write_views(out.stream(), views);
    out.commit();
    summary("wrote " + std::to_string(views.size()) + " RPC views");
  });
}
