#include "register/mesh_bundle.hpp"

#include <ceres/ceres.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <sstream>
#include <thread>

#include "core/error.hpp"
#include "core/robust.hpp"
#include "core/statistics.hpp"

namespace umbra::registration {

namespace {

constexpr double kMinSigmaPx = 0.02;
constexpr double kMaxCondition = 1e8;

// Rotation exp(ω)·base: the solver moves ω, a small rotation vector, and a round folds it into base.
Eigen::Matrix3d rotation_of(const double* omega, const Eigen::Quaterniond& base) {
  const Eigen::Vector3d w(omega[0], omega[1], omega[2]);
  const double angle = w.norm();
  const Eigen::Matrix3d turn =
      angle > 0 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
  return turn * base.toRotationMatrix();
}

struct ImageState {
  std::uint32_t id;
  Eigen::Quaterniond base;
  double pose[6];  // ω, translation
  const camera::Camera* camera;
  double* intrinsics;
};

struct Observation {
  std::size_t image;  // index into the states
  double* point;
  Eigen::Vector2d keypoint;
};

std::optional<Eigen::Vector2d> project(const ImageState& s, const double* point) {
  const Eigen::Vector3d x = rotation_of(s.pose, s.base) * Eigen::Vector3d(point[0], point[1], point[2]) +
                            Eigen::Vector3d(s.pose[3], s.pose[4], s.pose[5]);
  return s.camera->project_with(s.intrinsics, x);
}

// Reprojection residual over pose, point and intrinsics, divided by the round's pixel scale. Numeric central
// differences: the camera models are written once, in double, and their projection is cheap.
struct Reprojection {
  const camera::Camera* camera;
  Eigen::Quaterniond base;
  Eigen::Vector2d keypoint;
  double inverse_sigma;

  bool operator()(double const* const* p, double* residual) const {
    const Eigen::Vector3d x = rotation_of(p[0], base) * Eigen::Vector3d(p[1][0], p[1][1], p[1][2]) +
                              Eigen::Vector3d(p[0][3], p[0][4], p[0][5]);
    const auto pixel = camera->project_with(p[2], x);
    if (!pixel) return false;
    residual[0] = (pixel->x() - keypoint.x()) * inverse_sigma;
    residual[1] = (pixel->y() - keypoint.y()) * inverse_sigma;
    return true;
  }
};

// Signed distance of a point to the tangent plane of its surface point, divided by the round's surface scale.
class SurfaceDistance final : public ceres::SizedCostFunction<1, 3> {
 public:
  SurfaceDistance(const Eigen::Vector3d& surface, const Eigen::Vector3d& normal, double inverse_sigma)
      : surface_(surface), normal_(normal * inverse_sigma) {}
  bool Evaluate(double const* const* p, double* residual, double** jacobians) const override {
    residual[0] = normal_.dot(Eigen::Vector3d(p[0][0], p[0][1], p[0][2]) - surface_);
    if (jacobians && jacobians[0])
      for (int i = 0; i < 3; ++i) jacobians[0][i] = normal_[i];
    return true;
  }

 private:
  Eigen::Vector3d surface_, normal_;
};

struct SurfaceMatch {
  bool hit = false;
  Eigen::Vector3d surface, normal;  // normal turned toward the camera
  double distance = 0;              // signed, > 0 in front of the surface
};

// Each point's surface: the first hit of the ray from its nearest observing camera through it.
std::vector<SurfaceMatch> match_surface(const raycast::Scene& scene, const std::vector<double*>& points,
                                        const std::vector<Eigen::Vector3d>& viewer) {
  std::vector<SurfaceMatch> out(points.size());
  tbb::parallel_for(std::size_t(0), points.size(), [&](std::size_t i) {
    const Eigen::Vector3d point(points[i][0], points[i][1], points[i][2]);
    Eigen::Vector3d direction = point - viewer[i];
    const double range = direction.norm();
    if (!(range > 0)) return;
    direction /= range;
    const auto hit = scene.intersect(viewer[i], direction);
    if (!hit) return;
    Eigen::Vector3d normal = hit->geometric_normal;
    if (normal.dot(direction) > 0) normal = -normal;
    const Eigen::Vector3d surface = viewer[i] + hit->distance * direction;
    out[i] = {true, surface, normal, normal.dot(point - surface)};
  });
  return out;
}

// How well the surface terms pin a similarity of the points: the condition of their 7x7 normal matrix
// (translation, rotation and scale about the centroid, in units of the points' spread).
double similarity_condition(const std::vector<SurfaceMatch>& matches, const std::vector<bool>& used) {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (std::size_t i = 0; i < matches.size(); ++i)
    if (used[i]) {
      centre += matches[i].surface;
      ++n;
    }
  centre /= double(n);
  double size = 0;
  for (std::size_t i = 0; i < matches.size(); ++i)
    if (used[i]) size += (matches[i].surface - centre).squaredNorm();
  size = std::sqrt(size / double(n));
  Eigen::Matrix<double, 7, 7> normal = Eigen::Matrix<double, 7, 7>::Zero();
  for (std::size_t i = 0; i < matches.size(); ++i) {
    if (!used[i]) continue;
    const Eigen::Vector3d x = (matches[i].surface - centre) / size;
    Eigen::Matrix<double, 7, 1> j;
    j << matches[i].normal, x.cross(matches[i].normal), matches[i].normal.dot(x);
    normal += j * j.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 7, 7>> eig(normal);
  const double smallest = eig.eigenvalues()(0), largest = eig.eigenvalues()(6);
  return smallest > 0 ? largest / smallest : std::numeric_limits<double>::infinity();
}

// Angle between the rays through the image centre and the pixel beside it.
double pixel_angle(const camera::Camera& camera) {
  const Eigen::Vector2d centre(0.5 * camera.width(), 0.5 * camera.height());
  const auto a = camera.ray(centre), b = camera.ray(centre + Eigen::Vector2d(1, 0));
  if (!a || !b) throw Error(std::string("mesh bundle: the ") + camera.info().name + " camera has no ray at its centre");
  return std::atan2(a->cross(*b).norm(), a->dot(*b));
}

std::vector<std::string> parameter_names(const camera::Camera& camera) {
  std::vector<std::string> names;
  std::stringstream list(camera.info().params_info);
  std::string name;
  while (std::getline(list, name, ',')) {
    name.erase(0, name.find_first_not_of(' '));
    names.push_back(name);
  }
  return names;
}

std::vector<int> refined_indices(const camera::Camera& camera, const std::vector<std::string>& wanted,
                                 const std::string& model_source) {
  const auto names = parameter_names(camera);
  std::vector<int> out;
  for (const auto& w : wanted) {
    if (w == "all") {
      out.clear();
      for (int i = 0; i < int(names.size()); ++i) out.push_back(i);
      return out;
    }
    const auto at = std::find(names.begin(), names.end(), w);
    if (at == names.end())
      throw Error(model_source + ": camera model " + camera.info().name + " has no parameter '" + w +
                  "' (its parameters: " + camera.info().params_info + ")");
    out.push_back(int(at - names.begin()));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// Standard errors of the refined intrinsics (0 for the fixed ones) from the final round's covariance; empty where
// the covariance cannot be computed (a rank-deficient problem).
std::vector<std::pair<std::string, std::vector<double>>> intrinsics_sigma(
    ceres::Problem& problem, std::map<std::uint32_t, std::vector<double>>& intrinsics,
    const std::map<std::uint32_t, std::vector<int>>& refined) {
  std::vector<std::pair<std::string, std::vector<double>>> out;
  std::vector<std::pair<const double*, const double*>> blocks;
  for (auto& [id, values] : intrinsics)
    if (!refined.at(id).empty() && problem.HasParameterBlock(values.data()))
      blocks.emplace_back(values.data(), values.data());
  if (blocks.empty()) return out;
  ceres::Covariance::Options options;
  options.algorithm_type = ceres::SPARSE_QR;
  options.num_threads = int(std::max(1u, std::thread::hardware_concurrency()));
  ceres::Covariance covariance(options);
  if (!covariance.Compute(blocks, &problem)) return out;
  for (auto& [id, values] : intrinsics) {
    if (refined.at(id).empty() || !problem.HasParameterBlock(values.data())) continue;
    const std::size_t n = values.size();
    std::vector<double> full(n * n, 0.0), sigma(n, 0.0);
    if (!covariance.GetCovarianceBlock(values.data(), values.data(), full.data())) continue;
    for (std::size_t k = 0; k < n; ++k) sigma[k] = std::sqrt(std::max(0.0, full[k * n + k]));
    out.emplace_back(std::to_string(id), sigma);
  }
  return out;
}

// The state of one adjustment: the model's parameters copied into solver blocks, and the rounds that move them.
// Each round re-associates every 3D point with the surface, rebuilds the problem with scales from the current
// residuals, solves it and folds the small rotations into the bases.
class MeshBundleAdjuster {
 public:
  MeshBundleAdjuster(const raycast::Scene& scene, io::ColmapModel& model, const MeshBundleOptions& options)
      : scene_(scene), model_(model), options_(options) {
    collect_intrinsics();
    collect_states();
    collect_observations();
    for (const auto& s : states_) angle_per_pixel_.push_back(pixel_angle(*s.camera));
  }

  MeshBundleReport run() {
    report_.reprojection_before_px = mean_errors(per_image_before_);
    for (int round = 0; round < options_.max_rounds; ++round)
      if (run_round(round)) break;
    const auto viewer = viewers();
    std::vector<bool> used;
    double sigma = 0;
    const auto kept = gated_surface(match_surface(scene_, points_, viewer), pixel_sizes(viewer), sigma, used);
    report_.surface_median_after = median(kept);
    report_.surface_points_after = kept.size();
    report_.reprojection_after_px = mean_errors(per_image_after_);
    write_back();
    return report_;
  }

 private:
  void collect_intrinsics() {
    for (const auto& [id, cam] : model_.cameras) {
      intrinsics_[id] = cam.camera.params();
      refined_[id] = refined_indices(cam.camera, options_.intrinsics, model_.source);
      report_.intrinsics_before.emplace_back(std::to_string(id), cam.camera.params());
    }
    if (model_.cameras.empty()) return;
    const auto names = parameter_names(model_.cameras.begin()->second.camera);
    for (int i : refined_.begin()->second) report_.refined.push_back(names[std::size_t(i)]);
  }

  void collect_states() {
    for (auto& [id, image] : model_.images) {
      const auto& cam = model_.cameras.at(image.camera_id);
      ImageState s{id, image.cam_from_world.rotation, {0, 0, 0, 0, 0, 0}, &cam.camera,
                   intrinsics_.at(image.camera_id).data()};
      for (int i = 0; i < 3; ++i) s.pose[3 + i] = image.cam_from_world.translation[i];
      state_of_[id] = states_.size();
      states_.push_back(s);
    }
  }

  void collect_observations() {
    for (const auto& [id, p] : model_.points3d) point_values_[id] = {p.xyz.x(), p.xyz.y(), p.xyz.z()};
    for (auto& [id, p] : model_.points3d) {
      double* value = point_values_.at(id).data();
      double best = std::numeric_limits<double>::infinity();
      std::size_t nearest = 0;
      for (const auto& t : p.track) {
        const std::size_t s = state_of_.at(t.image_id);
        const auto& image = model_.images.at(t.image_id);
        observations_.push_back({s, value, image.points2d.at(t.point2d_idx).xy});
        const double range = (camera_center(image.cam_from_world) - p.xyz).norm();
        if (range < best) {
          best = range;
          nearest = s;
        }
      }
      points_.push_back(value);
      nearest_image_.push_back(nearest);
    }
  }

  // Per point: the centre of its nearest observing camera, as the cameras stand now.
  std::vector<Eigen::Vector3d> viewers() const {
    std::vector<Eigen::Vector3d> out;
    for (std::size_t s : nearest_image_) {
      const Eigen::Matrix3d r = rotation_of(states_[s].pose, states_[s].base);
      out.push_back(
          -(r.transpose() * Eigen::Vector3d(states_[s].pose[3], states_[s].pose[4], states_[s].pose[5])));
    }
    return out;
  }

  std::vector<std::optional<Eigen::Vector2d>> projections() const {
    std::vector<std::optional<Eigen::Vector2d>> out(observations_.size());
    tbb::parallel_for(std::size_t(0), observations_.size(), [&](std::size_t i) {
      out[i] = project(states_[observations_[i].image], observations_[i].point);
    });
    return out;
  }

  double mean_errors(std::vector<double>& per_image) const {
    const auto projected = projections();
    std::vector<std::size_t> count(states_.size(), 0);
    per_image.assign(states_.size(), 0.0);
    double total = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < observations_.size(); ++i) {
      if (!projected[i]) continue;
      const double e = (*projected[i] - observations_[i].keypoint).norm();
      total += e;
      ++n;
      per_image[observations_[i].image] += e;
      ++count[observations_[i].image];
    }
    for (std::size_t s = 0; s < states_.size(); ++s)
      per_image[s] = count[s] ? per_image[s] / double(count[s]) : NAN;
    return n ? total / double(n) : NAN;
  }

  // Model units per pixel at each point: its range from its viewer times the viewer's angle per pixel (the
  // cameras' own, unrefined: a scale, not a measurement).
  std::vector<double> pixel_sizes(const std::vector<Eigen::Vector3d>& viewer) const {
    std::vector<double> out(points_.size());
    for (std::size_t i = 0; i < points_.size(); ++i)
      out[i] = (Eigen::Vector3d(points_[i][0], points_[i][1], points_[i][2]) - viewer[i]).norm() *
               angle_per_pixel_[nearest_image_[i]];
    return out;
  }

  // The points close enough to the surface to get a term; the gate is fixed in the first round (a point that
  // far from the surface belongs to another one). Returns their |distances|.
  std::vector<double> gated_surface(const std::vector<SurfaceMatch>& matches, const std::vector<double>& pixel_size,
                                    double& sigma_px, std::vector<bool>& used) {
    std::vector<double> distances_px;
    for (std::size_t i = 0; i < matches.size(); ++i)
      if (matches[i].hit) distances_px.push_back(matches[i].distance / pixel_size[i]);
    sigma_px = robust_sigma(distances_px);
    if (gate_px_ == 0) gate_px_ = options_.gate_sigmas * std::max(sigma_px, options_.surface_sigma_px);
    used.assign(matches.size(), false);
    std::vector<double> kept;
    for (std::size_t i = 0; i < matches.size(); ++i)
      if (matches[i].hit && std::abs(matches[i].distance / pixel_size[i]) <= gate_px_) {
        used[i] = true;
        kept.push_back(std::abs(matches[i].distance));
      }
    return kept;
  }

  void check_first_round(const std::vector<SurfaceMatch>& matches, const std::vector<bool>& used,
                         const std::vector<double>& kept) {
    report_.surface_median_before = median(kept);
    report_.surface_points_before = kept.size();
    if (kept.size() < options_.min_surface_points)
      throw Error("mesh bundle: " + std::to_string(kept.size()) + " of " + std::to_string(points_.size()) +
                  " points meet the mesh within " + std::to_string(options_.gate_sigmas) + " sigmas, at least " +
                  std::to_string(options_.min_surface_points) + " needed");
    report_.condition = similarity_condition(matches, used);
    if (!(report_.condition < kMaxCondition))
      throw Error("mesh bundle: the surface the points meet leaves a motion of the model free (condition " +
                  std::to_string(report_.condition) + "); it needs surfaces facing several directions");
  }

  void add_reprojection_terms(ceres::Problem& problem, const std::vector<std::optional<Eigen::Vector2d>>& before,
                              double sigma_px) {
    for (std::size_t i = 0; i < observations_.size(); ++i) {
      if (!before[i]) continue;  // a point the camera cannot image now would only make the solver fail
      ImageState& s = states_[observations_[i].image];
      auto* cost = new ceres::DynamicNumericDiffCostFunction<Reprojection, ceres::CENTRAL>(
          new Reprojection{s.camera, s.base, observations_[i].keypoint, 1 / sigma_px});
      cost->AddParameterBlock(6);
      cost->AddParameterBlock(3);
      cost->AddParameterBlock(int(s.camera->params().size()));
      cost->SetNumResiduals(2);
      problem.AddResidualBlock(cost, new ceres::CauchyLoss(kCauchyScale),
                               {s.pose, observations_[i].point, s.intrinsics});
    }
  }

  void add_surface_terms(ceres::Problem& problem, const std::vector<SurfaceMatch>& matches,
                         const std::vector<bool>& used, const std::vector<double>& pixel_size) {
    for (std::size_t i = 0; i < points_.size(); ++i)
      if (used[i])
        problem.AddResidualBlock(new SurfaceDistance(matches[i].surface, matches[i].normal,
                                                     1 / (options_.surface_sigma_px * pixel_size[i])),
                                 new ceres::CauchyLoss(kCauchyScale), points_[i]);
  }

  void hold_fixed_intrinsics(ceres::Problem& problem) {
    for (auto& [id, values] : intrinsics_) {
      if (!problem.HasParameterBlock(values.data())) continue;
      const auto& free = refined_.at(id);
      if (free.empty()) {
        problem.SetParameterBlockConstant(values.data());
      } else if (free.size() < values.size()) {
        std::vector<int> fixed;
        for (int k = 0; k < int(values.size()); ++k)
          if (!std::binary_search(free.begin(), free.end(), k)) fixed.push_back(k);
        problem.SetManifold(values.data(), new ceres::SubsetManifold(int(values.size()), fixed));
      }
    }
  }

  void solve(ceres::Problem& problem, int round, MeshBundleRound& r) const {
    ceres::Solver::Options solver;
    solver.linear_solver_type = ceres::DENSE_SCHUR;
    solver.max_num_iterations = options_.max_solver_iterations;
    solver.num_threads = int(std::max(1u, std::thread::hardware_concurrency()));
    solver.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(solver, &problem, &summary);
    r.solver_iterations = int(summary.iterations.size());
    r.solver_termination = ceres::TerminationTypeToString(summary.termination_type);
    if (summary.termination_type == ceres::FAILURE || summary.termination_type == ceres::USER_FAILURE)
      throw Error("mesh bundle: the solver failed in round " + std::to_string(round + 1) + ": " + summary.message);
  }

  // One association + solve; true when the run is over (converged, or the last round).
  bool run_round(int round) {
    MeshBundleRound r;
    const auto viewer = viewers();
    const auto matches = match_surface(scene_, points_, viewer);
    const auto pixel_size = pixel_sizes(viewer);
    std::vector<bool> used;
    const auto kept = gated_surface(matches, pixel_size, r.distance_sigma_px, used);
    r.surface_points = kept.size();
    if (round == 0) check_first_round(matches, used, kept);

    const auto before = projections();
    std::vector<double> components;
    for (std::size_t i = 0; i < observations_.size(); ++i)
      if (before[i])
        for (int k = 0; k < 2; ++k) components.push_back((*before[i] - observations_[i].keypoint)[k]);
    r.sigma_px = std::max(kMinSigmaPx, robust_sigma(components));

    ceres::Problem problem;
    add_reprojection_terms(problem, before, r.sigma_px);
    add_surface_terms(problem, matches, used, pixel_size);
    hold_fixed_intrinsics(problem);
    solve(problem, round, r);

    for (auto& s : states_) {  // fold the small rotations into the bases
      s.base = Eigen::Quaterniond(rotation_of(s.pose, s.base)).normalized();
      s.pose[0] = s.pose[1] = s.pose[2] = 0;
    }
    const auto after = projections();
    std::vector<double> change;
    for (std::size_t i = 0; i < observations_.size(); ++i)
      if (before[i] && after[i]) change.push_back((*after[i] - *before[i]).norm());
    r.change_p95_px = quantile(change, 0.95);
    report_.rounds.push_back(r);
    report_.converged = r.change_p95_px < options_.round_tolerance_px;
    if (!report_.converged && round + 1 < options_.max_rounds) return false;
    report_.intrinsics_sigma = intrinsics_sigma(problem, intrinsics_, refined_);
    return true;
  }

  // Write back; the Camera constructor validates the refined parameters.
  void write_back() {
    for (auto& [id, cam] : model_.cameras) {
      cam.camera = camera::Camera(cam.camera.model(), cam.camera.width(), cam.camera.height(), intrinsics_.at(id));
      report_.intrinsics_after.emplace_back(std::to_string(id), cam.camera.params());
    }
    for (std::size_t k = 0; k < states_.size(); ++k) {
      auto& image = model_.images.at(states_[k].id);
      const Rigid3 old = image.cam_from_world;
      image.cam_from_world.rotation = states_[k].base;
      image.cam_from_world.translation = Eigen::Vector3d(states_[k].pose[3], states_[k].pose[4], states_[k].pose[5]);
      MeshBundleImage summary{image.name, per_image_before_[k], per_image_after_[k], 0, 0};
      summary.rotation_change_deg = old.rotation.angularDistance(image.cam_from_world.rotation) * 180 / M_PI;
      summary.centre_change = (camera_center(old) - camera_center(image.cam_from_world)).norm();
      report_.images.push_back(summary);
    }
    for (auto& [id, p] : model_.points3d) {
      const auto& v = point_values_.at(id);
      p.xyz = Eigen::Vector3d(v[0], v[1], v[2]);
      p.error = mean_track_error(p);
    }
  }

  double mean_track_error(const io::ColmapPoint3D& p) const {
    double total = 0;
    std::size_t n = 0;
    for (const auto& t : p.track) {
      const auto& image = model_.images.at(t.image_id);
      const auto pixel = model_.cameras.at(image.camera_id).camera.project(image.cam_from_world * p.xyz);
      if (!pixel) continue;
      total += (*pixel - image.points2d.at(t.point2d_idx).xy).norm();
      ++n;
    }
    return n ? total / double(n) : -1;
  }

  const raycast::Scene& scene_;
  io::ColmapModel& model_;
  const MeshBundleOptions& options_;
  MeshBundleReport report_;
  std::map<std::uint32_t, std::vector<double>> intrinsics_;
  std::map<std::uint32_t, std::vector<int>> refined_;
  std::vector<ImageState> states_;
  std::map<std::uint32_t, std::size_t> state_of_;
  std::map<std::uint64_t, std::array<double, 3>> point_values_;
  std::vector<Observation> observations_;
  std::vector<double*> points_;
  std::vector<std::size_t> nearest_image_;  // per point: the observing image nearest to it
  std::vector<double> angle_per_pixel_;
  double gate_px_ = 0;
  std::vector<double> per_image_before_, per_image_after_;
};

}  // namespace

MeshBundleReport adjust_to_mesh(const raycast::Scene& scene, io::ColmapModel& model,
                                const MeshBundleOptions& options) {
  return MeshBundleAdjuster(scene, model, options).run();
}

}  // namespace umbra::registration
