#include <cstring>
#include <fstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "mesh/mesh.hpp"

namespace umbra::mesh {

namespace {

template <typename T>
void put(std::ostream& out, T value) {
  static_assert(std::is_trivially_copyable_v<T>);
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.write(bytes, sizeof(T));
}

bool little_endian() {
  const std::uint16_t one = 1;
  unsigned char first;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

}  // namespace

// Written here rather than through OpenMesh because OpenMesh 9's PLY writer stores positions as float, which
// loses centimetres at UTM and metres at ECEF magnitudes; the format itself is a header and packed records
// (OpenMesh reads it back).
void write_ply(const std::string& path, const TriangleMesh& mesh) {
  mesh.validate(path);
  // Every reader refuses a mesh without faces (read_mesh, the ray caster): it is not written either.
  if (mesh.faces.empty()) fail(path, "", "refusing to write a mesh without faces");
  AtomicFile file(path);
  {
    std::ofstream out(file.temp_path(), std::ios::binary);
    if (!out) fail(path, "", "cannot open for writing" + system_reason());
    out << "ply\nformat " << (little_endian() ? "binary_little_endian" : "binary_big_endian") << " 1.0\n"
        << "comment written by umbra\n"
        << "element vertex " << mesh.vertices.size() << "\n"
        << "property double x\nproperty double y\nproperty double z\n"
        << "element face " << mesh.faces.size() << "\n"
        << "property list uchar int vertex_indices\nproperty int object_id\nproperty int source_face\n"
        << "end_header\n";
    for (const auto& v : mesh.vertices) {
      put(out, v.x());
      put(out, v.y());
      put(out, v.z());
    }
    for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
      put(out, std::uint8_t(3));
      for (const auto index : mesh.faces[f]) put(out, std::int32_t(index));
      put(out, std::int32_t(mesh.object_ids[f]));
      put(out, std::int32_t(mesh.source_faces[f]));
    }
    out.flush();
    if (!out) fail(path, "", "write failed" + system_reason());
  }
  file.commit();
}

}  // namespace umbra::mesh
