#include "common/selection_options.hpp"

namespace umbra::cli {

void add_selection_options(Command& app, synth::SelectionOptions& sel, std::string& visibility,
                           std::string& texture_filter) {
  app.add_flag("--no-priority{false}", sel.priority, "selection: ignore the view direction");
  app.add_option("--priority-weight", sel.priority_weight, "selection: weight of the view direction");
  app.add_flag("--no-orientation{false}", sel.orientation, "selection: ignore how frontal the source sees the surface");
  app.add_option("--orientation-weight", sel.orientation_weight, "selection: weight of the orientation");
  app.add_flag("--no-neighbourhood{false}", sel.neighbourhood, "selection: no neighbourhood test");
  app.add_flag("--no-defaults{false}", sel.defaults, "selection: unseen points stay empty instead of their face's mean");
  // 0 until resolved by resolve_blend(): the default depends on whether the sources are pseudo-albedo.
  sel.blend = 0;
  app.add_option("--blend", sel.blend,
                 "1: best source; n: blend the n best (unstructured lumigraph). Default: 2 when relighting (pseudo-albedo\n"
                 "sources agree in light, and two pixel grids average out on fine texture), else 1 (photos differ in\n"
                 "light and exposure)")
      ->check(Range(1, 8))
      ->default_text("2 relit, else 1");
  app.add_option("--resolution-weight", sel.resolution_weight, "blend: weight of the resolution penalty");
  app.add_option("--texture-filter", texture_filter,
                 "how a source is read: footprint (averaged over the new pixel's footprint in it, more taps along the axis "
                 "it sees finer) or point (at the point, the paper's)")
      ->check(IsMember({"footprint", "point"}));
  app.add_option("--visibility", visibility, "face (the paper's test) or depth (same face or same depth)")
      ->check(IsMember({"face", "depth"}));
  app.add_option("--depth-tolerance", sel.depth_tolerance, "depth visibility: relative tolerance");
}

void resolve_blend(synth::SelectionOptions& selection, bool relight) {
  if (selection.blend == 0) selection.blend = relight ? 2 : 1;
}

}  // namespace umbra::cli
