#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/views.hpp"
#include "test_data.hpp"

using namespace umbra;
namespace fs = std::filesystem;

namespace {

io::View virtual_view(const std::string& name, const std::string& image) {
  io::View v;
  v.name = name;
  v.image = image;
  v.camera = camera::Camera(camera::Model::Pinhole, 64, 48, {50, 50, 32, 24});
  return v;
}

// Runs `body` with the current folder set to `dir`, then restores it.
template <typename Body>
void in_folder(const fs::path& dir, Body body) {
  const fs::path before = fs::current_path();
  fs::current_path(dir);
  try {
    body();
  } catch (...) {
    fs::current_path(before);
    throw;
  }
  fs::current_path(before);
}

}  // namespace

TEST_CASE("views files hold image paths relative to themselves and read from anywhere", "[io]") {
  const auto root = scratch_dir("view_paths");
  fs::create_directories(root / "photos");
  fs::create_directories(root / "out" / "sub");
  std::ofstream(root / "photos" / "a.png") << "x";
  std::ofstream(root / "photos" / "b.png") << "x";
  const std::string absolute = (root / "photos" / "b.png").string();
  in_folder(root, [&] {
    std::ofstream file("out/sub/views.jsonl");
    io::write_views(file, {virtual_view("a", "photos/a.png"), virtual_view("b", absolute), virtual_view("c", "")},
                    "out/sub/views.jsonl");
  });
  std::ifstream written(root / "out" / "sub" / "views.jsonl");
  std::stringstream text;
  text << written.rdbuf();
  CHECK_THAT(text.str(), Catch::Contains("\"image\":\"../../photos/a.png\""));
  CHECK_THAT(text.str(), Catch::Contains("\"image\":\"" + absolute + "\""));  // absolute paths stay absolute
  // From another folder the paths still lead to the photos.
  in_folder(root / "out", [&] {
    const auto views = io::read_views("sub/views.jsonl");
    CHECK(fs::equivalent(views[0].image, root / "photos" / "a.png"));
    CHECK(views[1].image == absolute);
    CHECK(views[2].image.empty());
  });
  // Stdout keeps what it was given: a pipe has no folder.
  std::ostringstream piped;
  io::write_views(piped, {virtual_view("a", "photos/a.png")});
  CHECK_THAT(piped.str(), Catch::Contains("\"image\":\"photos/a.png\""));
}

TEST_CASE("views files written before: paths relative to where the tool ran still read", "[io]") {
  const auto root = scratch_dir("view_paths_old");
  fs::create_directories(root / "photos");
  fs::create_directories(root / "out");
  std::ofstream(root / "photos" / "a.png") << "x";
  in_folder(root, [&] {
    std::ofstream file("out/views.jsonl");
    io::write_views(file, {virtual_view("a", "photos/a.png")});  // the old way: as given
    file.close();
    const auto views = io::read_views("out/views.jsonl");
    CHECK(views[0].image == "photos/a.png");  // out/photos/a.png does not exist; photos/a.png does
  });
}
