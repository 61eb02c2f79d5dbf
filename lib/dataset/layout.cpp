#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "dataset/settings.hpp"
#include "io/view_files.hpp"

namespace umbra::dataset {

namespace {

namespace fs = std::filesystem;

// make cannot name a file with whitespace, '$', '#', ':' or '%' in it.
const std::string& make_safe(const std::string& path, const std::string& what) {
  if (path.find_first_of(" \t\n$#:%\\'\"") != std::string::npos)
    throw Error(what + " \"" + path + "\": a path make can name has no spaces, quotes or any of $ # : % \\");
  return path;
}

// Writes `content` to `path` unless the file already holds it: its time stamp then tells make it changed.
bool write_if_changed(const fs::path& path, const std::string& content) {
  {
    std::ifstream in(path, std::ios::binary);
    if (in) {
      std::ostringstream old;
      old << in.rdbuf();
      if (old.str() == content) return false;
    }
  }
  AtomicFile file(path);
  {
    std::ofstream out(file.temp_path(), std::ios::binary);
    out << content;
    if (!out) throw Error(path.string() + ": cannot write");
  }
  file.commit();
  return true;
}

std::string sun_part(const Sun& sun) {
  if (sun.toward_sun.empty()) return nlohmann::json{{"own_light", true}}.dump() + "\n";
  return nlohmann::json{{"toward_sun", sun.toward_sun}}.dump() + "\n";
}

std::string sun_arguments(const Settings& s, const Sun& sun) {
  if (sun.toward_sun.empty()) return "";
  std::ostringstream a;
  a.precision(17);
  a << "--albedo-dir " << s.albedo_dir << " --light " << s.light << " --toward-sun " << sun.toward_sun[0] << ' '
    << sun.toward_sun[1] << ' ' << sun.toward_sun[2];
  return a.str();
}

std::string joined(const std::vector<std::string>& words) {
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : " ") + w;
  return out;
}

// What every render reads: the scene's files (with the pseudo-albedo of every real view when relighting).
std::vector<std::string> scene_files(const Settings& s) {
  std::vector<std::string> files{s.views, s.mesh};
  if (!s.frame.empty()) files.push_back(s.frame);
  if (!s.light.empty()) files.push_back(s.light);
  if (!s.albedo_dir.empty())
    for (const auto& name : s.real_views)
      if (s.sources.empty() || std::find(s.sources.begin(), s.sources.end(), name) != s.sources.end())
        files.push_back(io::ViewFiles(s.albedo_dir, name).albedo_filtered());
  for (const auto& f : files) make_safe(f, "scene file");
  return files;
}

}  // namespace

Layout write_layout(const Settings& s, const std::string& out_dir) {
  make_safe(out_dir, "output folder");
  const fs::path parts = fs::path(out_dir) / "parts";
  create_folders(parts);
  Layout layout;
  auto part = [&](const fs::path& p, const std::string& content) {
    (write_if_changed(p, content) ? layout.parts_written : layout.parts_unchanged)++;
    return p.string();
  };
  std::ostringstream mk;
  mk << "# Written by umbra-dataset from " << s.path << ": every render of the dataset and what it depends on.\n";
  mk << "DATASET_SCENE := " << joined(scene_files(s)) << "\n";
  mk << "DATASET_SCENE_OPTIONS := --views " << s.views << " --mesh " << s.mesh << (s.frame.empty() ? "" : " --frame " + s.frame);
  for (const auto& name : s.sources) mk << " --only " << make_safe(name, "source view");
  mk << "\n";
  mk << "DATASET_FORMAT := " << s.format << "\nDATASET_TRUTH := " << make_safe(s.truth, "truth") << "\n";
  mk << "DATASET_RENDERS :=\n";
  // Each part once; the renders then name them.
  std::vector<std::string> view_parts, sun_parts, sensor_parts;
  for (const auto& view : s.new_views) {
    std::ostringstream line;
    io::write_views(line, {view});
    view_parts.push_back(part(parts / ("view-" + view.name + ".jsonl"), line.str()));
  }
  for (const auto& sun : s.suns) sun_parts.push_back(part(parts / ("sun-" + sun.name + ".json"), sun_part(sun)));
  for (const auto& sensor : s.sensors)
    sensor_parts.push_back(part(parts / ("sensor-" + sensor.name + ".json"),
                                nlohmann::json{{"arguments", sensor.render_arguments()}}.dump() + "\n"));
  std::ostringstream rules;
  for (std::size_t v = 0; v < s.new_views.size(); ++v)
    for (std::size_t u = 0; u < s.suns.size(); ++u)
      for (std::size_t k = 0; k < s.sensors.size(); ++k) {
        const std::string target = out_dir + "/renders/" + s.new_views[v].name + "/" + s.suns[u].name + "/" +
                                   s.sensors[k].name + "/render.json";
        mk << "DATASET_RENDERS += " << target << "\n";
        rules << target << ": " << view_parts[v] << " " << sun_parts[u] << " " << sensor_parts[k] << " $(DATASET_SCENE)\n";
        rules << target << ": ITEM_ARGUMENTS := --new " << view_parts[v] << " " << sun_arguments(s, s.suns[u]) << " "
              << joined(s.sensors[k].render_arguments()) << "\n";
        ++layout.renders;
      }
  const fs::path fragment = fs::path(out_dir) / "dataset.mk";
  AtomicFile file(fragment);  // always rewritten: make then knows it is newer than the settings
  {
    std::ofstream out(file.temp_path());
    out << mk.str() << rules.str();
    if (!out) throw Error(fragment.string() + ": cannot write");
  }
  file.commit();
  return layout;
}

}  // namespace umbra::dataset
