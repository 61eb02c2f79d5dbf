// The mesh importer (header check, CGAL's soup readers, OpenMesh for PLY object ids): the first byte picks the
// format, the rest is the file.
#include "core/error.hpp"
#include "fuzz_input.hpp"
#include "mesh/mesh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* const kExtensions[] = {".ply", ".obj", ".off", ".stl"};
  const std::string path = umbra::fuzz::write_file(std::string("mesh") + kExtensions[data[0] % 4], data + 1, size - 1);
  try {
    umbra::mesh::read_mesh(path);
  } catch (const umbra::Error&) {
  }
  return 0;
}
