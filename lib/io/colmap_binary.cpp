#include <cmath>
#include <cstring>
#include <fstream>

#include "core/error.hpp"
#include "core/input_files.hpp"
#include "io/colmap_model.hpp"

namespace umbra::io {

namespace {

// Little-endian reader over a whole file that names the record being read when the file ends early.
class BinaryReader {
 public:
  explicit BinaryReader(const std::filesystem::path& path) : path_(path.string()) {
    open_input(path_, "a COLMAP model file");
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(path_, "", "cannot open");
    data_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }

  template <typename T>
  T read() {
    need(sizeof(T));
    T value;
    std::memcpy(&value, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }

  std::string read_cstring() {
    const std::size_t start = pos_;
    while (pos_ < data_.size() && data_[pos_] != '\0') ++pos_;
    if (pos_ >= data_.size()) fail(path_, record_, "file ends inside a name (no terminating NUL)");
    std::string s(data_.data() + start, pos_ - start);
    ++pos_;
    return s;
  }

  // A count read from the file must fit in what is left of it, so a corrupt count cannot exhaust memory.
  std::uint64_t read_count(std::size_t min_bytes_each, const std::string& what) {
    const auto n = read<std::uint64_t>();
    if (min_bytes_each > 0 && n > remaining() / min_bytes_each)
      fail(path_, record_,
           what + " count " + std::to_string(n) + " does not fit in the " + std::to_string(remaining()) +
               " bytes left in the file (truncated or wrong count)");
    return n;
  }

  std::size_t remaining() const { return data_.size() - pos_; }
  void set_record(std::string record) { record_ = std::move(record); }
  const std::string& path() const { return path_; }
  const std::string& record() const { return record_; }

  void expect_end() {
    if (pos_ != data_.size())
      fail(path_, "", std::to_string(data_.size() - pos_) + " unexpected bytes after the last record (wrong count?)");
  }

 private:
  void need(std::size_t n) {
    if (data_.size() - pos_ < n)
      fail(path_, record_, "file ends early (truncated): needed " + std::to_string(n) + " more bytes at offset " +
                               std::to_string(pos_) + " of " + std::to_string(data_.size()));
  }

  std::string path_;
  std::string record_;
  std::vector<char> data_;
  std::size_t pos_ = 0;
};

Eigen::Vector3d read_vec3(BinaryReader& r) {
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v[i] = r.read<double>();
  return v;
}

void read_cameras(const std::filesystem::path& path, ColmapModel& model) {
  BinaryReader r(path);
  const auto n = r.read_count(4 + 4 + 8 + 8 + 8 * 3, "camera");
  for (std::uint64_t i = 0; i < n; ++i) {
    r.set_record("camera record " + std::to_string(i + 1) + " of " + std::to_string(n));
    const auto id = r.read<std::uint32_t>();
    r.set_record("camera " + std::to_string(id) + " (record " + std::to_string(i + 1) + ")");
    const auto model_id = r.read<std::int32_t>();
    const camera::ModelInfo* info = camera::find_model(model_id);
    if (!info) fail(r.path(), r.record(), "unknown camera model id " + std::to_string(model_id) + " (COLMAP has 0..10)");
    const auto width = r.read<std::uint64_t>();
    const auto height = r.read<std::uint64_t>();
    if (width == 0 || height == 0 || width > (1u << 30) || height > (1u << 30))
      fail(r.path(), r.record(), "image size " + std::to_string(width) + "x" + std::to_string(height) + " is not valid");
    std::vector<double> params(info->num_params);
    for (auto& p : params) p = r.read<double>();
    try {
      camera::Camera cam(info->model, int(width), int(height), params);
      if (!model.cameras.emplace(id, ColmapCamera{id, cam}).second) fail(r.path(), r.record(), "duplicate camera id");
    } catch (const Error& e) {
      if (std::string(e.what()).find(r.path()) == 0) throw;
      fail(r.path(), r.record(), e.what());
    }
  }
  r.expect_end();
}

void read_images(const std::filesystem::path& path, ColmapModel& model) {
  BinaryReader r(path);
  const auto n = r.read_count(4 + 8 * 7 + 4 + 1 + 8, "image");
  for (std::uint64_t i = 0; i < n; ++i) {
    r.set_record("image record " + std::to_string(i + 1) + " of " + std::to_string(n));
    ColmapImage image;
    image.id = r.read<std::uint32_t>();
    r.set_record("image " + std::to_string(image.id) + " (record " + std::to_string(i + 1) + ")");
    double q[4];
    for (double& c : q) c = r.read<double>();
    image.cam_from_world.rotation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    image.cam_from_world.translation = read_vec3(r);
    image.camera_id = r.read<std::uint32_t>();
    image.name = r.read_cstring();
    const auto num_points = r.read_count(8 * 3, "points2D");
    image.points2d.resize(num_points);
    for (auto& p : image.points2d) {
      p.xy.x() = r.read<double>();
      p.xy.y() = r.read<double>();
      p.point3d_id = r.read<std::uint64_t>();
    }
    const double qn = image.cam_from_world.rotation.norm();
    if (!std::isfinite(qn) || std::abs(qn - 1) > 1e-6 || !image.cam_from_world.translation.allFinite())
      fail(r.path(), r.record(), "pose is not a unit quaternion and a finite translation");
    image.cam_from_world.rotation.normalize();
    const auto id = image.id;
    if (!model.images.emplace(id, std::move(image)).second) fail(r.path(), r.record(), "duplicate image id");
  }
  r.expect_end();
}

void read_points(const std::filesystem::path& path, ColmapModel& model) {
  BinaryReader r(path);
  const auto n = r.read_count(8 + 24 + 3 + 8 + 8, "point");
  for (std::uint64_t i = 0; i < n; ++i) {
    r.set_record("point record " + std::to_string(i + 1) + " of " + std::to_string(n));
    ColmapPoint3D point;
    point.id = r.read<std::uint64_t>();
    r.set_record("point3D " + std::to_string(point.id) + " (record " + std::to_string(i + 1) + ")");
    point.xyz = read_vec3(r);
    for (auto& c : point.rgb) c = r.read<std::uint8_t>();
    point.error = r.read<double>();
    const auto track_length = r.read_count(8, "track");
    point.track.resize(track_length);
    for (auto& t : point.track) {
      t.image_id = r.read<std::uint32_t>();
      t.point2d_idx = r.read<std::uint32_t>();
    }
    if (!point.xyz.allFinite()) fail(r.path(), r.record(), "position is not finite");
    if (!(point.error >= 0 || point.error == kNoColmapError))
      fail(r.path(), r.record(), "error: expected a reprojection error >= 0 pixels (or -1, none), got " + shown(point.error));
    const auto id = point.id;
    if (!model.points3d.emplace(id, std::move(point)).second) fail(r.path(), r.record(), "duplicate point3D id");
  }
  r.expect_end();
}

}  // namespace

ColmapModel read_colmap_binary(const std::filesystem::path& dir) {
  ColmapModel model;
  model.source = dir.string();
  read_cameras(dir / "cameras.bin", model);
  read_images(dir / "images.bin", model);
  read_points(dir / "points3D.bin", model);
  check_consistency(model);
  return model;
}

}  // namespace umbra::io
