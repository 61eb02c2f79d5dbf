// The hostile-input suite's library side (tests/extreme/test_hostile_inputs.sh runs the tools): binary COLMAP
// records, RPC files and tags, the ray caster and the output claims, each fed what it must refuse or survive.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <csignal>
#include <fstream>

#include "camera/rpc.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/output_names.hpp"
#include "geo/geotiff.hpp"
#include "io/colmap_model.hpp"
#include "io/views.hpp"
#include "raycast/scene.hpp"
#include "sun/sun.hpp"
#include "test_data.hpp"

using namespace umbra;
namespace fs = std::filesystem;

namespace {

void copy_model(const fs::path& from, const fs::path& to) {
  for (const auto& e : fs::directory_iterator(from)) fs::copy_file(e.path(), to / e.path().filename());
  for (const auto& e : fs::directory_iterator(to)) fs::permissions(e.path(), fs::perms::owner_write, fs::perm_options::add);
}

void overwrite_double(const fs::path& file, std::streamoff offset, double value) {
  std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(offset);
  f.write(reinterpret_cast<const char*>(&value), sizeof value);
}

camera::RpcCoefficients square_rpc() {  // column = longitude, row = -latitude over a 0.01-degree square
  camera::RpcCoefficients r;
  r.line_off = r.samp_off = r.line_scale = r.samp_scale = 500;
  r.lat_off = 30, r.lon_off = 31, r.lat_scale = r.lon_scale = 0.005, r.height_scale = 100;
  r.line_num[2] = -1, r.samp_num[1] = 1, r.line_den[0] = r.samp_den[0] = 1;
  return r;
}

}  // namespace

TEST_CASE("binary COLMAP: a point error of NaN or -5 and a camera 1e19 m away are refused, named", "[extreme][real]") {
  REQUIRE_DATA("sceaux/colmap/sparse/points3D.bin");
  // points3D.bin: count (8), then id (8), xyz (24), rgb (3), error (8) for the first point.
  for (const double error : {std::nan(""), -5.0}) {
    INFO(error);
    const auto dir = scratch_dir("hostile_point_error");
    copy_model(data_path("sceaux/colmap/sparse"), dir);
    overwrite_double(dir / "points3D.bin", 8 + 8 + 24 + 3, error);
    CHECK_THROWS_WITH(io::read_colmap_model(dir), Catch::Contains("points3D.bin") && Catch::Contains("reprojection error"));
  }
  // images.bin: count (8), then id (4), qvec (32), tvec (24) for the first image: TZ at 8 + 4 + 32 + 16.
  const auto dir = scratch_dir("hostile_far_camera");
  copy_model(data_path("sceaux/colmap/sparse"), dir);
  overwrite_double(dir / "images.bin", 8 + 4 + 32 + 16, 1e19);
  const auto model = io::read_colmap_model(dir);  // a finite pose: the reader takes it, the views refuse it
  CHECK_THROWS_WITH(io::views_from_colmap(model, ""), Catch::Contains("image") && Catch::Contains("camera centre is 1e+19 m"));
}

TEST_CASE("RPC: zero denominators and scales beyond the Earth are refused in every form", "[extreme]") {
  CHECK_NOTHROW(camera::check_rpc(square_rpc(), "square"));
  auto zero_den = square_rpc();
  zero_den.line_den.fill(0);
  CHECK_THROWS_WITH(camera::check_rpc(zero_den, "f"), Catch::Contains("line_den"));
  auto huge = square_rpc();
  huge.lat_scale = 1e300;
  CHECK_THROWS_WITH(camera::check_rpc(huge, "f"), Catch::Contains("lat_scale") && Catch::Contains("1e+300"));
  auto nan_term = square_rpc();
  nan_term.samp_num[7] = NAN;
  CHECK_THROWS_WITH(camera::check_rpc(nan_term, "f"), Catch::Contains("samp_num"));

  const auto dir = scratch_dir("hostile_rpc");
  // The TIFF tag: written by umbra's own writer, refused when read back.
  const std::string tiff = (dir / "zero-den.tif").string();
  geo::write_rpc_tiff(tiff, Image<float>(4, 4, 1, 0.f), zero_den, NAN);
  CHECK_THROWS_WITH(geo::read_tiff_rpc(tiff), Catch::Contains("zero-den.tif") && Catch::Contains("line_den"));
  // An OSSIM keyword list with lat_scale 1e300.
  std::ofstream geom(dir / "huge.geom");
  geom << "type: ossimRpcModel\npolynomial_format: B\n";
  const auto r = square_rpc();
  const std::pair<const char*, double> scalars[] = {
      {"line_off", r.line_off}, {"line_scale", r.line_scale}, {"samp_off", r.samp_off}, {"samp_scale", r.samp_scale},
      {"lat_off", r.lat_off}, {"lat_scale", 1e300}, {"long_off", r.lon_off}, {"long_scale", r.lon_scale},
      {"height_off", r.height_off}, {"height_scale", r.height_scale}};
  for (const auto& [key, v] : scalars) geom << key << ": " << v << "\n";
  for (const auto& [name, c] : {std::pair<const char*, const std::array<double, 20>*>{"line_num", &r.line_num},
                                {"line_den", &r.line_den}, {"samp_num", &r.samp_num}, {"samp_den", &r.samp_den}})
    for (int i = 0; i < 20; ++i) geom << name << "_coeff_" << (i < 10 ? "0" : "") << i << ": " << (*c)[std::size_t(i)] << "\n";
  geom.close();
  CHECK_THROWS_WITH(camera::read_ossim_geom((dir / "huge.geom").string()),
                    Catch::Contains("huge.geom") && Catch::Contains("lat_scale"));
}

TEST_CASE("the ray caster: rays from 1e19 m or with a NaN direction miss instead of aborting", "[extreme]") {
  mesh::TriangleMesh triangle;
  triangle.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  triangle.faces = {{0, 1, 2}};
  triangle.object_ids = {0};
  triangle.source_faces = {0};
  const raycast::Scene scene(triangle);
  CHECK(scene.intersect({0.2, 0.2, 5}, {0, 0, -1}).has_value());
  CHECK_FALSE(scene.intersect({0.2, 0.2, 1e19}, {0, 0, -1}).has_value());
  CHECK_FALSE(scene.intersect({0.2, 0.2, 5}, {NAN, 0, -1}).has_value());
  std::array<Eigen::Vector3d, 16> origins, directions;
  std::array<bool, 16> valid;
  std::array<std::optional<raycast::Hit>, 16> hits;
  for (int i = 0; i < 16; ++i) {
    origins[std::size_t(i)] = {0.2, 0.2, i % 2 ? 1e19 : 5.0};
    directions[std::size_t(i)] = {0, 0, -1};
    valid[std::size_t(i)] = true;
  }
  scene.intersect16(origins, directions, valid, hits);
  for (int i = 0; i < 16; ++i) CHECK(hits[std::size_t(i)].has_value() == (i % 2 == 0));
}

TEST_CASE("output claims: the same file reached by two spellings is one name", "[extreme]") {
  OutputNames names;
  names.claim("out/a/b.png", "view 'a/b.png'");
  CHECK_THROWS_WITH(names.claim("out/./a/../a/b.png", "view 'other'"),
                    Catch::Contains("written twice") && Catch::Contains("view 'a/b.png'") && Catch::Contains("view 'other'"));
  CHECK_NOTHROW(names.claim("out/a/c.png", "view 'a/c.png'"));
}

TEST_CASE("a signal in the middle of a write removes the temporary and ends the process as the signal says", "[extreme][fork]") {
  const auto dir = scratch_dir("hostile_signal");
  const fs::path target = dir / "half.txt";
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    remove_temporaries_on_signals();
    AtomicFile file(target);
    std::ofstream(file.temp_path()) << "half of it";
    std::raise(SIGTERM);
    _exit(0);  // not reached
  }
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  CHECK(WIFSIGNALED(status));
  CHECK(WTERMSIG(status) == SIGTERM);
  CHECK(fs::is_empty(dir));
}

TEST_CASE("time strings: leap seconds only where they were, no length blows the stack", "[extreme]") {
  CHECK(sun::parse_time("2016-12-31T23:59:60Z").second == Approx(60));
  CHECK(sun::parse_time("2017-01-01T00:59:60.25+01:00").text() == "2016-12-31T23:59:60.250Z");
  CHECK_THROWS_WITH(sun::parse_time("2016-06-30T12:00:60Z"), Catch::Contains("second 60"));
  CHECK_THROWS_WITH(sun::parse_time("2016-06-30T23:59:60Z"), Catch::Contains("this day has none"));
  CHECK_THROWS_WITH(sun::parse_time("2020-01-01T12:00:00." + std::string(100000, '1') + "Z"), Catch::Contains("longer than 64"));
  CHECK_THROWS_WITH(sun::parse_time("2020-01-01T12:00:00"), Catch::Contains("time zone"));
  CHECK_THROWS_WITH(sun::parse_time("2020-01-01T12:00:00Z junk"), Catch::Contains("after the time zone"));
  CHECK(sun::parse_time(" 2003-10-17 12:30:30-07:00 ").text() == "2003-10-17T19:30:30.000Z");
  CHECK(sun::parse_time("2003:10:17 23:30:30 -0700").text() == "2003-10-18T06:30:30.000Z");
}
