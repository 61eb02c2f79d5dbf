// umbra-dataset: a dataset's settings file laid out for make (dataset/settings.hpp); pipelines/dataset.mk runs it.
#include "common/tool_app.hpp"
#include "dataset/settings.hpp"

using namespace umbra;

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-dataset",
                   "Reads a dataset's settings file (the scene, a views file of N new views, M suns, K sensor settings) and\n"
                   "lays it out for pipelines/dataset.mk: each view, sun and sensor setting in its own file under\n"
                   "OUT/parts (rewritten only when it changes, so a changed sun re-renders only what it lights) and\n"
                   "OUT/dataset.mk naming every render and its inputs. Errors name the file and the field. Report on stdout.");
  app.example("umbra-dataset --settings samples/datasets/sample.json --out-dir demo-out/dataset");
  std::string settings_path, out_dir;
  app.add_option("--settings", settings_path, "the settings file (JSON; docs/datasets.md)")->required();
  app.add_option("--out-dir", out_dir, "the dataset's folder")->required();
  app.output_folders({"--out-dir"});
  return app.run(argc, argv, [&] {
    const auto settings = dataset::read_settings(settings_path);
    const auto layout = dataset::write_layout(settings, out_dir);
    cli::print_line({{"views", settings.new_views.size()}, {"suns", settings.suns.size()}, {"sensors", settings.sensors.size()},
                     {"renders", layout.renders}, {"parts_written", layout.parts_written},
                     {"parts_unchanged", layout.parts_unchanged}});
  });
}
