#pragma once
// What both algorithms under test do to their input: the grey image of a file at its own depth (OpenCV's own grey
// conversion of float colour TIFFs fails, so colour is converted here), then 8-bit on one stretch.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

inline cv::Mat read_grey(const std::string& path) {
  cv::Mat image = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (image.empty()) throw std::runtime_error(path + ": cannot read the image (missing, or not an image OpenCV reads)");
  if (image.channels() == 1) return image;
  if (image.channels() != 3 && image.channels() != 4)
    throw std::runtime_error(path + ": " + std::to_string(image.channels()) + " channels; expected grey or colour");
  cv::Mat grey;
  cv::cvtColor(image, grey, image.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
  return grey;
}

// 16-bit and float images (satellite DNs, linear renders) to 8-bit, all by the same map: between the 0.1 % and
// 99.9 % points of their positive values (every `step`-th pixel; zero and below, and NaN, are "no data"), the low
// point at level `first_level` (1 keeps 0 for no data). 8-bit images are left as they are.
inline void stretch_jointly(const std::vector<cv::Mat*>& images, int step, int first_level) {
  if (std::all_of(images.begin(), images.end(), [](const cv::Mat* m) { return m->depth() == CV_8U; })) return;
  std::vector<cv::Mat> floats(images.size());
  std::vector<float> values;
  for (std::size_t k = 0; k < images.size(); ++k) {
    images[k]->convertTo(floats[k], CV_32F);
    cv::patchNaNs(floats[k], 0);
    for (int y = 0; y < floats[k].rows; y += step)
      for (int x = 0; x < floats[k].cols; x += step)
        if (const float v = floats[k].at<float>(y, x); v > 0) values.push_back(v);
  }
  if (values.empty()) throw std::runtime_error("the images hold no data (nothing above zero)");
  std::sort(values.begin(), values.end());
  const float low = values[values.size() / 1000], high = values[values.size() - 1 - values.size() / 1000];
  const double scale = high > low ? (255.0 - first_level) / (high - low) : 1.0;
  for (std::size_t k = 0; k < images.size(); ++k) floats[k].convertTo(*images[k], CV_8U, scale, first_level - low * scale);  // saturating
}
