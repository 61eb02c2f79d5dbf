#include "report/run_report.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/json_reader.hpp"
#include "io/image.hpp"
#include "report/thumbnails.hpp"

namespace umbra::report {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string escaped(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string number(const json& v, int digits = 4) {
  if (!v.is_number()) return "&ndash;";
  std::ostringstream s;
  s.precision(digits);
  s << v.get<double>();
  return s.str();
}

struct Figure {
  std::string label, file;  // file relative to the run folder
};

// The thumbnails of one row of figures, each under its label; files the run lacks are listed instead.
class Gallery {
 public:
  Gallery(const fs::path& run, const RunReportOptions& o, RunReport& r) : run_(run), options_(o), report_(r) {}

  std::string row(const std::string& heading, const std::vector<Figure>& figures) {
    std::ostringstream h;
    h << "<h2>" << escaped(heading) << "</h2>\n<div class=\"row\">\n";
    for (const auto& f : figures) {
      const fs::path source = fs::path(f.file).is_absolute() ? fs::path(f.file) : run_ / f.file;
      if (!fs::exists(source)) {
        ++report_.missing;
        h << "<figure class=\"missing\"><figcaption>" << escaped(f.label) << ": " << escaped(f.file)
          << " is missing</figcaption></figure>\n";
        continue;
      }
      const std::string name = "report/" + std::to_string(report_.images++) + ".png";
      write_thumbnail(source.string(), (run_ / name).string(), options_.thumbnail_size);
      h << "<figure><img src=\"" << name << "\" alt=\"" << escaped(f.label) << "\"><figcaption>" << escaped(f.label)
        << "<br><code>" << escaped(f.file) << "</code></figcaption></figure>\n";
    }
    return h.str() + "</div>\n";
  }

 private:
  fs::path run_;
  const RunReportOptions& options_;
  RunReport& report_;
};

std::string disparity_table(const json& score) {
  std::ostringstream h;
  h << "<table><tr><th>region</th><th>pixels</th><th>density</th><th>mean error (px)</th><th>RMS (px)</th>"
       "<th>median (px)</th><th>bad 1 px</th><th>bad 2 px</th><th>bad 3 px</th></tr>\n";
  for (const char* region : {"visible", "occluded", "all"}) {
    const json& r = score.value(region, json::object());
    const json bad = r.value("bad", json::object());
    h << "<tr><td>" << region << "</td><td>" << number(r.value("pixels", json()), 9) << "</td><td>"
      << number(r.value("density", json())) << "</td><td>" << number(r.value("mean_error_px", json())) << "</td><td>"
      << number(r.value("rms_error_px", json())) << "</td><td>" << number(r.value("median_error_px", json())) << "</td><td>"
      << number(bad.value("1", json())) << "</td><td>" << number(bad.value("2", json())) << "</td><td>"
      << number(bad.value("3", json())) << "</td></tr>\n";
  }
  return h.str() + "</table>\n";
}

std::string dsm_row(const std::string& label, const json& e) {
  const json c = e.value("completeness", json::object());
  std::ostringstream h;
  h << "<tr><td>" << escaped(label) << "</td><td>" << number(e.value("cells", json()), 9) << "</td><td>"
    << number(e.value("mae_m", json())) << "</td><td>" << number(e.value("rmse_m", json())) << "</td><td>"
    << number(e.value("nmad_m", json())) << "</td><td>" << number(e.value("median_error_m", json())) << "</td><td>"
    << number(c.value("0.5m", json())) << "</td><td>" << number(c.value("1m", json())) << "</td><td>"
    << number(c.value("2m", json())) << "</td></tr>\n";
  return h.str();
}

std::string dsm_table(const json& score) {
  std::ostringstream h;
  const json reg = score.value("registration", json::object());
  h << "<p>Registration: shift " << escaped(reg.value("shift_m", json::array()).dump()) << " m, vertical "
    << number(reg.value("vertical_shift_m", json())) << " m.</p>\n";
  h << "<table><tr><th>cells</th><th>count</th><th>MAE (m)</th><th>RMSE (m)</th><th>NMAD (m)</th><th>median (m)</th>"
       "<th>within 0.5 m</th><th>within 1 m</th><th>within 2 m</th></tr>\n";
  h << dsm_row("all (registered)", score.value("all", json::object()));
  h << dsm_row("all (as given)", score.value("unregistered", json::object()));
  for (const auto& o : score.value("objects", json::array()))
    h << dsm_row("object " + std::to_string(o.value("object", 0)) + (o.contains("name") ? " " + o["name"].get<std::string>() : ""), o);
  return h.str() + "</table>\n";
}

std::string timings_table(const json& timings) {
  std::ostringstream h;
  h << "<table><tr><th>stage</th><th>seconds</th></tr>\n";
  double total = 0;
  for (const auto& [stage, seconds] : timings.items()) {
    h << "<tr><td>" << escaped(stage) << "</td><td>" << number(seconds) << "</td></tr>\n";
    if (seconds.is_number()) total += seconds.get<double>();
  }
  h << "<tr><th>total</th><th>" << number(json(total)) << "</th></tr>\n";
  return h.str() + "</table>\n";
}

// Runs in the browser: every image must have loaded (a test reads the console).
const char* kImageCheck = R"(<script>
window.addEventListener("load", () => {
  const images = Array.from(document.images);
  const broken = images.filter((i) => !i.complete || i.naturalWidth === 0);
  broken.forEach((i) => console.error("umbra-report: image not found: " + i.getAttribute("src")));
  if (broken.length === 0) console.log("umbra-report: all " + images.length + " images loaded");
});
</script>
)";

const char* kStyle = R"(<style>
body { font-family: sans-serif; margin: 2em; color: #222; }
.row { display: flex; flex-wrap: wrap; gap: 1em; }
figure { margin: 0; } figure img { max-width: 480px; border: 1px solid #ccc; }
figcaption { font-size: 0.85em; } .missing { color: #b00; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; } td, th { border: 1px solid #ccc; padding: 0.2em 0.6em; text-align: right; }
td:first-child, th:first-child { text-align: left; } code { font-size: 0.85em; }
</style>
)";

}  // namespace

RunReport write_run_report(const RunReportOptions& o) {
  const fs::path run(o.run_dir);
  const json summary = read_json_file((run / "summary.json").string());
  create_folders(run / "report");
  RunReport r;
  r.page = (run / "report.html").string();
  Gallery gallery(run, o, r);
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << escaped(o.title) << "</title>\n"
    << kStyle << "</head><body>\n<h1>" << escaped(o.title) << "</h1>\n<p>Run <code>" << escaped(o.run_dir)
    << "</code>; algorithm under test: <code>" << escaped(summary.value("algorithm", "")) << "</code></p>\n";
  std::vector<Figure> sources;
  for (const auto& s : o.source_images) sources.push_back({fs::path(s).filename().string(), s});
  if (!sources.empty()) h << gallery.row("Inputs: the real images", sources);
  h << gallery.row("The simulated pair and its truth", {{"left (reference)", "left.tif"}, {"right", "right.tif"},
                                                        {"disparity truth", "left.disparity.preview.png"},
                                                        {"objects seen", "left.object.preview.png"}});
  const bool disparity = summary.contains("disparity-score");
  std::vector<Figure> output{{"its DSM", "dsm.tif"}, {"the model's DSM", "model-dsm.tif"}};
  std::vector<Figure> errors{{"DSM error (blue low, red high, magenta missing)", "dsm-error.png"}};
  if (disparity) {
    output.insert(output.begin(), Figure{"disparity", "algorithm-output.tif"});
    errors.insert(errors.begin(), Figure{"disparity error (black 0, yellow 4 px, magenta missing)", "disparity-error.png"});
  }
  h << gallery.row("The algorithm's output", output);
  h << gallery.row("Errors against the model", errors);
  h << "<h2>Metrics</h2>\n";
  if (disparity) h << "<h3>Disparity</h3>\n" << disparity_table(summary["disparity-score"]);
  if (summary.contains("dsm-score")) h << "<h3>DSM</h3>\n" << dsm_table(summary["dsm-score"]);
  h << "<h2>Time per stage</h2>\n" << timings_table(summary.value("timings", json::object()));
  h << kImageCheck << "</body></html>\n";
  AtomicFile file(r.page);
  {
    std::ofstream out(file.temp_path());
    out << h.str();
    if (!out) throw Error(r.page + ": cannot write");
  }
  file.commit();
  return r;
}

}  // namespace umbra::report
