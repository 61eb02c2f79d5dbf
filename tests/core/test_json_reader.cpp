// JSON inputs: type errors located at file, record and field; keys nobody reads are reported.
#include <catch2/catch.hpp>

#include "core/json_reader.hpp"

using namespace umbra;

TEST_CASE("JsonRecord locates type errors and reports unread keys", "[core]") {
  const nlohmann::json j = {{"name", "v"}, {"utc_time", 12}, {"size", {1, 2}}, {"camera", {{"model", "PINHOLE"}, {"widht", 3}}},
                            {"utc_tme", "2010-10-12T12:43:07Z"}};
  JsonRecord r(j, "views.jsonl:3");
  CHECK(r.string("name") == "v");
  CHECK_THROWS_WITH(r.string("utc_time"), "views.jsonl:3: utc_time: expected a string, got 12");
  CHECK_THROWS_WITH(r.vector3("size"), Catch::Contains("size: expected 3 values, got 2"));
  CHECK_THROWS_WITH(r.number("missing"), "views.jsonl:3: missing: missing");
  JsonRecord camera = r.object("camera");
  CHECK(camera.string("model") == "PINHOLE");
  CHECK_THROWS_WITH(camera.positive_int("width"), "views.jsonl:3: camera.width: missing");
  CHECK(camera.unread_keys() == std::vector<std::string>{"camera.widht"});
  CHECK(r.unread_keys() == std::vector<std::string>{"utc_tme"});
  CHECK(r.number_or("absent", 2.5) == 2.5);
  CHECK_THROWS_WITH(JsonRecord(nlohmann::json::array(), "f.json"), Catch::Contains("f.json: expected a JSON object"));
}
