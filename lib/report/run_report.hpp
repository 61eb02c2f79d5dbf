#pragma once
// One static HTML page for a run of the evaluation loop (pipelines/stereo.mk's folder): a contact sheet of the real
// images the renders took their texture from, the rendered pair and its truth, the algorithm's output and its
// error maps, the metrics and the time of each stage. Images become PNG thumbnails under RUN/report/ (browsers
// show neither float TIFFs nor DSMs); the page checks in the browser that every image loaded.
#include <string>
#include <vector>

namespace umbra::report {

struct RunReportOptions {
  std::string run_dir;                   // pipelines/stereo.mk's OUT
  std::string title = "umbra evaluation run";
  std::vector<std::string> source_images;  // the contact sheet (real images)
  int thumbnail_size = 480;              // longest side (px)
};

struct RunReport {
  std::string page;  // RUN/report.html
  std::size_t images = 0, missing = 0;  // images shown; files the run should have and lacks (listed on the page)
};

// Throws umbra::Error when the folder holds no summary.json (not a finished run).
RunReport write_run_report(const RunReportOptions& options);

}  // namespace umbra::report
