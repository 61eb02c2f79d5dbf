#include <catch2/catch.hpp>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "io/colmap_model.hpp"
#include "io/reprojection.hpp"
#include "io/views.hpp"
#include "test_data.hpp"

using namespace umbra;
namespace fs = std::filesystem;

namespace {

std::string views_text(const io::ColmapModel& model) {
  std::ostringstream out;
  io::write_views(out, io::views_from_colmap(model, "images"));
  return out.str();
}

void copy_model(const fs::path& from, const fs::path& to) {
  fs::create_directories(to);
  for (const auto& e : fs::directory_iterator(from)) fs::copy_file(e.path(), to / e.path().filename());
  for (const auto& e : fs::directory_iterator(to)) fs::permissions(e.path(), fs::perms::owner_write, fs::perm_options::add);
}

void truncate_file(const fs::path& p, std::uintmax_t size) { fs::resize_file(p, size); }

}  // namespace

TEST_CASE("Sceaux: umbra's cameras reproduce COLMAP's reprojection errors, binary and text", "[io][real]") {
  REQUIRE_DATA("sceaux/colmap/sparse/cameras.bin");
  const auto binary = io::read_colmap_model(data_path("sceaux/colmap/sparse"));
  const auto text = io::read_colmap_model(data_path("sceaux/colmap/text"));
  CHECK(binary.cameras.size() == 1);
  CHECK(binary.images.size() == 11);
  CHECK(binary.points3d.size() == 8045);
  CHECK(views_text(binary) == views_text(text));  // identical views, bit for bit
  for (const auto* model : {&binary, &text}) {
    const auto report = io::reproject_model(*model);
    CHECK(report.observations == 38443);
    CHECK(report.failed_projections == 0);
    // `colmap model_analyzer` prints "Mean reprojection error: 0.520828px" for this model.
    CHECK(std::abs(report.mean_over_points_px - 0.520828) < 5e-7);
    CHECK(report.max_difference_px < 1e-6);
  }
}

TEST_CASE("sample-style text model round trips through the writer exactly", "[io]") {
  io::ColmapModel model;
  model.cameras.emplace(3, io::ColmapCamera{3, camera::Camera(camera::Model::FullOpenCV, 640, 480,
                                                              {500.1, 501.2, 320.3, 240.4, -0.1, 0.01, 1e-3, -1e-3, 1e-4, 0.02, 1e-3, 1e-5})});
  io::ColmapImage image{7, {}, 3, "a name with spaces.png", {}};
  image.cam_from_world.rotation = Eigen::Quaterniond(0.9, 0.1, -0.3, 0.2).normalized();
  image.cam_from_world.translation = {1.0 / 3, -2.0 / 7, 12345.678901234567};
  image.points2d = {{{10.25, 20.5}, 1}, {{11.125, 3.0}, io::kNoPoint3D}};
  model.images.emplace(7, image);
  io::ColmapImage other{8, image.cam_from_world, 3, "b.png", {{{1, 2}, 1}}};
  model.images.emplace(8, other);
  model.points3d.emplace(1, io::ColmapPoint3D{1, {0.1, 0.2, 0.3}, {1, 2, 3}, 0.25, {{7, 0}, {8, 0}}});
  const auto dir = scratch_dir("colmap_roundtrip");
  model.source = dir.string();
  io::write_colmap_text(model, dir);
  const auto back = io::read_colmap_text(dir);
  CHECK(views_text(back) == views_text(model));
  CHECK(back.images.at(7).name == "a name with spaces.png");
  CHECK(back.images.at(7).points2d[1].point3d_id == io::kNoPoint3D);
  CHECK(back.points3d.at(1).error == 0.25);
}

TEST_CASE("bad COLMAP input: clear errors naming the file and the record", "[io][real]") {
  REQUIRE_DATA("sceaux/colmap/sparse/cameras.bin");
  const fs::path original_bin = data_path("sceaux/colmap/sparse");
  const fs::path original_txt = data_path("sceaux/colmap/text");

  SECTION("truncated binary files") {
    for (const char* name : {"cameras.bin", "images.bin", "points3D.bin"}) {
      INFO(name);
      const auto dir = scratch_dir("colmap_truncated");
      copy_model(original_bin, dir);
      truncate_file(dir / name, fs::file_size(dir / name) - 5);
      CHECK_THROWS_WITH(io::read_colmap_model(dir), Catch::Contains(name) && Catch::Contains("truncated"));
    }
  }
  SECTION("a count larger than the file") {
    const auto dir = scratch_dir("colmap_count");
    copy_model(original_bin, dir);
    std::fstream f(dir / "points3D.bin", std::ios::in | std::ios::out | std::ios::binary);
    const std::uint64_t huge = 1ull << 40;
    f.write(reinterpret_cast<const char*>(&huge), 8);
    f.close();
    CHECK_THROWS_WITH(io::read_colmap_model(dir), Catch::Contains("points3D.bin") && Catch::Contains("count"));
  }
  SECTION("unknown model id") {
    const auto dir = scratch_dir("colmap_model_id");
    copy_model(original_bin, dir);
    std::fstream f(dir / "cameras.bin", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(8 + 4);
    const std::int32_t bad = 42;
    f.write(reinterpret_cast<const char*>(&bad), 4);
    f.close();
    CHECK_THROWS_WITH(io::read_colmap_model(dir), Catch::Contains("cameras.bin") && Catch::Contains("camera 1") &&
                                                      Catch::Contains("unknown camera model id 42"));
  }
  SECTION("NaN parameter in text") {
    const auto dir = scratch_dir("colmap_nan");
    copy_model(original_txt, dir);
    std::ofstream(dir / "cameras.txt") << "1 OPENCV 2832 2128 nan 3013 1416 1064 0 0 0 0\n";
    CHECK_THROWS_WITH(io::read_colmap_model(dir), Catch::Contains("cameras.txt:1") && Catch::Contains("PARAMS"));
  }
  SECTION("wrong parameter count in text") {
    const auto dir = scratch_dir("colmap_params");
    copy_model(original_txt, dir);
    std::ofstream(dir / "cameras.txt") << "# comment\n1 OPENCV 2832 2128 1 2 3 4 5 6 7\n";
    CHECK_THROWS_WITH(io::read_colmap_model(dir), Catch::Contains("cameras.txt:2") && Catch::Contains("OPENCV needs 8 values"));
  }
  SECTION("a track that references an image that does not exist") {
    const auto dir = scratch_dir("colmap_track");
    copy_model(original_txt, dir);
    std::ofstream(dir / "points3D.txt", std::ios::app) << "999999 0 0 0 1 1 1 0.5 77 0 1 0\n";
    CHECK_THROWS_WITH(io::read_colmap_model(dir), Catch::Contains("point3D 999999") && Catch::Contains("image 77"));
  }
  SECTION("an image whose camera does not exist") {
    const auto dir = scratch_dir("colmap_camera_ref");
    copy_model(original_txt, dir);
    std::ofstream(dir / "cameras.txt") << "5 PINHOLE 2832 2128 2000 2000 1416 1064\n";
    CHECK_THROWS_WITH(io::read_colmap_model(dir), Catch::Contains("CAMERA_ID 1 does not exist"));
  }
  SECTION("not a model at all") {
    CHECK_THROWS_WITH(io::read_colmap_model(scratch_dir("colmap_empty")), Catch::Contains("not a COLMAP sparse model"));
  }
}

TEST_CASE("views file: round trip and errors with line numbers", "[io]") {
  const auto dir = scratch_dir("views");
  const io::View view{"v.png", "images/v.png", camera::Camera(camera::Model::OpenCVFisheye, 100, 80, {50, 51, 50, 40, 0.1, 0.01, 0.001, 0.0001}),
                      {Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5), {1e6, 2e6, 3.5}}, std::nullopt, {0, 0},
                      std::string("2013-02-08T08:36:09.1Z"), std::nullopt};
  {
    std::ofstream out(dir / "views.jsonl");
    io::View second = view;
    second.name = "sub/w.png";
    io::write_views(out, {second, view});
  }
  const auto back = io::read_views((dir / "views.jsonl").string());
  REQUIRE(back.size() == 2);
  io::View beside = view;  // a relative image path is the views file's
  beside.image = (dir / "images/v.png").lexically_normal().string();
  CHECK(io::view_to_json(back[1]) == io::view_to_json(beside));
  CHECK(back[0].name == "sub/w.png");

  std::ofstream(dir / "bad.jsonl") << io::view_to_json(view).dump() << "\n"
                                   << R"({"name":"x","camera":{"model":"OPENCV","width":10,"height":10,"params":[1,2,3,4,5,6,7]},"cam_from_world":{"rotation":[1,0,0,0],"translation":[0,0,0]}})"
                                   << "\n";
  CHECK_THROWS_WITH(io::read_views((dir / "bad.jsonl").string()),
                    Catch::Contains("bad.jsonl:2") && Catch::Contains("camera.params") && Catch::Contains("OPENCV needs 8 values (fx, fy, cx, cy, k1, k2, p1, p2), got 7"));
  std::ofstream(dir / "bad2.jsonl") << "{not json\n";
  CHECK_THROWS_WITH(io::read_views((dir / "bad2.jsonl").string()), Catch::Contains("bad2.jsonl:1") && Catch::Contains("JSON"));
  // A size past 2^32 is refused, not wrapped (2^32 + 640 would read as 640).
  auto wrapped = io::view_to_json(view);
  wrapped["camera"]["width"] = (1ULL << 32) + 640;
  std::ofstream(dir / "wrap.jsonl") << wrapped.dump() << "\n";
  CHECK_THROWS_WITH(io::read_views((dir / "wrap.jsonl").string()),
                    Catch::Contains("wrap.jsonl:1") && Catch::Contains("camera.width: expected a positive integer up to 1048576"));
}
