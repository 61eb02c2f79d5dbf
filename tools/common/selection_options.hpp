#pragma once
// umbra-render's texture-selection options (synth/selection.hpp), declared once.
#include "common/command.hpp"
#include <string>

#include "synth/selection.hpp"

namespace umbra::cli {

// `visibility` receives "face" or "depth", `texture_filter` "footprint" or "point".
void add_selection_options(Command& app, synth::SelectionOptions& selection, std::string& visibility,
                           std::string& texture_filter);

// After parsing: --blend's default, 2 when the render relights pseudo-albedo sources, else 1 (measured on the
// light reference's family: docs/light.md).
void resolve_blend(synth::SelectionOptions& selection, bool relight);

}  // namespace umbra::cli
