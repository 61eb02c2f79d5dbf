#pragma once
// An RPC00B fitted to any sensor's exact model (what a satellite product carries, so that GIS tools can
// orthorectify a simulated image): ground points where the sensor's rays cross a 3D grid of image positions and
// ellipsoidal heights over the scene's height range, then rational polynomials by regularised linear least
// squares, reweighted by the denominators (Tao & Hu 2001). The fit error is measured on a second grid offset by
// half a cell, at other heights, so it is not the fit's own residual.
#include <nlohmann/json.hpp>
#include <string>

#include "camera/rpc.hpp"
#include "geo/frame.hpp"
#include "sensor/sensor.hpp"

namespace umbra::sensor {

struct RpcFitOptions {
  int grid = 15;             // image positions per side
  int heights = 7;           // levels of the height range
  double min_height_m = 0, max_height_m = 100;  // ellipsoidal
  double regularisation = 1e-8;  // Tikhonov weight on the coefficients, relative to the normal matrix's scale
  int reweighting_rounds = 3;
};

struct RpcFit {
  camera::RpcCoefficients rpc;  // pixel centres at integers (GDAL's reading of the RPC tag)
  std::size_t points = 0, check_points = 0;
  double fit_rms_px = 0, fit_max_px = 0;      // on the fitting grid
  double check_rms_px = 0, check_max_px = 0;  // on the check grid
  std::string denominators;  // "rational", or "none (cubic polynomials)" where that fits better
  double seconds = 0;
  nlohmann::json json() const;
};

// Throws umbra::Error when the frame is not georeferenced, the sensor gives too few ground points, or the least
// squares system is singular.
RpcFit fit_rpc(const Sensor& sensor, const geo::Frame& frame, const RpcFitOptions& options = {});

}  // namespace umbra::sensor
