// sgbm-disparity: the stereo algorithm umbra ships to be scored (OpenCV's semi-global block matching,
// Hirschmüller 2008) on a rectified pair. It stands for any algorithm under test: it knows nothing of umbra,
// reads two images and writes one float disparity map, so the evaluation loop sees it exactly as it would
// see a user's command.
//
// Disparity convention (OpenCV's): pixel (x, y) of LEFT matches (x - d, y) of RIGHT; with --axis y the pair is
// rectified along columns (an along-track pushbroom pair) and (x, y) matches (x, y - d). Unmatched: NaN.
#include <CLI/CLI.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <stdexcept>
#include <string>

#include "read_grey.hpp"

namespace {

struct Options {
  std::string left, right, output;
  int min_disparity = 0, max_disparity = 64, block = 5, uniqueness = 10, speckle_window = 100;
  std::string axis = "x", mode = "sgbm";
};

cv::Mat match(const cv::Mat& left, const cv::Mat& right, const Options& o) {
  // The search width must be a positive multiple of 16 that covers [min, max].
  const int span = o.max_disparity - o.min_disparity + 1;
  const int num_disparities = ((span + 15) / 16) * 16;
  const int channels = 1;
  const int mode = o.mode == "hh" ? cv::StereoSGBM::MODE_HH
                 : o.mode == "3way" ? cv::StereoSGBM::MODE_SGBM_3WAY : cv::StereoSGBM::MODE_SGBM;
  auto sgbm = cv::StereoSGBM::create(o.min_disparity, num_disparities, o.block, 8 * channels * o.block * o.block,
                                     32 * channels * o.block * o.block, 1, 0, o.uniqueness, o.speckle_window, 2, mode);
  cv::Mat fixed;  // disparity x 16
  sgbm->compute(left, right, fixed);
  cv::Mat disparity(fixed.size(), CV_32F);
  for (int y = 0; y < fixed.rows; ++y)
    for (int x = 0; x < fixed.cols; ++x) {
      const short d = fixed.at<short>(y, x);
      disparity.at<float>(y, x) = d < o.min_disparity * 16 ? NAN : d / 16.0f;
    }
  return disparity;
}

void write_atomically(const std::string& path, const cv::Mat& image) {
  const auto dot = path.rfind('.');
  const std::string temporary = path.substr(0, dot) + ".partial" + (dot == std::string::npos ? ".tif" : path.substr(dot));
  bool written = false;
  try {
    written = cv::imwrite(temporary, image);
  } catch (const cv::Exception& e) {
    std::remove(temporary.c_str());
    throw std::runtime_error(path + ": " + e.what());
  }
  if (!written || std::rename(temporary.c_str(), path.c_str()) != 0) {
    std::remove(temporary.c_str());
    throw std::runtime_error(path + ": cannot write the disparity map (a float TIFF: name it .tif)");
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("Disparity of a rectified stereo pair by OpenCV's semi-global block matching: a float32 TIFF, NaN where\n"
               "unmatched (left-right check, uniqueness, speckle filter). The algorithm under test of umbra's evaluation loop.", "sgbm-disparity");
  app.get_formatter()->column_width(34);
  app.footer("Examples (from the project root after `make demo`):\n"
             "  sgbm-disparity demo-out/pair-left.png demo-out/pair-right.png -o demo-out/pair-sgbm.tif \\\n"
             "      --min-disparity 160 --max-disparity 210\n"
             "  sgbm-disparity demo-out/giza-pair-left.tif demo-out/giza-pair-right.tif -o demo-out/giza-pair-sgbm.tif \\\n"
             "      --min-disparity -8 --max-disparity 56");
  Options o;
  app.add_option("left", o.left, "left (reference) image")->required();
  app.add_option("right", o.right, "right image")->required();
  app.add_option("-o,--output", o.output, "disparity map (.tif)")->required();
  app.add_option("--min-disparity", o.min_disparity, "smallest disparity searched (px)")->capture_default_str();
  app.add_option("--max-disparity", o.max_disparity, "largest disparity searched (px)")->capture_default_str();
  app.add_option("--block", o.block, "matching block size (odd)")->check(CLI::Range(1, 31))->capture_default_str();
  app.add_option("--uniqueness", o.uniqueness, "uniqueness margin (%)")->check(CLI::Range(0, 100))->capture_default_str();
  app.add_option("--speckle-window", o.speckle_window, "largest speckle removed (px; 0: none)")
      ->check(CLI::Range(0, 100000))->capture_default_str();
  app.add_option("--axis", o.axis, "x: rows are epipolar lines; y: columns are")
      ->check(CLI::IsMember({"x", "y"}))->capture_default_str();
  app.add_option("--mode", o.mode, "sgbm (5 paths), hh (8 paths) or 3way")
      ->check(CLI::IsMember({"sgbm", "hh", "3way"}))->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (o.block % 2 == 0) throw std::runtime_error("--block must be odd");
    if (o.max_disparity < o.min_disparity) throw std::runtime_error("--max-disparity is below --min-disparity");
    cv::Mat left = read_grey(o.left), right = read_grey(o.right);
    if (left.size() != right.size())
      throw std::runtime_error(o.right + ": " + std::to_string(right.cols) + " x " + std::to_string(right.rows) +
                               ", the left image is " + std::to_string(left.cols) + " x " + std::to_string(left.rows));
    stretch_jointly({&left, &right}, 4, 0);  // SGBM matches 8-bit images; one map, so costs compare like with like
    if (o.axis == "y") {
      left = left.t();
      right = right.t();
    }
    cv::Mat disparity = match(left, right, o);
    if (o.axis == "y") disparity = disparity.t();
    write_atomically(o.output, disparity);
    const int matched = cv::countNonZero(disparity == disparity);  // NaN != NaN
    std::cout << "{\"matched\":" << matched << ",\"pixels\":" << disparity.total() << "}" << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "sgbm-disparity: error: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
