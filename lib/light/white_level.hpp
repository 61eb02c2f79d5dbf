#pragma once
// The white level W from the images themselves, where no photo states it (docs/light.md). A surface sends on the
// share ρ = A/W of the light it gets, so the light bounced k times scales as W^-k. Pairs lit unequally by their
// surroundings (a street's floor in shade, open ground beside a wall) agree on one ambient term a only at the right
// W: too high a W leaves the street's shade too dark for the a the open ground gives, too low a W too bright. The
// fit profiles the pairs' agreement over W, per channel, with a fitted as the light fit takes it at each W.
//
// Where the images hold no such pairs (open ground only, one wall), the profile is flat and the level is not
// determined; two fallbacks the user can name instead: the sunlit ground's median is of a known reflectance, or a
// region of one image is.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "light/light.hpp"
#include "light/wall_pairs.hpp"

namespace umbra::light {

struct WhiteLevelOptions {
  int grid = 33;                   // trial levels over the bracket, evenly in log W
  int refine_iterations = 40;      // golden-section steps around the best trial (bounded)
  double tolerance = 1e-4;         // of log W: the refinement stops when its interval is this narrow
  int bootstrap = 100;             // resamples of the pairs for the uncertainty (0: none)
  double max_relative_sigma = 0.1; // a level less certain than this is "not determined"
  std::uint64_t seed = 1;          // of the resamples (the same pairs give the same uncertainty)
  bool joint_ambient = true;       // with wall pairs, a at each trial level from both kinds (else the ground's)
};

struct ChannelWhite {
  double white = 0;                // the level that fits the pairs best
  double relative_sigma = NAN;     // its standard error over itself (from the resamples; NaN without them)
  double low = NAN, high = NAN;    // the resamples' 16th and 84th percentiles
  double bracket_low = 0, bracket_high = 0;
  bool at_bracket_edge = false;    // the best level is the bracket's end: the pairs want more (or less) than it allows
  bool converged = false;          // the golden-section refinement reached its tolerance
  bool determined = false;         // converged, inside the bracket, and within max_relative_sigma
  double ambient = NAN;            // a at the best level
  double cost = NAN;               // the pairs' Cauchy cost there, and at the bracket's ends
  double cost_at_low = NAN, cost_at_high = NAN;
  double residual_scale = NAN;     // the robust sigma of the pairs' log shade/sun ratios the cost is scaled by
  std::size_t pairs = 0;           // with bounced light
  std::size_t wall_pairs = 0;
  std::size_t wall_pairs_left_out = 0;  // far from the others at the first best level (fit_white_level)
  double wall_residual_scale = NAN;
  std::vector<std::array<double, 2>> profile;  // (W, cost) at the trials
  nlohmann::json to_json() const;
};

// Pairs with each bounce's share (SamplePair::*_orders, made at the white level `reference`), one channel: the
// level within [low, high] whose ambient term (from the ground pairs, as the light fit takes it) leaves the ground
// pairs' shade/sun ratios and the walls' shade/sun albedo ratios agreeing best with the model. Throws umbra::Error
// when no pair has the bounce orders or the bracket is empty.
ChannelWhite fit_white_level(const std::vector<SamplePair>& pairs, const std::vector<WallPair>& walls, std::size_t channel,
                             double cos_theta1, double reference, double low, double high,
                             const WhiteLevelOptions& options = {});

// The ambient term a at the white level `white` (terms made at `reference`) that leaves the ground pairs' ratios
// and the walls' albedo ratios agreeing best (each kind's residuals scaled by their robust sigma), searched within
// 15% of the ground pairs' densest half; NaN without wall pairs or ground pairs with bounce orders.
double joint_ambient(const std::vector<SamplePair>& pairs, const std::vector<WallPair>& walls, std::size_t channel,
                     double cos_theta1, double reference, double white);

// The bounced light of one pair, one channel, at the white level `white` for terms made at `reference`.
PairBounce bounce_at_white(const SamplePair& p, std::size_t channel, double reference, double white);

// Where the white level comes from: given (the numbers), fitted from the pairs, or one of the fallbacks: the
// sunlit near-horizontal model's median is of reflectance `reflectance` (Ground), or a region of one image is
// (Region, "x0,y0,x1,y1" in pixels, x1 and y1 excluded). A reflectance is one value or one per channel.
struct WhiteSource {
  enum class Kind { Given, Fit, Ground, Region } kind = Kind::Given;
  std::vector<double> given;
  std::vector<double> reflectance;
  double reflectance_of(std::size_t c) const { return reflectance[reflectance.size() == 1 ? 0 : c]; }
  std::string view;                // Region: the view's name
  std::array<int, 4> region{};
  // "fit", "ground:R", "region:VIEW:x0,y0,x1,y1:R" (R: "0.6" or "0.62,0.55,0.45"), or one number or one per
  // channel. Throws umbra::UsageError
  // naming the part that is wrong.
  static WhiteSource parse(const std::vector<std::string>& words);
  std::string describe() const;
};

}  // namespace umbra::light
