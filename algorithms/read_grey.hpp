#pragma once
// The grey image of a file, at its own depth (8-bit, 16-bit or float): OpenCV's own grey conversion of float
// colour TIFFs fails, so colour is converted here.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <stdexcept>
#include <string>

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
