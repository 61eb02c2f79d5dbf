#pragma once
// When an image was taken, from what its product says: the sun of a view follows from it.
#include <map>
#include <optional>
#include <string>

namespace umbra::sun {

struct AcquisitionTime {
  std::string utc;     // ISO 8601 with the zone, as views files hold it
  std::string source;  // where it was read ("GDAL metadata IMAGING_DATE + IMAGING_TIME", "dataset id ...")
};

// In this order: IMAGING_DATE with IMAGING_TIME (DIMAP products: Pleiades, SPOT; UTC), ACQUISITIONDATETIME or
// ACQUISITION_DATETIME (GDAL's IMAGERY domain; UTC), then a time in a dataset id: DATASET_NAME or the file name,
// as Airbus (DS_PHR1B_201302080836091_...) or Maxar (13FEB08083609-P1BS-...) name them. Nothing when none
// gives a time of day; a field that is there but malformed is an error naming `where` and the field.
std::optional<AcquisitionTime> acquisition_time(const std::map<std::string, std::string>& metadata,
                                                const std::string& file_name, const std::string& where);

}  // namespace umbra::sun
