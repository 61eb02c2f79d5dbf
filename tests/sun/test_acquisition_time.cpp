#include <catch2/catch.hpp>

#include "geo/geotiff.hpp"
#include "sun/acquisition_time.hpp"
#include "test_data.hpp"

using namespace umbra;

TEST_CASE("acquisition times from product metadata and dataset ids", "[sun]") {
  const auto dimap = sun::acquisition_time({{"IMAGING_DATE", "2013-02-08"}, {"IMAGING_TIME", "08:36:09.1Z"}}, "x.tif", "x.tif");
  REQUIRE(dimap);
  CHECK(dimap->utc == "2013-02-08T08:36:09.1Z");
  CHECK_THAT(dimap->source, Catch::Contains("IMAGING_TIME"));
  // DIMAP times are UTC with or without the Z; GDAL's IMAGERY domain writes a space.
  CHECK(sun::acquisition_time({{"IMAGING_DATE", "2013-02-08"}, {"IMAGING_TIME", "08:36:09"}}, "", "")->utc ==
        "2013-02-08T08:36:09Z");
  CHECK(sun::acquisition_time({{"ACQUISITIONDATETIME", "2014-05-21 08:36:21"}}, "", "")->utc == "2014-05-21T08:36:21Z");
  // Dataset ids and file names.
  const auto airbus = sun::acquisition_time({{"DATASET_NAME", "DS_PHR1B_201302080836091_FR1_PX_E031N29_0913_01728"}}, "", "");
  REQUIRE(airbus);
  CHECK(airbus->utc == "2013-02-08T08:36:09.1Z");
  const auto maxar = sun::acquisition_time({}, "13FEB08083609-P1BS-055162331010_01_P001.TIF", "");
  REQUIRE(maxar);
  CHECK(maxar->utc == "2013-02-08T08:36:09Z");
  CHECK(maxar->source == "file name");
  // Nothing to go on, or a date without its time: no time.
  CHECK_FALSE(sun::acquisition_time({{"IMAGING_DATE", "2013-02-08"}}, "img1.tif", ""));
  CHECK_FALSE(sun::acquisition_time({}, "scene_2013.tif", ""));
  // A field that is there but wrong is an error naming the file and the field.
  CHECK_THROWS_WITH(sun::acquisition_time({{"IMAGING_DATE", "2013-13-08"}, {"IMAGING_TIME", "08:36:09Z"}}, "", "p.tif"),
                    Catch::Contains("p.tif") && Catch::Contains("IMAGING_DATE"));
}

TEST_CASE("Giza: the Pleiades crops carry their acquisition times in GDAL's metadata", "[sun][data]") {
  REQUIRE_DATA("giza/img1.tif");
  const auto one = sun::acquisition_time(geo::read_gdal_metadata(data_path("giza/img1.tif")), "img1.tif", "img1.tif");
  const auto two = sun::acquisition_time(geo::read_gdal_metadata(data_path("giza/img2.tif")), "img2.tif", "img2.tif");
  REQUIRE(one);
  REQUIRE(two);
  CHECK(one->utc == "2013-02-08T08:36:09.1Z");  // as the data's README says
  CHECK(two->utc == "2013-02-08T08:36:01.3Z");  // "a few seconds earlier in the same pass"
  CHECK(geo::read_gdal_metadata(data_path("giza/img1.tif")).at("MISSION") == "PHR");
}

TEST_CASE("s2p-pair: a crop states its time only in the dataset id of its GML coverage", "[sun][data]") {
  REQUIRE_DATA("s2p-pair/img_01.tif");
  const auto metadata = geo::read_gdal_metadata(data_path("s2p-pair/img_01.tif"));
  REQUIRE(metadata.count("gml.root-instance"));
  const auto t = sun::acquisition_time(metadata, "img_01.tif", "img_01.tif");
  REQUIRE(t);
  // COVERAGE_DS_PHR1B_201306290637144_FR1_PX_E055S22_0919_01724 in the GML (gdalinfo shows it).
  CHECK(t->utc == "2013-06-29T06:37:14.4Z");
  CHECK(t->source == "dataset id in GDAL metadata gml.root-instance");
  // Named fields win over an id found elsewhere.
  auto named = metadata;
  named["IMAGING_DATE"] = "2013-06-29";
  named["IMAGING_TIME"] = "06:37:20Z";
  CHECK(sun::acquisition_time(named, "img_01.tif", "img_01.tif")->utc == "2013-06-29T06:37:20Z");
}
