// shadow-threshold: the shadow detector umbra ships to be scored: a pixel is in shadow when it is darker than a
// threshold, Otsu's by default (the one that best splits the image's histogram in two). It knows nothing of
// umbra: one image in, one mask out (PNG, 255 = shadow), as any detector under test would be run.
#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "read_grey.hpp"

namespace {

// 8-bit grey, zero kept for "no data"; `valid`: where the image has data.
cv::Mat grey8(const std::string& path, cv::Mat* valid) {
  cv::Mat image = read_grey(path), f;
  image.convertTo(f, CV_32F);
  cv::patchNaNs(f, 0);
  *valid = f > 0;
  if (cv::countNonZero(*valid) == 0) throw std::runtime_error(path + ": the image holds no data");
  stretch_jointly({&image}, 2, 1);
  return image;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("A shadow detector by grey-level threshold (Otsu's unless --threshold is given, computed over the pixels\n"
               "with data): writes a mask, 255 where the image is darker than the threshold. The shadow detector under\n"
               "test of umbra's evaluation loop (umbra-eval-shadow scores it).", "shadow-threshold");
  app.get_formatter()->column_width(34);
  app.footer("Examples (from the project root after `make demo`):\n"
             "  shadow-threshold demo-out/relit/relit.png -o demo-out/relit/relit-shadow-detected.png");
  std::string input, output;
  int threshold = -1;
  app.add_option("image", input, "the image (zero: no data)")->required();
  app.add_option("-o,--output", output, "the mask (PNG)")->required();
  app.add_option("--threshold", threshold, "grey level of the 8-bit image below which a pixel is shadow")->check(CLI::Range(0, 255));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    cv::Mat valid;
    const cv::Mat grey = grey8(input, &valid);
    std::vector<unsigned char> with_data;
    for (int y = 0; y < grey.rows; ++y)
      for (int x = 0; x < grey.cols; ++x)
        if (valid.at<unsigned char>(y, x)) with_data.push_back(grey.at<unsigned char>(y, x));
    if (with_data.empty()) throw std::runtime_error(input + ": the image holds no data");
    double level = threshold;
    if (threshold < 0) {
      cv::Mat row(1, int(with_data.size()), CV_8U, with_data.data()), ignored;
      level = cv::threshold(row, ignored, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
    }
    cv::Mat mask = (grey <= level) & valid;
    const std::string temporary = output + ".partial.png";
    if (!cv::imwrite(temporary, mask) || std::rename(temporary.c_str(), output.c_str()) != 0) {
      std::remove(temporary.c_str());
      throw std::runtime_error(output + ": cannot write the mask");
    }
    std::cout << "{\"threshold\":" << level << ",\"shadow_pixels\":" << cv::countNonZero(mask) << "}" << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "shadow-threshold: error: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
