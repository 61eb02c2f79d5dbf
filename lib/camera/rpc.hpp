#pragma once
// The rational polynomial camera of satellite imagery (RPC00B term order): normalised (lon, lat, height) ->
// (column, row) as ratios of cubic polynomials. Geodetic WGS84 degrees and metres above the ellipsoid.
// Pixels follow umbra's convention (centre of the upper-left pixel at 0.5, 0.5) in the image at hand: a crop's
// offset in the full product and the RPC file's own pixel convention are applied here, once.
#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>

namespace umbra::camera {

struct RpcCoefficients {
  std::array<double, 20> line_num{}, line_den{}, samp_num{}, samp_den{};
  double line_off = 0, line_scale = 1, samp_off = 0, samp_scale = 1;
  double lat_off = 0, lat_scale = 1, lon_off = 0, lon_scale = 1, height_off = 0, height_scale = 1;
  // RPC00B's stated RMS errors per horizontal axis on the ground (m): the bias common to the image and the random
  // error of each point. 0 or negative: not stated (GDAL writes -1, OSSIM 0).
  double err_bias_m = -1, err_rand_m = -1;
  bool bias_stated() const { return err_bias_m > 0; }
};

// The 20 cubic terms of RPC00B at normalised longitude l, latitude p and height h:
// 1 L P H LP LH PH L² P² H² PLH L³ LP² LH² L²P P³ PH² L²H P²H H³.
std::array<double, 20> rpc_terms(double l, double p, double h);

// Refuses an RPC no camera can have, naming `where` and the field: a non-finite value, a zero scale, offsets and
// scales beyond the Earth (|lat_off| <= 90, |lon_off| <= 360, |lat_scale| <= 90, |lon_scale| <= 180, heights
// within 100 km), pixel offsets and scales beyond 10^7, or a denominator that vanishes at the centre of its box
// (its constant term 0: all zero, or a division by zero where the image is).
void check_rpc(const RpcCoefficients& rpc, const std::string& where);

// Reads an OSSIM keyword list (ossimRpcModel, polynomial_format B). Throws umbra::Error naming the file and the
// keyword for a missing, repeated, extra or non-numeric coefficient, a zero scale, or another polynomial format.
RpcCoefficients read_ossim_geom(const std::string& path);

struct GroundPoint {
  double lon_deg, lat_deg, height_m;
};

// Whether the normalised coordinates lie in the box the RPC was fitted on ([-1, 1] plus a margin).
enum class RpcValidity { Inside, Outside };

struct RpcPixel {
  Eigen::Vector2d pixel;
  RpcValidity validity;
};

struct RpcLocalization {
  GroundPoint ground;
  RpcValidity validity;
  int iterations;
  double residual_px;  // |project(ground) - pixel| at the solution
};

class RpcCamera {
 public:
  // crop_offset: column and row of the image's upper-left pixel in the full product (0 for a full product).
  // centre_at_integer: the RPC's pixel coordinates put pixel centres at integers (OSSIM, GDAL) rather than +0.5.
  RpcCamera(RpcCoefficients rpc, int width, int height, Eigen::Vector2d crop_offset = {0, 0},
            bool centre_at_integer = true);

  int width() const { return width_; }
  int height() const { return height_; }
  const RpcCoefficients& coefficients() const { return rpc_; }
  const Eigen::Vector2d& crop_offset() const { return crop_offset_; }
  bool centre_at_integer() const { return convention_shift_ != 0; }
  double min_height() const { return rpc_.height_off - rpc_.height_scale; }
  double max_height() const { return rpc_.height_off + rpc_.height_scale; }

  // Nothing where a denominator vanishes or the point lies beyond twice the validity box (extrapolating a cubic
  // that far is meaningless); flagged Outside beyond the box plus `margin` (normalised units).
  std::optional<RpcPixel> project(const GroundPoint& ground) const;
  // Newton on (lon, lat) at a fixed height: at most max_iterations, converged when the step moves the
  // projection by less than tolerance_px, or by less than what double degrees resolve there where that is more
  // (fine pixels far from the meridian); nothing when it does not converge or leaves the extrapolation limit.
  std::optional<RpcLocalization> localize(const Eigen::Vector2d& pixel, double height_m, int max_iterations = 30,
                                          double tolerance_px = 1e-9) const;
  // The same Newton iteration started at `start_lon_lat` (degrees) instead of the RPC's centre: from a start
  // near the answer (interpolated from exact neighbours) it converges in one or two steps to the same root.
  // Without `with_residual` the solution is not projected once more: residual_px is NaN (rays need only the
  // point; that last projection was a quarter to a third of a ray's cost).
  std::optional<RpcLocalization> localize_from(const Eigen::Vector2d& start_lon_lat, const Eigen::Vector2d& pixel,
                                               double height_m, int max_iterations = 30,
                                               double tolerance_px = 1e-9, bool with_residual = true) const;

  // The RPC as it applies to this image's own pixels (pixel centres at integers, as GDAL reads the RPC tag), with
  // the crop offset and an image shift (bias correction) folded into the line and sample offsets.
  RpcCoefficients image_coefficients(const Eigen::Vector2d& image_shift = {0, 0}) const;

  static constexpr double margin = 0.1;

 private:
  struct Evaluation {
    Eigen::Vector2d pixel;        // umbra convention, this image
    Eigen::Matrix2d d_pixel_d_ll; // d(col,row)/d(lon_deg, lat_deg)
    bool finite;
  };
  Evaluation evaluate(double lon, double lat, double height, bool with_jacobian) const;
  RpcValidity validity(double lon, double lat, double height) const;

  RpcCoefficients rpc_;
  int width_, height_;
  Eigen::Vector2d crop_offset_;
  double convention_shift_;  // added to RPC pixel coordinates to get umbra's convention
};

}  // namespace umbra::camera
