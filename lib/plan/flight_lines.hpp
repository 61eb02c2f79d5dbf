#pragma once
// An aerial survey block: a frame camera looking straight down from parallel flight lines over a rectangle of
// ground, exposures spaced for the forward overlap along each line and lines spaced for the side overlap, flown
// back and forth (the camera turned with the aircraft). The scene's up must be +z (ENU, or a local frame with z
// up): the block's rectangle is in x, y.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "camera/camera.hpp"
#include "io/views.hpp"

namespace umbra::plan {

struct SurveyBlock {
  Eigen::Vector2d min{0, 0}, max{0, 0};  // the ground rectangle to cover (x, y)
  double ground_z = 0;                   // the ground's height: overlaps hold there
  double height = 100;                   // flying height above the ground
  double forward_overlap = 0.6, side_overlap = 0.3;  // shares of an image's footprint, in [0, 0.95]
  double heading_deg = 0;                // of the first line, clockwise from +y (north)
};

struct Survey {
  std::vector<io::View> views;  // NAME-L01-0001 ...: line, then exposure along it
  int lines = 0, exposures_per_line = 0;
  double footprint_across = 0, footprint_along = 0;  // on the ground (scene units)
  double base = 0, line_spacing = 0;                 // between exposures, between lines
};

// Throws umbra::Error for an empty rectangle, a height or overlap out of range, or more than 100 000 exposures.
Survey survey_block(const std::string& name, const camera::Camera& camera, const SurveyBlock& block);

}  // namespace umbra::plan
