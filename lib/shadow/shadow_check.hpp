#pragma once
// The real check of a shadow buffer: the predicted cast shadow on one object (the ground) against the dark
// region of the real image, thresholded where its histogram splits best (Otsu), inside a window around the
// prediction (the rest of the image holds shadows of things the model does not have).
#include "core/image.hpp"
#include "mesh/mesh.hpp"
#include "raycast/item_buffer.hpp"
#include "shadow/shadow_buffer.hpp"

namespace umbra::shadow {

struct ShadowAgreement {
  double threshold = 0;          // image value below which a pixel is dark (Otsu over the window)
  std::size_t predicted = 0, dark = 0, both = 0;  // pixels in the window, on the object
  double iou = 0;                // both / (predicted + dark - both)
  int window[4] = {0, 0, 0, 0};  // x0, y0, x1, y1 (exclusive)
};

// object: the object id whose shadowed pixels are compared (0: the ground); faces come from the shadow
// buffer's own item buffer. margin: how far the window extends around the predicted shadow, relative to its size.
ShadowAgreement compare_cast_shadow(const Image<float>& image, const mesh::TriangleMesh& mesh,
                                    const ShadowBuffer& shadow, std::uint32_t object, double margin = 0.15);

// Otsu's threshold of the finite values (256 bins between their minimum and maximum).
double otsu_threshold(const std::vector<float>& values);

}  // namespace umbra::shadow
