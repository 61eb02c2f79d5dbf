#pragma once
// A mesh file's header checked before any reader sees it. CGAL's and OpenMesh's readers trust the header: a
// PLY property before any element crashes them, and a count of 10^12 vertices in a small file becomes a huge
// allocation, and so is a list count of 2^31 in a PLY body. Here every PLY header line is validated, the PLY,
// OFF and binary STL counts are bounded by what the file's size can hold, and every PLY list count by the bytes
// (or ASCII tokens) left after it.
#include <string>

namespace umbra::mesh {

// Throws umbra::Error naming the file and the header line. `extension` is ".ply", ".off", ".stl" or ".obj".
void check_mesh_file(const std::string& path, const std::string& extension);

}  // namespace umbra::mesh
