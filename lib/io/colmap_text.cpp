#include <charconv>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/input_files.hpp"
#include "io/colmap_model.hpp"

namespace umbra::io {

namespace {

// Splits one line into whitespace-separated fields and converts them with a message naming file, line and field.
class Fields {
 public:
  Fields(const std::string& file, std::size_t line_no, const std::string& line) : file_(file), line_no_(line_no) {
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
      const std::size_t start = i;
      while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
      if (i > start) tokens_.emplace_back(line.data() + start, i - start);
    }
  }

  std::size_t size() const { return tokens_.size(); }
  const std::string_view& token(std::size_t i) const { return tokens_[i]; }

  [[noreturn]] void error(const std::string& message) const {
    fail(file_, std::to_string(line_no_), message);
  }

  void need(std::size_t n, const std::string& what) const {
    if (tokens_.size() < n)
      error("expected " + what + " (" + std::to_string(n) + " fields), got " + std::to_string(tokens_.size()));
  }

  template <typename T>
  T number(std::size_t i, const char* field) const {
    if (i >= tokens_.size()) error(std::string(field) + ": missing");
    const std::string_view t = tokens_[i];
    T value{};
    const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
    if (ec != std::errc() || ptr != t.data() + t.size())
      error(std::string(field) + ": expected a number, got '" + std::string(t) + "'");
    if constexpr (std::is_floating_point_v<T>)
      if (!std::isfinite(value)) error(std::string(field) + ": not a finite number ('" + std::string(t) + "')");
    return value;
  }

 private:
  std::string file_;
  std::size_t line_no_;
  std::vector<std::string_view> tokens_;
};

// Calls handle(fields) for every line that is not blank or a comment; `keep_blank` passes blank lines too
// (images.txt may have an empty observation line).
template <typename Handle>
void for_each_line(const std::filesystem::path& path, bool keep_blank, Handle handle) {
  open_input(path.string(), "a COLMAP model file");
  std::ifstream in(path);
  if (!in) fail(path.string(), "", "cannot open");
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!line.empty() && line[0] == '#') continue;
    Fields fields(path.string(), line_no, line);
    if (fields.size() == 0 && !keep_blank) continue;
    handle(fields);
  }
}

}  // namespace

ColmapModel read_colmap_text(const std::filesystem::path& dir) {
  ColmapModel model;
  model.source = dir.string();

  for_each_line(dir / "cameras.txt", false, [&](const Fields& f) {
    f.need(4, "CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]");
    const auto id = f.number<std::uint32_t>(0, "CAMERA_ID");
    const std::string name(f.token(1));
    const camera::ModelInfo* info = camera::find_model(name);
    if (!info) f.error("MODEL: unknown camera model '" + name + "'");
    const auto width = f.number<int>(2, "WIDTH");
    const auto height = f.number<int>(3, "HEIGHT");
    if (f.size() != 4u + info->num_params)
      f.error("PARAMS: " + name + " needs " + std::to_string(info->num_params) + " values (" + info->params_info +
              "), got " + std::to_string(f.size() - 4));
    std::vector<double> params;
    for (int i = 0; i < info->num_params; ++i) params.push_back(f.number<double>(4 + i, "PARAMS"));
    try {
      if (!model.cameras.emplace(id, ColmapCamera{id, camera::Camera(info->model, width, height, params)}).second)
        f.error("CAMERA_ID: duplicate camera id " + std::to_string(id));
    } catch (const Error& e) {
      if (std::string(e.what()).rfind((dir / "cameras.txt").string(), 0) == 0) throw;
      f.error(e.what());
    }
  });

  ColmapImage* pending = nullptr;  // an image line is followed by its observation line
  for_each_line(dir / "images.txt", true, [&](const Fields& f) {
    if (pending) {
      if (f.size() % 3 != 0) f.error("POINTS2D: expected (X, Y, POINT3D_ID) triples, got " + std::to_string(f.size()) + " fields");
      pending->points2d.resize(f.size() / 3);
      for (std::size_t i = 0; i < pending->points2d.size(); ++i) {
        auto& p = pending->points2d[i];
        p.xy = {f.number<double>(3 * i, "POINTS2D X"), f.number<double>(3 * i + 1, "POINTS2D Y")};
        const auto id = f.number<std::int64_t>(3 * i + 2, "POINTS2D POINT3D_ID");
        if (id < -1) f.error("POINT3D_ID: must be -1 or a point id, got " + std::to_string(id));
        p.point3d_id = id == -1 ? kNoPoint3D : std::uint64_t(id);
      }
      pending = nullptr;
      return;
    }
    if (f.size() == 0) return;
    f.need(10, "IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME");
    ColmapImage image;
    image.id = f.number<std::uint32_t>(0, "IMAGE_ID");
    image.cam_from_world.rotation = Eigen::Quaterniond(f.number<double>(1, "QW"), f.number<double>(2, "QX"),
                                                       f.number<double>(3, "QY"), f.number<double>(4, "QZ"));
    image.cam_from_world.translation = {f.number<double>(5, "TX"), f.number<double>(6, "TY"), f.number<double>(7, "TZ")};
    if (std::abs(image.cam_from_world.rotation.norm() - 1) > 1e-6) f.error("QW QX QY QZ: not a unit quaternion");
    image.cam_from_world.rotation.normalize();
    image.camera_id = f.number<std::uint32_t>(8, "CAMERA_ID");
    // Names may contain spaces: everything after CAMERA_ID.
    const std::string_view first = f.token(9);
    const std::string_view last = f.token(f.size() - 1);
    image.name = std::string(first.data(), last.data() + last.size() - first.data());
    const auto id = image.id;
    auto [it, inserted] = model.images.emplace(id, std::move(image));
    if (!inserted) f.error("IMAGE_ID: duplicate image id " + std::to_string(id));
    pending = &it->second;
  });
  if (pending) fail((dir / "images.txt").string(), "image " + std::to_string(pending->id), "observation line missing (truncated file)");

  for_each_line(dir / "points3D.txt", false, [&](const Fields& f) {
    f.need(8, "POINT3D_ID X Y Z R G B ERROR TRACK[]");
    ColmapPoint3D point;
    point.id = f.number<std::uint64_t>(0, "POINT3D_ID");
    point.xyz = {f.number<double>(1, "X"), f.number<double>(2, "Y"), f.number<double>(3, "Z")};
    for (int c = 0; c < 3; ++c) {
      const int v = f.number<int>(4 + c, "R G B");
      if (v < 0 || v > 255) f.error("R G B: colour out of 0..255");
      point.rgb[c] = std::uint8_t(v);
    }
    point.error = f.number<double>(7, "ERROR");
    if (!(point.error >= 0 || point.error == kNoColmapError))
      f.error("ERROR: expected a reprojection error >= 0 pixels (or -1, none), got " + shown(point.error));
    if ((f.size() - 8) % 2 != 0) f.error("TRACK: expected (IMAGE_ID, POINT2D_IDX) pairs");
    for (std::size_t i = 8; i < f.size(); i += 2)
      point.track.push_back({f.number<std::uint32_t>(i, "TRACK IMAGE_ID"), f.number<std::uint32_t>(i + 1, "TRACK POINT2D_IDX")});
    const auto id = point.id;
    if (!model.points3d.emplace(id, std::move(point)).second) f.error("POINT3D_ID: duplicate point id " + std::to_string(id));
  });

  check_consistency(model);
  return model;
}

void write_colmap_text(const ColmapModel& model, const std::filesystem::path& dir) {
  auto write = [&](const char* name, auto body) {
    TextOutput out((dir / name).string());
    std::ostream& os = out.stream();
    os << std::setprecision(17);
    body(os);
    out.commit();
  };
  write("cameras.txt", [&](std::ostream& os) {
    os << "# Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n";
    os << "# Number of cameras: " << model.cameras.size() << "\n";
    for (const auto& [id, c] : model.cameras) {
      os << id << ' ' << c.camera.info().name << ' ' << c.camera.width() << ' ' << c.camera.height();
      for (double p : c.camera.params()) os << ' ' << p;
      os << '\n';
    }
  });
  write("images.txt", [&](std::ostream& os) {
    os << "# Image list with two lines of data per image:\n#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
          "#   POINTS2D[] as (X, Y, POINT3D_ID)\n# Number of images: " << model.images.size() << "\n";
    for (const auto& [id, im] : model.images) {
      const auto& q = im.cam_from_world.rotation;
      const auto& t = im.cam_from_world.translation;
      os << id << ' ' << q.w() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z() << ' ' << t.x() << ' ' << t.y() << ' '
         << t.z() << ' ' << im.camera_id << ' ' << im.name << '\n';
      for (std::size_t i = 0; i < im.points2d.size(); ++i) {
        const auto& p = im.points2d[i];
        os << (i ? " " : "") << p.xy.x() << ' ' << p.xy.y() << ' '
           << (p.point3d_id == kNoPoint3D ? std::int64_t(-1) : std::int64_t(p.point3d_id));
      }
      os << '\n';
    }
  });
  write("points3D.txt", [&](std::ostream& os) {
    os << "# 3D point list with one line of data per point:\n"
          "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
          "# Number of points: " << model.points3d.size() << "\n";
    for (const auto& [id, p] : model.points3d) {
      os << id << ' ' << p.xyz.x() << ' ' << p.xyz.y() << ' ' << p.xyz.z() << ' ' << int(p.rgb[0]) << ' '
         << int(p.rgb[1]) << ' ' << int(p.rgb[2]) << ' ' << p.error;
      for (const auto& t : p.track) os << ' ' << t.image_id << ' ' << t.point2d_idx;
      os << '\n';
    }
  });
}

}  // namespace umbra::io
