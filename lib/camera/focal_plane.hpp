#pragma once
// The inside of a sensor that does not exist yet (seed §2.2, §4.1): detectors on a focal plane behind a lens. A
// pushbroom sensor has one or more lines of detectors (staggered or butted arrays, bands as separate lines) and
// takes an image line per line period; an area sensor has a 2D detector (a frame camera, with a rolling shutter
// when its line period is not 0). The errors a design study varies are part of it: per-detector position offsets
// and a lens field (radial + decentering polynomial and/or a grid, bicubic) that moves where a direction lands.
//
// Focal-plane coordinates are millimetres: x along the detector lines (image columns), y across them (along the
// track: image rows). Mounted by default with x to the platform's left and y forward (a line at y > 0 looks
// ahead), so that images seen from above are not mirrored; "mounting" turns the sensor in the body from there. The sensor frame is x, y as the focal plane, z the optical axis (forward); a focal-plane
// point p sees the direction (p_ideal - principal point, focal length), where p_ideal = p + Δ(p) is p corrected
// by the lens field. Pixel positions are umbra's (pixel centres at +0.5).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace umbra::camera {

struct DetectorArray {
  int detectors = 0;
  double pitch_mm = 0;
  int first_column = 0;             // image column of its first detector
  Eigen::Vector2d centre_mm{0, 0};  // the array's middle; its detectors are laid along +x
  std::string band = "pan";
  double lateral_colour = 0;        // relative magnification of this band's image (lateral chromatic aberration)
  std::vector<Eigen::Vector2d> offsets_mm;  // per detector (x along, y across the line); empty: none
};

// Δ(p): where the ideal image of a direction lies relative to the detector point that receives it, in coordinates
// normalised by the focal length about the principal point (Brown's radial k1..k3 and decentering p1, p2), plus a
// measured grid of Δ in mm interpolated bicubically (Catmull-Rom; clamped at the grid's edges).
struct LensField {
  double k1 = 0, k2 = 0, k3 = 0, p1 = 0, p2 = 0;
  struct Grid {
    double x0_mm = 0, y0_mm = 0, step_mm = 1;
    int nx = 0, ny = 0;
    std::vector<double> dx_mm, dy_mm;  // row-major, ny rows of nx
    Eigen::Vector2d at(const Eigen::Vector2d& p) const;
  };
  std::optional<Grid> grid;
  bool any() const { return k1 != 0 || k2 != 0 || k3 != 0 || p1 != 0 || p2 != 0 || grid.has_value(); }
};

class FocalPlane {
 public:
  enum class Layout { Lines, Area };

  // The sensor file (README "Sensor files"); `where` names it in errors. Relative "file" entries are read from
  // `base_dir`. Throws umbra::Error naming the file and field.
  static FocalPlane from_json(const nlohmann::json& j, const std::string& where, const std::string& base_dir = ".");
  static FocalPlane read(const std::string& path);

  Layout layout() const { return layout_; }
  int width() const { return width_; }
  int area_rows() const { return area_rows_; }  // Area only
  double focal_mm() const { return focal_mm_; }
  double line_period_s() const { return line_period_s_; }
  const Eigen::Vector2d& principal_point_mm() const { return principal_point_mm_; }
  const std::vector<DetectorArray>& arrays() const { return arrays_; }
  const Eigen::Quaterniond& body_from_sensor() const { return body_from_sensor_; }
  std::vector<std::string> bands() const;
  bool has_errors() const;  // detector offsets or a lens field

  // The same sensor with only the lines of one band (empty: the file must have a single band).
  FocalPlane band(const std::string& name, const std::string& where) const;
  // The same sensor without detector offsets and lens field: the ideal image the errors are measured against.
  FocalPlane without_errors() const;

  // The focal-plane point (mm, with its offset) at a pixel position, and the array it is on (-1: area); nothing
  // where no detector is (a gap between arrays, outside the detector). A sensor of several bands must be reduced
  // to one (band()) first.
  struct DetectorPoint {
    Eigen::Vector2d mm;
    int array = -1;
  };
  std::optional<DetectorPoint> detector_point(const Eigen::Vector2d& pixel) const;
  // Seconds after the image's start at which a pixel position is taken: row · line period.
  double time_of_row(double row) const { return row * line_period_s_; }
  // The lens-corrected (ideal) position of a detector point, and the unit direction it sees, in the sensor frame.
  Eigen::Vector2d ideal(const DetectorPoint& point) const;
  Eigen::Vector3d direction(const Eigen::Vector2d& ideal_mm) const;
  // The ideal focal-plane position of a direction in the sensor frame; nothing behind the lens.
  std::optional<Eigen::Vector2d> ideal_of_direction(const Eigen::Vector3d& direction) const;
  // The same, on `array` (-1: the area detector) without bounds: lines extended past their ends (the offsets
  // held at the end detectors'), for solvers that step outside.
  DetectorPoint point_on(int array, const Eigen::Vector2d& pixel) const;
  // The pixel whose nominal detector (no offsets, no lens field) lies at focal-plane point p: for a line, the
  // column along `array` (y: NaN); for the area detector, column and row.
  Eigen::Vector2d nominal_pixel(int array, const Eigen::Vector2d& p_mm) const;
  double pitch_mm(int array) const { return array < 0 ? area_pitch_mm_ : arrays_[std::size_t(array)].pitch_mm; }

 private:
  void check_lens_field(const std::string& where) const;
  Layout layout_ = Layout::Lines;
  int width_ = 0, area_rows_ = 0;
  double focal_mm_ = 0, line_period_s_ = 0, area_pitch_mm_ = 0;
  Eigen::Vector2d principal_point_mm_{0, 0}, area_centre_mm_{0, 0};
  std::vector<DetectorArray> arrays_;
  std::vector<int> array_of_column_;          // -1 in gaps; built when the sensor has one band
  LensField lens_;
  Eigen::Quaterniond body_from_sensor_ = Eigen::Quaterniond::Identity();
  void index_columns(const std::string& where);
};

}  // namespace umbra::camera
