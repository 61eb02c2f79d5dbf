#include "common/edge_options.hpp"

#include <map>

#include "core/error.hpp"

namespace umbra::cli {

void EdgeOptions::add(Command& app) {
  app.add_option("--edges", edges,
                 "the model's edges: shading (where its predicted shading under the sun changes, cast shadows\n"
                 "included, and its outlines), geometric (outlines and creases), or auto (shading for views whose\n"
                 "sun is known: --sun, or the view's utc_time in a georeferenced --frame)")
      ->check(IsMember({"auto", "geometric", "shading"}));
  app.add_option("--sun", sun, "direction toward the sun in the scene's frame (x y z), for every view")->expected(3);
}

registration::EdgeModel EdgeOptions::model() const {
  static const std::map<std::string, registration::EdgeModel> models{{"auto", registration::EdgeModel::Auto},
                                                                     {"geometric", registration::EdgeModel::Geometric},
                                                                     {"shading", registration::EdgeModel::Shading}};
  return models.at(edges);
}

std::optional<Eigen::Vector3d> EdgeOptions::toward_sun() const {
  if (sun.empty()) return std::nullopt;
  const Eigen::Vector3d s(sun[0], sun[1], sun[2]);
  if (!s.allFinite() || s.norm() < 1e-12) throw UsageError("--sun: expected a non-zero direction x y z");
  return s.normalized();
}

}  // namespace umbra::cli
