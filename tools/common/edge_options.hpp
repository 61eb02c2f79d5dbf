#pragma once
// What the model's edges are taken to be when a tool registers it with images (umbra-register, umbra-itembuf
// --register): --edges auto|geometric|shading and --sun, one meaning in both.
#include "common/command.hpp"
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "register/multi_view.hpp"

namespace umbra::cli {

struct EdgeOptions {
  std::string edges = "auto";
  std::vector<double> sun;

  void add(Command& app);
  registration::EdgeModel model() const;
  // --sun, normalised; throws UsageError for a zero or non-finite direction.
  std::optional<Eigen::Vector3d> toward_sun() const;
};

}  // namespace umbra::cli
