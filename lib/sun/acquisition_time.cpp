#include "sun/acquisition_time.hpp"

#include <array>
#include <regex>

#include "core/error.hpp"
#include "sun/sun.hpp"

namespace umbra::sun {

namespace {

const std::string* field(const std::map<std::string, std::string>& metadata, const char* name) {
  const auto it = metadata.find(name);
  return it == metadata.end() ? nullptr : &it->second;
}

// Validated as a time (parse_time), or an error naming the field.
AcquisitionTime checked(const std::string& utc, const std::string& source, const std::string& where) {
  try {
    parse_time(utc);
  } catch (const Error& e) {
    fail(where, source, std::string("not an acquisition time: ") + e.what());
  }
  return {utc, source};
}

std::string with_zone(const std::string& time) {
  static const std::regex zoned(R"(.*(Z|[+-]\d\d:?\d\d)$)");
  return std::regex_match(time, zoned) ? time : time + "Z";
}

std::optional<AcquisitionTime> from_dataset_id(const std::string& id, const std::string& source, const std::string& where) {
  std::smatch m;
  // Airbus: DS_PHR1B_YYYYMMDDHHMMSS[t]_...
  static const std::regex airbus(R"(DS_[A-Z0-9]+_(\d{4})(\d{2})(\d{2})(\d{2})(\d{2})(\d{2})(\d?)_)");
  if (std::regex_search(id, m, airbus)) {
    const std::string tenths = m[7].length() ? "." + m[7].str() : "";
    return checked(m[1].str() + "-" + m[2].str() + "-" + m[3].str() + "T" + m[4].str() + ":" + m[5].str() + ":" +
                       m[6].str() + tenths + "Z", source, where);
  }
  // Maxar / DigitalGlobe: YYMONDDHHMMSS-P1BS-...
  static const std::regex maxar(R"((?:^|[^0-9A-Z])(\d{2})(JAN|FEB|MAR|APR|MAY|JUN|JUL|AUG|SEP|OCT|NOV|DEC)(\d{2})(\d{2})(\d{2})(\d{2})-[A-Z0-9]{4}-)");
  if (std::regex_search(id, m, maxar)) {
    static const std::array<std::string, 12> months{"JAN", "FEB", "MAR", "APR", "MAY", "JUN",
                                                    "JUL", "AUG", "SEP", "OCT", "NOV", "DEC"};
    int month = 1;
    while (months[std::size_t(month - 1)] != m[2].str()) ++month;
    char date[16];
    std::snprintf(date, sizeof date, "20%s-%02d-%s", m[1].str().c_str(), month, m[3].str().c_str());
    return checked(std::string(date) + "T" + m[4].str() + ":" + m[5].str() + ":" + m[6].str() + "Z", source, where);
  }
  return std::nullopt;
}

}  // namespace

std::optional<AcquisitionTime> acquisition_time(const std::map<std::string, std::string>& metadata,
                                                const std::string& file_name, const std::string& where) {
  const std::string* date = field(metadata, "IMAGING_DATE");
  const std::string* time = field(metadata, "IMAGING_TIME");
  if (date && time) return checked(*date + "T" + with_zone(*time), "GDAL metadata IMAGING_DATE + IMAGING_TIME", where);
  for (const char* name : {"ACQUISITIONDATETIME", "ACQUISITION_DATETIME"})
    if (const std::string* both = field(metadata, name)) {
      std::string iso = *both;
      if (iso.size() > 10 && iso[10] == ' ') iso[10] = 'T';
      return checked(with_zone(iso), std::string("GDAL metadata ") + name, where);
    }
  for (const char* name : {"DATASET_NAME", "DATASET_ID"})
    if (const std::string* id = field(metadata, name))
      if (auto t = from_dataset_id(*id, std::string("dataset id ") + name, where)) return t;
  // A dataset id inside another item: GDAL's JPEG2000 GML box (gml.root-instance) of a Pleiades or SPOT crop
  // names its coverage COVERAGE_DS_PHR1B_..., and nothing else there states the time.
  for (const auto& [name, value] : metadata)
    if (auto t = from_dataset_id(value, "dataset id in GDAL metadata " + name, where)) return t;
  return from_dataset_id(file_name, "file name", where);
}

}  // namespace umbra::sun
