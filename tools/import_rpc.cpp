// umbra-import-rpc: satellite images with RPC cameras -> views file (one JSON line per image).
#include "common/tool_app.hpp"
#include "core/atomic_file.hpp"
#include "core/progress.hpp"
#include "sensor/rpc_import.hpp"

using namespace umbra;

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-import-rpc",
                   "Reads satellite images (GeoTIFF) and their RPC (an OSSIM .geom beside the image, or the TIFF's RPC tag)\n"
                   "and writes the views file. A crop's offset in its full product comes from the TIFF's ModelTransformation\n"
                   "or tie point. The acquisition time (the sun's) comes from --utc, else from the product: GDAL metadata\n"
                   "IMAGING_DATE + IMAGING_TIME (DIMAP: Pleiades, SPOT) or ACQUISITIONDATETIME, else a dataset id or file\n"
                   "name with the time in it (Airbus DS_PHR1B_2013020808360..., Maxar 13FEB08083609-P1BS-...).");
  app.example("umbra-import-rpc ../shared/data/giza/img1.tif ../shared/data/giza/img2.tif -o demo-out/giza-views.jsonl");
  app.example("umbra-import-rpc ../shared/data/giza/img1.tif ../shared/data/giza/img2.tif \\\n"
              "      --utc 2013-02-08T08:36:09.1Z --utc 2013-02-08T08:36:01.3Z -o demo-out/giza-views-utc.jsonl");
  sensor::RpcImportOptions o;
  std::string output = "-", report_path;
  app.add_option("IMAGES", o.images, "satellite images (TIFF)")->required();
  app.add_option("--geom", o.geoms, "OSSIM keyword lists, one per image (default: IMAGE with .geom, else the TIFF tag)");
  app.add_option("--utc", o.times, "acquisition time per image (ISO 8601 with the time of day and the zone), written to the\n"
                                   "views; default: the product's own (a warning where a given one differs from it)");
  app.add_flag("--rpc-of-image,--full-product", o.rpc_of_image,
               "the RPCs apply to the images' own pixels (whole products, or crops whose RPCs were re-based):\n"
               "no crop offset is read from the TIFF");
  app.add_option("-o,--output", output, "views file ('-' for stdout)");
  app.add_option("--report", report_path, "per image: RPC file, crop offset, time and its source (JSON); default none");
  app.outputs({"-o", "--report"});
  return app.run(argc, argv, [&] {
    const auto imported = sensor::import_rpc_views(o);
    TextOutput out(output);
    io::write_views(out.stream(), imported.views, output);
    out.commit();
    if (!report_path.empty()) cli::write_report(report_path, imported.report);
    for (const auto& image : imported.report["images"])
      summary(image["name"].get<std::string>() + ": " +
              (image["time_source"].is_null() ? std::string("no acquisition time (give --utc)")
                                              : "acquired " + image["utc_time"].get<std::string>() + " (" +
                                                    image["time_source"].get<std::string>() + ")"));
    summary("wrote " + std::to_string(imported.views.size()) + " RPC views");
  });
}
