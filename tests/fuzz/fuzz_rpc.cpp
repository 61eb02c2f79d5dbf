// RPC cameras as products carry them: the first byte picks an OSSIM keyword list or a TIFF (its RPC tag and
// its georeference, through libtiff and libgeotiff).
#include "camera/rpc.hpp"
#include "core/error.hpp"
#include "fuzz_input.hpp"
#include "geo/geotiff.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  try {
    if (data[0] & 1) {
      umbra::camera::read_ossim_geom(umbra::fuzz::write_file("rpc.geom", data + 1, size - 1));
    } else {
      const std::string path = umbra::fuzz::write_file("rpc.tif", data + 1, size - 1);
      umbra::geo::read_tiff_rpc(path);
    }
  } catch (const umbra::Error&) {
  }
  return 0;
}
