#pragma once
// A dataset's settings file (pipelines/dataset.mk): N new views x M suns x K sensor settings over one scene, read
// with every error located (file, field, what was expected), then laid out for make: each view, sun and sensor
// setting in its own small file, rewritten only when it changes, so that a changed sun re-renders only the
// images under that sun; and a makefile fragment naming every render and what it depends on.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/views.hpp"

namespace umbra::dataset {

struct Sun {
  std::string name;
  std::vector<double> toward_sun;  // empty: the sources' own light (no relighting)
};

struct SensorSetting {
  std::string name;
  double noise_sigma = 0, noise_gain = 0;
  long long noise_seed = 1;
  int supersampling = 1;
  bool adaptive = false;
  std::vector<std::string> render_arguments() const;  // umbra-render's options for it
};

struct Settings {
  std::string path;  // of the settings file, for messages
  std::string views, mesh, frame, albedo_dir, light;  // the scene (paths as given)
  std::vector<std::string> real_views;                // the names in `views`
  std::vector<std::string> sources;                   // the real views used (--only); empty: all
  std::string new_views_path;
  std::vector<io::View> new_views;
  std::vector<Sun> suns;
  std::vector<SensorSetting> sensors;
  std::string truth = "depth,mask", format = "png";
};

// Throws umbra::Error naming the settings file and the field.
Settings read_settings(const std::string& path);

struct Layout {
  std::size_t renders = 0, parts_written = 0, parts_unchanged = 0;
};

// Writes OUT/parts/{view,sun,sensor}-NAME.* (only those whose content changed) and OUT/dataset.mk, the fragment
// pipelines/dataset.mk includes.
Layout write_layout(const Settings& settings, const std::string& out_dir);

}  // namespace umbra::dataset
