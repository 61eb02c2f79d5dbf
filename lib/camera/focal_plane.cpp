#include "camera/focal_plane.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "core/error.hpp"
#include "core/json_reader.hpp"
#include "core/random.hpp"

namespace umbra::camera {

using nlohmann::json;

namespace {

constexpr int kMaxColumns = 1 << 20;
constexpr double kDeg = M_PI / 180;

double catmull_rom(double p0, double p1, double p2, double p3, double t) {
  return p1 + 0.5 * t * (p2 - p0 + t * (2 * p0 - 5 * p1 + 4 * p2 - p3 + t * (3 * (p1 - p2) + p3 - p0)));
}

// The default mounting: focal-plane x (image columns) to the platform's left, y forward, optical axis down. Rows
// run with time, so along the track, and the image seen from above is not mirrored: a descending (southbound)
// pass gives north up and east to the right, as satellite products in sensor geometry are.
Eigen::Quaterniond default_body_from_sensor() {
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d(0, -1, 0);
  r.col(1) = Eigen::Vector3d(1, 0, 0);
  r.col(2) = Eigen::Vector3d(0, 0, 1);
  return Eigen::Quaterniond(r);
}

LensField::Grid read_grid(JsonRecord g) {
  LensField::Grid grid;
  grid.x0_mm = g.number("x0_mm");
  grid.y0_mm = g.number("y0_mm");
  grid.step_mm = g.positive_number("step_mm");
  grid.nx = int(g.integer_in_or("nx", 2, 100000, -1));
  grid.ny = int(g.integer_in_or("ny", 2, 100000, -1));
  if (grid.nx < 0 || grid.ny < 0) g.fail(grid.nx < 0 ? "nx" : "ny", "missing (2 or more nodes per side)");
  const std::size_t n = std::size_t(grid.nx) * std::size_t(grid.ny);
  for (auto [key, out] : {std::pair{"dx_um", &grid.dx_mm}, std::pair{"dy_um", &grid.dy_mm}}) {
    *out = g.numbers(key, n);
    for (double& v : *out) v *= 1e-3;
  }
  g.warn_unread();
  return grid;
}

LensField read_lens(JsonRecord l) {
  LensField lens;
  // Bounded by the field they act on (check_lens_field): a narrow field takes large normalised coefficients.
  lens.k1 = l.number_or("k1", 0);
  lens.k2 = l.number_or("k2", 0);
  lens.k3 = l.number_or("k3", 0);
  lens.p1 = l.number_or("p1", 0);
  lens.p2 = l.number_or("p2", 0);
  if (l.has("grid")) lens.grid = read_grid(l.object("grid"));
  l.warn_unread();
  return lens;
}

std::vector<DetectorArray> read_arrays(JsonRecord& r) {
  const json& list = r.array("arrays");
  if (list.empty()) r.fail("arrays", "expected at least one detector array");
  std::vector<DetectorArray> arrays;
  std::map<std::string, int> next_column;  // per band: after its previous array
  for (std::size_t i = 0; i < list.size(); ++i) {
    JsonRecord a(list[i], r.where(), "arrays[" + std::to_string(i) + "].");
    DetectorArray d;
    d.detectors = a.positive_int("detectors");
    d.pitch_mm = a.positive_number("pitch_um") * 1e-3;
    d.band = a.optional_string("band").value_or("pan");
    d.first_column = int(a.integer_in_or("first_column", 0, kMaxColumns, next_column[d.band]));
    d.centre_mm = a.has("centre_mm") ? a.vector2("centre_mm") : Eigen::Vector2d::Zero();
    d.lateral_colour = a.number_in_or("lateral_colour", -0.1, 0.1, 0);
    if (std::int64_t(d.first_column) + d.detectors > kMaxColumns)
      a.fail("detectors", "the image would be wider than " + std::to_string(kMaxColumns) + " columns");
    next_column[d.band] = d.first_column + d.detectors;
    a.warn_unread();
    arrays.push_back(d);
  }
  return arrays;
}

std::vector<Eigen::Vector2d> read_offset_values(const json& values, const std::string& where, std::size_t count) {
  if (!values.is_array() || values.size() != count)
    throw Error(located(where, "", "detector_offsets.values_um: expected " + std::to_string(count) +
                                       " [along, across] pairs, one per detector in the order of the arrays"));
  std::vector<Eigen::Vector2d> out;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const auto& v = values[i];
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
      throw Error(located(where, "", "detector_offsets.values_um[" + std::to_string(i) + "]: expected [along, across]"));
    out.emplace_back(v[0].get<double>() * 1e-3, v[1].get<double>() * 1e-3);
    if (!out.back().allFinite()) throw Error(located(where, "", "detector_offsets.values_um: not finite"));
  }
  return out;
}

std::vector<Eigen::Vector2d> read_offsets(JsonRecord o, std::size_t width, const std::string& base_dir) {
  // `width`: the number of detectors of all arrays.
  std::vector<Eigen::Vector2d> out;
  if (o.has("values_um")) {
    out = read_offset_values(o.raw("values_um"), o.where(), width);
  } else if (o.has("file")) {
    const std::string path = (std::filesystem::path(base_dir) / o.string("file")).string();
    const json j = read_json_file(path);
    JsonRecord f(j, path);
    out = read_offset_values(f.raw("values_um"), path, width);
  } else {
    const double along = o.number_in_or("sigma_along_line_um", 0, 1e6, 0) * 1e-3;
    const double across = o.number_in_or("sigma_across_line_um", 0, 1e6, 0) * 1e-3;
    NormalDeviates normal(std::uint64_t(o.integer_in_or("seed", 0, std::int64_t(1) << 62, 1)));
    for (std::size_t i = 0; i < width; ++i) {
      const double a = along * normal.next();
      out.emplace_back(a, across * normal.next());
    }
  }
  o.warn_unread();
  return out;
}

}  // namespace

Eigen::Vector2d LensField::Grid::at(const Eigen::Vector2d& p) const {
  const double gx = std::clamp((p.x() - x0_mm) / step_mm, 0.0, double(nx - 1));
  const double gy = std::clamp((p.y() - y0_mm) / step_mm, 0.0, double(ny - 1));
  const int ix = std::min(int(gx), nx - 2), iy = std::min(int(gy), ny - 2);
  const double tx = gx - ix, ty = gy - iy;
  auto node = [&](const std::vector<double>& v, int x, int y) {
    return v[std::size_t(std::clamp(y, 0, ny - 1)) * std::size_t(nx) + std::size_t(std::clamp(x, 0, nx - 1))];
  };
  auto interpolate = [&](const std::vector<double>& v) {
    double rows[4];
    for (int k = 0; k < 4; ++k)
      rows[k] = catmull_rom(node(v, ix - 1, iy - 1 + k), node(v, ix, iy - 1 + k), node(v, ix + 1, iy - 1 + k),
                            node(v, ix + 2, iy - 1 + k), tx);
    return catmull_rom(rows[0], rows[1], rows[2], rows[3], ty);
  };
  return {interpolate(dx_mm), interpolate(dy_mm)};
}

FocalPlane FocalPlane::read(const std::string& path) {
  const json j = read_json_file(path);
  return from_json(j, path, std::filesystem::path(path).parent_path().string());
}

// The Brown terms at the detectors' farthest point from the principal point (normalised radius ρ): the radial
// factor |k1|ρ² + |k2|ρ⁴ + |k3|ρ⁶ and the decentering 2(|p1| + |p2|)ρ must each stay under 1, i.e. the lens field
// moves no detector by as much as its own distance from the axis. k1 = 1e6 on a 62.5 mm line scanner moved its
// edge 6,900 times that; a 18 m Pleiades-like telescope's k1 = 3000 moves it by 0.1%.
void FocalPlane::check_lens_field(const std::string& where) const {
  double largest_mm = 0;
  auto reach = [&](const Eigen::Vector2d& p) { largest_mm = std::max(largest_mm, (p - principal_point_mm_).norm()); };
  if (layout_ == Layout::Lines) {
    for (const auto& a : arrays_)
      for (const double end : {-0.5, 0.5}) reach(a.centre_mm + Eigen::Vector2d(end * a.detectors * a.pitch_mm, 0));
  } else {
    const Eigen::Vector2d half(0.5 * width_ * area_pitch_mm_, 0.5 * area_rows_ * area_pitch_mm_);
    for (const double sx : {-1.0, 1.0})
      for (const double sy : {-1.0, 1.0}) reach(area_centre_mm_ + Eigen::Vector2d(sx * half.x(), sy * half.y()));
  }
  const double rho = largest_mm / focal_mm_, rho2 = rho * rho;
  const double radial = std::abs(lens_.k1) * rho2 + std::abs(lens_.k2) * rho2 * rho2 + std::abs(lens_.k3) * rho2 * rho2 * rho2;
  const double decentering = 2 * (std::abs(lens_.p1) + std::abs(lens_.p2)) * rho;
  if (!(radial < 1) || !(decentering < 1))
    throw Error(located(where, "", "lens: k1 k2 k3 p1 p2 move the detectors at the field's edge (" + shown(rho) +
                                       " focal lengths off axis) by " + shown(std::max(radial, decentering)) +
                                       " times their distance from it; expected under 1"));
}

FocalPlane FocalPlane::from_json(const json& j, const std::string& where, const std::string& base_dir) {
  JsonRecord r(j, where);
  FocalPlane fp;
  const std::string type = r.string("type");
  if (type != "pushbroom" && type != "frame") r.fail("type", "expected \"pushbroom\" or \"frame\", got \"" + type + "\"");
  fp.layout_ = type == "pushbroom" ? Layout::Lines : Layout::Area;
  fp.focal_mm_ = r.positive_number("focal_length_mm");
  fp.principal_point_mm_ = r.has("principal_point_mm") ? r.vector2("principal_point_mm") : Eigen::Vector2d::Zero();
  if (fp.layout_ == Layout::Lines) {
    fp.line_period_s_ = r.positive_number("line_period_ms") * 1e-3;
    fp.arrays_ = read_arrays(r);
  } else {
    fp.line_period_s_ = r.number_in_or("line_period_ms", 0, 1e6, 0) * 1e-3;
    JsonRecord d = r.object("detector");
    fp.width_ = d.positive_int("columns");
    fp.area_rows_ = d.positive_int("rows");
    fp.area_pitch_mm_ = d.positive_number("pitch_um") * 1e-3;
    fp.area_centre_mm_ = d.has("centre_mm") ? d.vector2("centre_mm") : Eigen::Vector2d::Zero();
    if (fp.width_ > kMaxColumns || fp.area_rows_ > kMaxColumns) d.fail("columns", "too large a detector");
    d.warn_unread();
  }
  if (fp.layout_ == Layout::Lines) fp.index_columns(where);
  if (r.has("detector_offsets")) {
    if (fp.layout_ == Layout::Area) r.fail("detector_offsets", "offsets are per detector of a line sensor");
    std::size_t count = 0;
    for (const auto& a : fp.arrays_) count += std::size_t(a.detectors);
    const auto offsets = read_offsets(r.object("detector_offsets"), count, base_dir);
    std::size_t next = 0;
    for (std::size_t k = 0; k < fp.arrays_.size(); ++k) {
      auto& a = fp.arrays_[k];
      a.offsets_mm.assign(offsets.begin() + std::ptrdiff_t(next), offsets.begin() + std::ptrdiff_t(next + a.detectors));
      next += std::size_t(a.detectors);
      for (int i = 0; i + 1 < a.detectors; ++i)
        if (a.offsets_mm[std::size_t(i) + 1].x() - a.offsets_mm[std::size_t(i)].x() <= -0.5 * a.pitch_mm)
          r.fail("detector_offsets", "the offsets of detectors " + std::to_string(i) + " and " + std::to_string(i + 1) +
                                         " of arrays[" + std::to_string(k) +
                                         "] swap or overlap them (more than half a pitch)");
    }
  }
  if (r.has("lens")) {
    fp.lens_ = read_lens(r.object("lens"));
    fp.check_lens_field(where);
  }
  fp.body_from_sensor_ = default_body_from_sensor();
  if (r.has("mounting")) {
    JsonRecord m = r.object("mounting");
    const double roll = m.number_or("roll_deg", 0), pitch = m.number_or("pitch_deg", 0), yaw = m.number_or("yaw_deg", 0);
    m.warn_unread();
    fp.body_from_sensor_ = (Eigen::AngleAxisd(yaw * kDeg, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(pitch * kDeg, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll * kDeg, Eigen::Vector3d::UnitX()) * fp.body_from_sensor_)
                               .normalized();
  }
  r.warn_unread();
  return fp;
}

void FocalPlane::index_columns(const std::string& where) {
  width_ = 0;
  for (const auto& a : arrays_) width_ = std::max(width_, a.first_column + a.detectors);
  const auto names = bands();
  array_of_column_.clear();
  for (const auto& band : names) {
    std::vector<int> owner(std::size_t(width_), -1);
    for (std::size_t k = 0; k < arrays_.size(); ++k) {
      if (arrays_[k].band != band) continue;
      for (int i = 0; i < arrays_[k].detectors; ++i) {
        int& slot = owner[std::size_t(arrays_[k].first_column + i)];
        if (slot >= 0)
          throw Error(located(where, "", "arrays[" + std::to_string(k) + "]: column " +
                                             std::to_string(arrays_[k].first_column + i) + " already belongs to arrays[" +
                                             std::to_string(slot) + "] of the same band (give first_column)"));
        slot = int(k);
      }
    }
    if (names.size() == 1) array_of_column_ = std::move(owner);
  }
}

std::vector<std::string> FocalPlane::bands() const {
  std::set<std::string> names;
  for (const auto& a : arrays_) names.insert(a.band);
  return {names.begin(), names.end()};
}

bool FocalPlane::has_errors() const {
  for (const auto& a : arrays_)
    if (!a.offsets_mm.empty()) return true;
  return lens_.any();
}

FocalPlane FocalPlane::band(const std::string& name, const std::string& where) const {
  if (layout_ == Layout::Area) return *this;
  const auto names = bands();
  if (name.empty() && names.size() == 1) return *this;
  if (name.empty() || std::find(names.begin(), names.end(), name) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw Error(located(where, "", "band: " + (name.empty() ? "the sensor has several bands" : "no band '" + name + "'") +
                                       " (its bands: " + list + ")"));
  }
  FocalPlane out = *this;
  out.arrays_.clear();
  for (const auto& a : arrays_)
    if (a.band == name) out.arrays_.push_back(a);
  out.index_columns(where);
  return out;
}

FocalPlane FocalPlane::without_errors() const {
  FocalPlane out = *this;
  for (auto& a : out.arrays_) a.offsets_mm.clear();
  out.lens_ = LensField{};
  return out;
}

std::optional<FocalPlane::DetectorPoint> FocalPlane::detector_point(const Eigen::Vector2d& pixel) const {
  if (!(pixel.x() >= 0 && pixel.x() < width_)) return std::nullopt;
  if (layout_ == Layout::Area) {
    if (!(pixel.y() >= 0 && pixel.y() < area_rows_)) return std::nullopt;
    return point_on(-1, pixel);
  }
  if (array_of_column_.empty()) throw Error("sensor: choose one band of a sensor with several (the view's \"band\")");
  const int k = array_of_column_[std::size_t(pixel.x())];
  if (k < 0) return std::nullopt;
  return point_on(k, pixel);
}

FocalPlane::DetectorPoint FocalPlane::point_on(int array, const Eigen::Vector2d& pixel) const {
  if (array < 0)
    return DetectorPoint{area_centre_mm_ + area_pitch_mm_ * (pixel - 0.5 * Eigen::Vector2d(width_, area_rows_)), -1};
  const auto& a = arrays_[std::size_t(array)];
  const double u = pixel.x() - a.first_column;
  Eigen::Vector2d p(a.centre_mm.x() + (u - 0.5 * a.detectors) * a.pitch_mm, a.centre_mm.y());
  if (!a.offsets_mm.empty()) {
    // Offsets belong to the detectors' centres and vary linearly between them.
    const double s = std::clamp(u - 0.5, 0.0, double(a.detectors - 1));
    const int i0 = std::min(int(s), a.detectors - 1), i1 = std::min(i0 + 1, a.detectors - 1);
    const double f = s - i0;
    p += (1 - f) * a.offsets_mm[std::size_t(i0)] + f * a.offsets_mm[std::size_t(i1)];
  }
  return DetectorPoint{p, array};
}

Eigen::Vector2d FocalPlane::ideal(const DetectorPoint& point) const {
  Eigen::Vector2d out = point.mm;
  if (lens_.any()) {
    const Eigen::Vector2d m = (point.mm - principal_point_mm_) / focal_mm_;
    const double x = m.x(), y = m.y(), r2 = x * x + y * y;
    const double radial = lens_.k1 * r2 + lens_.k2 * r2 * r2 + lens_.k3 * r2 * r2 * r2;
    const Eigen::Vector2d delta(x * radial + 2 * lens_.p1 * x * y + lens_.p2 * (r2 + 2 * x * x),
                                y * radial + lens_.p1 * (r2 + 2 * y * y) + 2 * lens_.p2 * x * y);
    out += focal_mm_ * delta;
    if (lens_.grid) out += lens_.grid->at(point.mm);
  }
  if (point.array >= 0 && arrays_[std::size_t(point.array)].lateral_colour != 0)
    out = principal_point_mm_ + (1 + arrays_[std::size_t(point.array)].lateral_colour) * (out - principal_point_mm_);
  return out;
}

Eigen::Vector3d FocalPlane::direction(const Eigen::Vector2d& ideal_mm) const {
  const Eigen::Vector2d d = ideal_mm - principal_point_mm_;
  return Eigen::Vector3d(d.x(), d.y(), focal_mm_).normalized();
}

std::optional<Eigen::Vector2d> FocalPlane::ideal_of_direction(const Eigen::Vector3d& d) const {
  if (!(d.z() > 0)) return std::nullopt;
  return principal_point_mm_ + focal_mm_ * Eigen::Vector2d(d.x() / d.z(), d.y() / d.z());
}

Eigen::Vector2d FocalPlane::nominal_pixel(int array, const Eigen::Vector2d& p) const {
  if (array < 0) return (p - area_centre_mm_) / area_pitch_mm_ + 0.5 * Eigen::Vector2d(width_, area_rows_);
  const auto& a = arrays_[std::size_t(array)];
  return {a.first_column + (p.x() - a.centre_mm.x()) / a.pitch_mm + 0.5 * a.detectors, NAN};
}

}  // namespace umbra::camera
