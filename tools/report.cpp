// umbra-report: one static HTML page for a run of the evaluation loop (report/run_report.hpp).
#include <filesystem>

#include "common/scene_options.hpp"
#include "common/tool_app.hpp"
#include "report/run_report.hpp"

using namespace umbra;

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-report",
                   "Writes RUN/report.html for a run of the evaluation loop (pipelines/stereo.mk's folder): the real images\n"
                   "the pair was textured from, the rendered pair and its truth, the algorithm's output, its error maps, the\n"
                   "metrics and the time per stage. Thumbnails go to RUN/report/; open the page in any browser.");
  app.example("umbra-report --run demo-out/stereo --views demo-out/views.jsonl --title 'SGBM on the sample'");
  report::RunReportOptions options;
  cli::SceneOptions scene;
  app.add_option("--run", options.run_dir, "the run's folder (with summary.json)")->required();
  scene.add_views(app, false, "views file whose images make the contact sheet of inputs");
  scene.add_view(app, true, "only these views' images in the contact sheet (repeatable)");
  app.add_option("--title", options.title, "the page's title");
  app.add_option("--thumbnail-size", options.thumbnail_size, "longest side of the thumbnails (px)")->check(cli::Range(64, 4096));
  return app.run(argc, argv, [&] {
    if (!scene.views_path.empty())
      for (const auto& v : scene.read_views())
        if (!v.image.empty()) options.source_images.push_back(std::filesystem::absolute(v.image).string());
    const auto r = report::write_run_report(options);
    cli::print_line({{"page", r.page}, {"images", r.images}, {"missing", r.missing}});
  });
}
