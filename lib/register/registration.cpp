#include "register/registration.hpp"

#include "core/ncc_shift.hpp"

#include <array>
#include <cmath>

#include "core/error.hpp"

namespace umbra::registration {


RegistrationResult register_edges(const Image<float>& photo, const Image<float>& model,
                                  const Image<float>& mask, int radius) {
  if (photo.width != model.width || photo.height != model.height || mask.width != model.width ||
      mask.height != model.height)
    throw Error("registration: the photo (" + std::to_string(photo.width) + "x" + std::to_string(photo.height) +
                ") and the camera (" + std::to_string(model.width) + "x" + std::to_string(model.height) +
                ") differ in size");
  const NccShift search = ncc_shift_search(model, photo, mask, radius, ShiftWindow::Interior);
  RegistrationResult result;
  result.search_radius = radius;
  result.score_at_zero = std::max(search.score_at_zero, 0.0);
  result.best_score = std::max(search.best_score, 0.0);
  result.best_dx = search.best_dx;
  result.best_dy = search.best_dy;
  return result;
}

Image<std::uint8_t> overlay(const Image<std::uint8_t>& photo, const Image<float>& boundaries) {
  if (photo.width != boundaries.width || photo.height != boundaries.height)
    throw Error("overlay: the photo and the item buffer differ in size");
  Image<std::uint8_t> out(photo.width, photo.height, 3);
  for (int y = 0; y < photo.height; ++y)
    for (int x = 0; x < photo.width; ++x) {
      for (int c = 0; c < 3; ++c) out.at(x, y, c) = photo.at(x, y, photo.channels >= 3 ? c : 0);
      if (boundaries.at(x, y) > 0) {
        out.at(x, y, 0) = 255;
        out.at(x, y, 1) = 230;
        out.at(x, y, 2) = 0;
      }
    }
  return out;
}

}  // namespace umbra::registration
