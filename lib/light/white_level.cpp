#include "light/white_level.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include "core/error.hpp"
#include "core/golden_section.hpp"
#include "core/robust.hpp"
#include "core/statistics.hpp"

namespace umbra::light {

PairBounce bounce_at_white(const SamplePair& p, std::size_t c, double reference, double white) {
  PairBounce b;
  if (p.shade_sky_orders.empty()) {  // no orders: the bounce as it was made, at the reference level
    if (!(white == reference)) throw Error("white level: a pair without bounce orders scaled to another white level");
    return PairBounce::of(p, c);
  }
  const double q = reference / white;
  double power = 1;
  for (std::size_t k = 0; k < p.shade_sky_orders.size(); ++k) {
    power *= q;  // the light bounced k + 1 times is of degree k + 1 in the reflectance
    b.sun_from_sky += power * p.sun_sky_orders[k][c];
    b.sun_from_sun += power * p.sun_sun_orders[k][c];
    b.shade_from_sky += power * p.shade_sky_orders[k][c];
    b.shade_from_sun += power * p.shade_sun_orders[k][c];
  }
  return b;
}

namespace {

// Which of the profile's ground pairs and wall pairs count (the bootstrap resamples them).
struct Sample {
  std::vector<std::size_t> ground, walls;
};

// The profile's pieces for one channel: the ground pairs with bounce orders and their observed log ratio, the
// wall pairs.
struct Profile {
  const std::vector<SamplePair>* pairs;
  const std::vector<WallPair>* walls;
  std::vector<std::size_t> used;  // indices into pairs
  std::vector<double> log_ratio;  // per used pair
  std::size_t c;
  double cos_theta1, reference;
  bool joint_ambient;

  struct Scales {
    double ground = 1, wall = 1;
  };

  // The ambient term at W as the light fit takes it (the densest half's median of the ground pairs' own a), and
  // each pair's log-ratio residual against the model with that a: the ground pairs' in `ground`, the walls' in
  // `wall`. With `joint` (the kinds' scales) and wall pairs, a is then the one that minimises both kinds' cost
  // near it: the walls hold a where the ground pairs' densest half leans (2-3% under a 30-degree sun).
  double residuals(double white, const Sample& sample, std::vector<double>& ground, std::vector<double>& wall,
                   const Scales* joint = nullptr) const {
    std::vector<double> as;
    as.reserve(sample.ground.size());
    std::vector<PairBounce> bounces(sample.ground.size());
    for (std::size_t i = 0; i < sample.ground.size(); ++i) {
      const auto& p = (*pairs)[used[sample.ground[i]]];
      bounces[i] = bounce_at_white(p, c, reference, white);
      const double a = pair_ambient(p, c, cos_theta1, bounces[i]);
      if (std::isfinite(a)) as.push_back(a);
    }
    double a = as.empty() ? 0.5 : std::clamp(shortest_half_median(as), 0.0, 0.999);
    if (joint && !sample.walls.empty() && a > 0) {
      const auto cost_of = [&](double trial) {
        at_ambient(trial, white, sample, bounces, ground, wall);
        return total_cost(ground, wall, *joint);
      };
      const double low = 0.85 * a, high = std::min(1.15 * a, 0.999);
      const double joint_a = golden_section_minimum(cost_of, low, high, 1e-3 * a, 40).x;
      // At the window's end the kinds do not agree on one a near the ground's: the ground's stands.
      if (joint_a > low + 0.02 * (high - low) && joint_a < high - 0.02 * (high - low)) a = joint_a;
    }
    at_ambient(a, white, sample, bounces, ground, wall);
    return a;
  }

  void at_ambient(double a, double white, const Sample& sample, const std::vector<PairBounce>& bounces,
                  std::vector<double>& ground, std::vector<double>& wall) const {
    const double b = (1 - a) / cos_theta1;
    ground.resize(sample.ground.size());
    for (std::size_t i = 0; i < sample.ground.size(); ++i) {
      const auto& p = (*pairs)[used[sample.ground[i]]];
      const auto& bounce = bounces[i];
      const double cos_l = std::isfinite(p.sun_cos) ? p.sun_cos : cos_theta1;
      const double shade = a * p.shade_visibility + a * bounce.shade_from_sky + b * bounce.shade_from_sun;
      const double sun = a * p.sun_visibility + b * cos_l + a * bounce.sun_from_sky + b * bounce.sun_from_sun;
      ground[i] = shade > 0 && sun > 0 ? log_ratio[sample.ground[i]] - std::log(shade / sun) : 1.0;
    }
    wall.resize(sample.walls.size());
    for (std::size_t i = 0; i < sample.walls.size(); ++i) wall[i] = wall_log_ratio((*walls)[sample.walls[i]], c, a, b, reference / white);
  }

  // Each kind's mean Cauchy loss: a kind counts the same however many pairs it has (a few walls' medians are
  // surer than many single ground pairs), and the sum scaled back to the pairs' count.
  static double total_cost(const std::vector<double>& ground, const std::vector<double>& wall, const Scales& scale) {
    double g = 0, w = 0;
    for (const double e : ground) g += std::log1p(std::pow(e / (kCauchyScale * scale.ground), 2));
    for (const double e : wall) w += std::log1p(std::pow(e / (kCauchyScale * scale.wall), 2));
    if (wall.empty() || ground.empty()) return g + w;
    return 0.5 * double(ground.size() + wall.size()) * (g / double(ground.size()) + w / double(wall.size()));
  }

  double cost(double white, const Sample& sample, const Scales& scale, double* ambient = nullptr) const {
    std::vector<double> ground, wall;
    const double a = residuals(white, sample, ground, wall, joint_ambient ? &scale : nullptr);
    if (ambient) *ambient = a;
    return total_cost(ground, wall, scale);
  }
};

struct Optimum {
  double log_white = 0, cost = 0;
  bool at_edge = false, converged = false;
};

// The best trial of an even grid in log W, then golden-section steps between its neighbours.
Optimum minimise(const Profile& profile, const Sample& sample, const Profile::Scales& scale, double log_low,
                 double log_high, const WhiteLevelOptions& options, std::vector<std::array<double, 2>>* trials = nullptr) {
  const int n = std::max(options.grid, 3);
  const double step = (log_high - log_low) / (n - 1);
  std::vector<double> costs(static_cast<std::size_t>(n));
  int best = 0;
  for (int i = 0; i < n; ++i) {
    const double log_white = log_low + step * i;
    costs[std::size_t(i)] = profile.cost(std::exp(log_white), sample, scale);
    if (trials) trials->push_back({std::exp(log_white), costs[std::size_t(i)]});
    if (costs[std::size_t(i)] < costs[std::size_t(best)]) best = i;
  }
  Optimum o;
  o.at_edge = best == 0 || best == n - 1;
  const double lo = log_low + step * std::max(best - 1, 0), hi = log_low + step * std::min(best + 1, n - 1);
  const auto refined = golden_section_minimum([&](double x) { return profile.cost(std::exp(x), sample, scale); }, lo, hi,
                                              options.tolerance, options.refine_iterations);
  o.converged = refined.converged;
  o.log_white = refined.x;
  o.cost = refined.value;
  if (costs[std::size_t(best)] < o.cost) o.log_white = log_low + step * best, o.cost = costs[std::size_t(best)];
  return o;
}

}  // namespace

namespace {

// The pairs with bounced light (with each bounce's share where `orders`: the level is to be searched) and positive
// values in channel c.
Profile make_profile(const std::vector<SamplePair>& pairs, const std::vector<WallPair>& walls, std::size_t c,
                     double cos_theta1, double reference, bool joint, bool orders) {
  Profile profile{&pairs, &walls, {}, {}, c, cos_theta1, reference, joint};
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const auto& p = pairs[i];
    if ((orders ? p.shade_sky_orders.empty() : p.shade_from_sky.empty()) || c >= p.sun.size() || !(p.sun[c] > 0) ||
        !(p.shade[c] > 0))
      continue;
    profile.used.push_back(i);
    profile.log_ratio.push_back(std::log(p.shade[c] / p.sun[c]));
  }
  return profile;
}

// One scale per kind for every trial, so that costs compare: the tightest the residuals get over the bracket.
Profile::Scales profile_scales(const Profile& profile, const Sample& sample, double log_low, double log_high,
                               const WhiteLevelOptions& options) {
  Profile::Scales scale{INFINITY, INFINITY};
  const int n = std::max(options.grid, 3);
  for (int i = 0; i < n; ++i) {
    std::vector<double> ground, wall;
    profile.residuals(std::exp(log_low + (log_high - log_low) * i / (n - 1)), sample, ground, wall);
    scale.ground = std::min(scale.ground, robust_sigma(ground));
    if (!wall.empty()) scale.wall = std::min(scale.wall, robust_sigma(wall));
  }
  scale.ground = std::max(scale.ground, 1e-3);
  scale.wall = std::isfinite(scale.wall) ? std::max(scale.wall, 1e-3) : 1.0;
  return scale;
}

// The sample without the wall pairs whose residual at `white` lies beyond kWallOutlierSigmas robust sigmas of
// the others' median (at least 0.02 in log), while at least kLeastWallPairs stay.
Sample walls_that_agree(const Profile& profile, const Sample& sample, double white) {
  constexpr double kWallOutlierSigmas = 4, kLeastSpread = 0.02;
  if (sample.walls.size() <= kLeastWallPairs) return sample;
  std::vector<double> ground, wall;
  profile.residuals(white, sample, ground, wall);
  const double centre = median(wall);
  std::vector<double> deviations;
  for (const double e : wall) deviations.push_back(e - centre);
  const double limit = std::max(kWallOutlierSigmas * robust_sigma(deviations), kLeastSpread);
  Sample kept{sample.ground, {}};
  for (std::size_t i = 0; i < wall.size(); ++i)
    if (std::abs(wall[i] - centre) <= limit) kept.walls.push_back(sample.walls[i]);
  return kept.walls.size() >= kLeastWallPairs ? kept : sample;
}

}  // namespace

double joint_ambient(const std::vector<SamplePair>& pairs, const std::vector<WallPair>& walls, std::size_t c,
                     double cos_theta1, double reference, double white) {
  const Profile profile = make_profile(pairs, walls, c, cos_theta1, reference, true, white != reference);
  if (profile.used.empty() || walls.empty() || !(white > 0)) return NAN;
  Sample all;
  for (std::size_t i = 0; i < profile.used.size(); ++i) all.ground.push_back(i);
  for (std::size_t i = 0; i < walls.size(); ++i) all.walls.push_back(i);
  std::vector<double> ground, wall;
  profile.residuals(white, all, ground, wall);
  const Profile::Scales scale{std::max(robust_sigma(ground), 1e-3), std::max(robust_sigma(wall), 1e-3)};
  return profile.residuals(white, all, ground, wall, &scale);
}

ChannelWhite fit_white_level(const std::vector<SamplePair>& pairs, const std::vector<WallPair>& walls, std::size_t c,
                             double cos_theta1, double reference, double low, double high, const WhiteLevelOptions& options) {
  if (!(low > 0) || !(high > low)) throw Error("white level: the bracket [" + shown(low) + ", " + shown(high) + "] is empty");
  if (!(reference > 0)) throw Error("white level: the reference level must be positive");
  const Profile profile = make_profile(pairs, walls, c, cos_theta1, reference, options.joint_ambient, true);
  if (profile.used.empty())
    throw Error("white level: no ground pair (shade against sun across a shadow's edge, with the bounced light's orders) "
                "to find it from: name it (--white ground:R or region:VIEW:x0,y0,x1,y1:R) or give it");
  ChannelWhite out;
  out.pairs = profile.used.size();
  out.wall_pairs = walls.size();
  out.bracket_low = low;
  out.bracket_high = high;
  Sample all;
  for (std::size_t i = 0; i < profile.used.size(); ++i) all.ground.push_back(i);
  for (std::size_t i = 0; i < walls.size(); ++i) all.walls.push_back(i);
  const double log_low = std::log(low), log_high = std::log(high);
  Profile::Scales scale = profile_scales(profile, all, log_low, log_high, options);
  Optimum best = minimise(profile, all, scale, log_low, log_high, options, &out.profile);
  // A wall pair far from the others at the best level is not of the model: on the Cycles reference under the 8°
  // sun, one shaded wall seen through a 3 m gap past a brighter occluder came out 9-14% too bright and pulled W
  // 4-7% low. Such pairs are left out and the level found again.
  if (const auto kept = walls_that_agree(profile, all, std::exp(best.log_white)); kept.walls.size() < all.walls.size()) {
    out.wall_pairs_left_out = all.walls.size() - kept.walls.size();
    all = kept;
    scale = profile_scales(profile, all, log_low, log_high, options);
    out.profile.clear();
    best = minimise(profile, all, scale, log_low, log_high, options, &out.profile);
  }
  out.residual_scale = scale.ground;
  if (!all.walls.empty()) out.wall_residual_scale = scale.wall;
  out.white = std::exp(best.log_white);
  out.cost = profile.cost(out.white, all, scale, &out.ambient);
  out.cost_at_low = out.profile.front()[1];
  out.cost_at_high = out.profile.back()[1];
  out.at_bracket_edge = best.at_edge;
  out.converged = best.converged;
  if (options.bootstrap > 0) {
    // The pairs resampled with replacement: the spread of the best level over the resamples. Each resample has
    // its own seed, so the result does not depend on how threads share them.
    std::vector<double> levels(std::size_t(options.bootstrap));
    tbb::parallel_for(tbb::blocked_range<int>(0, options.bootstrap), [&](const tbb::blocked_range<int>& range) {
      for (int b = range.begin(); b != range.end(); ++b) {
        std::mt19937_64 engine(options.seed * 1000003 + std::uint64_t(b));
        Sample sample;
        for (std::size_t i = 0; i < all.ground.size(); ++i) sample.ground.push_back(std::size_t((engine() >> 11) % all.ground.size()));
        for (std::size_t i = 0; i < all.walls.size(); ++i) sample.walls.push_back(std::size_t((engine() >> 11) % all.walls.size()));
        levels[std::size_t(b)] = minimise(profile, sample, scale, log_low, log_high, options).log_white;
      }
    });
    const double centre = median(levels);
    std::vector<double> deviations;
    for (const double l : levels) deviations.push_back(l - centre);
    out.relative_sigma = robust_sigma(deviations);  // of log W: a relative error of W
    out.low = std::exp(quantile(levels, 0.16));
    out.high = std::exp(quantile(levels, 0.84));
  }
  out.determined = out.converged && !out.at_bracket_edge &&
                   (options.bootstrap == 0 || out.relative_sigma <= options.max_relative_sigma);
  return out;
}

nlohmann::json ChannelWhite::to_json() const {
  nlohmann::json profile_json = nlohmann::json::array();
  for (const auto& [w, cost_here] : profile) profile_json.push_back({w, cost_here});
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"white", white},
          {"relative_sigma", number(relative_sigma)},
          {"interval_68", {number(low), number(high)}},
          {"bracket", {bracket_low, bracket_high}},
          {"at_bracket_edge", at_bracket_edge},
          {"converged", converged},
          {"determined", determined},
          {"ambient", number(ambient)},
          {"pairs", pairs},
          {"wall_pairs", wall_pairs},
          {"wall_pairs_left_out", wall_pairs_left_out},
          {"residual_scale", number(residual_scale)},
          {"wall_residual_scale", number(wall_residual_scale)},
          {"cost", {{"best", number(cost)}, {"at_low", number(cost_at_low)}, {"at_high", number(cost_at_high)}}},
          {"profile", profile_json}};
}

namespace {

double positive_number(const std::string& text, const std::string& what) {
  std::size_t used = 0;
  double v = NAN;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !std::isfinite(v) || !(v > 0))
    throw UsageError("--white: " + what + " '" + text + "' is not a positive number");
  return v;
}

std::vector<double> reflectances(const std::string& text, const std::string& option) {
  std::vector<double> out;
  std::stringstream list(text);
  std::string part;
  while (std::getline(list, part, ',')) {
    out.push_back(positive_number(part, "the reflectance"));
    if (out.back() > 1) throw UsageError("--white " + option + ": a reflectance is at most 1 (" + part + ")");
  }
  if (out.empty()) throw UsageError("--white " + option + ": no reflectance after the last ':'");
  return out;
}

}  // namespace

WhiteSource WhiteSource::parse(const std::vector<std::string>& words) {
  WhiteSource s;
  if (words.empty()) return s;
  const std::string& first = words.front();
  const bool named = first == "fit" || first.rfind("ground:", 0) == 0 || first.rfind("region:", 0) == 0;
  if (named && words.size() != 1) throw UsageError("--white " + first + ": takes no other value");
  if (first == "fit") {
    s.kind = Kind::Fit;
  } else if (first.rfind("ground:", 0) == 0) {
    s.kind = Kind::Ground;
    s.reflectance = reflectances(first.substr(7), first);
  } else if (first.rfind("region:", 0) == 0) {
    // region:VIEW:x0,y0,x1,y1:R, split from the right (a view's name may hold a colon).
    const auto last = first.rfind(':'), before = last > 7 ? first.rfind(':', last - 1) : std::string::npos;
    if (before == std::string::npos || before <= 6) throw UsageError("--white " + first + ": expected region:VIEW:x0,y0,x1,y1:REFLECTANCE");
    s.kind = Kind::Region;
    s.view = first.substr(7, before - 7);
    s.reflectance = reflectances(first.substr(last + 1), first);
    std::stringstream box(first.substr(before + 1, last - before - 1));
    std::string part;
    int i = 0;
    while (std::getline(box, part, ',')) {
      if (i == 4) throw UsageError("--white " + first + ": the region has more than 4 numbers (x0,y0,x1,y1)");
      std::size_t used = 0;
      int value = 0;
      try {
        value = std::stoi(part, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != part.size() || part.empty()) throw UsageError("--white " + first + ": '" + part + "' is not a pixel index");
      s.region[std::size_t(i++)] = value;
    }
    if (i != 4 || s.region[2] <= s.region[0] || s.region[3] <= s.region[1])
      throw UsageError("--white " + first + ": the region must be x0,y0,x1,y1 with x1 > x0 and y1 > y0");
    if (s.view.empty()) throw UsageError("--white " + first + ": the region names no view");
  } else {
    for (const auto& w : words) s.given.push_back(positive_number(w, "the white level"));
  }
  return s;
}

std::string WhiteSource::describe() const {
  std::string r;
  for (const double v : reflectance) r += (r.empty() ? "" : ",") + shown(v);
  switch (kind) {
    case Kind::Given: return "given";
    case Kind::Fit: return "fitted from the bounced light";
    case Kind::Ground: return "the sunlit ground's median is reflectance " + r;
    case Kind::Region: return "region " + std::to_string(region[0]) + "," + std::to_string(region[1]) + "," +
                              std::to_string(region[2]) + "," + std::to_string(region[3]) + " of " + view + " is reflectance " + r;
  }
  return "";
}

}  // namespace umbra::light
