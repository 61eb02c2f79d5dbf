#include "mesh/mesh_file_check.hpp"

#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string_view>
#include <vector>

#include "core/error.hpp"

namespace umbra::mesh {

namespace {

constexpr std::size_t kMaxHeaderLines = 10000;

// Bytes of a PLY scalar type; 0 for an unknown type name.
std::size_t ply_type_bytes(const std::string& type) {
  static const std::map<std::string, std::size_t> sizes = {
      {"char", 1},   {"uchar", 1},   {"short", 2}, {"ushort", 2}, {"int", 4},     {"uint", 4},    {"float", 4},
      {"double", 8}, {"int8", 1},    {"uint8", 1}, {"int16", 2},  {"uint16", 2},  {"int32", 4},   {"uint32", 4},
      {"float32", 4}, {"float64", 8}};
  const auto it = sizes.find(type);
  return it == sizes.end() ? 0 : it->second;
}

bool ply_type_signed(const std::string& type) {
  return type == "char" || type == "short" || type == "int" || type == "int8" || type == "int16" || type == "int32";
}

bool ply_type_integer(const std::string& type) { return type.find("float") == std::string::npos && type != "double"; }

struct PlyProperty {
  bool list = false;
  std::string type;        // a scalar's type, or a list's count type
  std::string item_type;   // a list's item type
};

struct PlyElement {
  std::string name;
  std::map<std::string, std::string> scalar_types;  // property name -> type
  std::vector<PlyProperty> properties;
  unsigned long long count = 0;
  std::size_t least_bytes = 0;  // binary: the bytes of one element with its lists empty
};

// A binary list count (an integer type: the header refuses others) as the file stores it; nothing when negative.
std::optional<unsigned long long> binary_count(const unsigned char* p, const std::string& type, bool big_endian) {
  const std::size_t n = ply_type_bytes(type);
  unsigned long long raw = 0;
  for (std::size_t i = 0; i < n; ++i) raw |= (unsigned long long)p[big_endian ? n - 1 - i : i] << (8 * i);
  if (ply_type_signed(type) && (raw >> (8 * n - 1)) & 1) return std::nullopt;
  return raw;
}

// The readers reserve what a list count says before they read its items: a count of 2^31 in a small file is
// an allocation of gigabytes. Every list count is checked against the bytes (binary) or tokens (ASCII) left.
void check_ply_lists(const std::string& path, const std::string& body, const std::vector<PlyElement>& elements,
                     const std::string& format) {
  const bool ascii = format == "ascii", big_endian = format == "binary_big_endian";
  std::size_t at = 0;
  auto next_token = [&]() -> std::string_view {
    while (at < body.size() && std::isspace((unsigned char)body[at])) ++at;
    const std::size_t start = at;
    while (at < body.size() && !std::isspace((unsigned char)body[at])) ++at;
    return std::string_view(body).substr(start, at - start);
  };
  for (const auto& e : elements)
    for (unsigned long long record = 0; record < e.count; ++record)
      for (const auto& p : e.properties) {
        const auto place = [&] { return "element " + e.name + " record " + std::to_string(record); };
        if (ascii) {
          const std::string_view token = next_token();
          if (token.empty()) fail(path, place(), "the file ends inside the element list");
          if (!p.list) continue;
          if (token.find_first_not_of("0123456789") != std::string_view::npos || token.size() > 18)
            fail(path, place(), "a list count must be a non-negative integer, found '" + std::string(token) + "'");
          const unsigned long long items = std::stoull(std::string(token));
          // Each item takes at least two characters: a digit and a separator.
          if (items > (body.size() - at) / 2 + 1)
            fail(path, place(), "a list of " + std::to_string(items) + " items; the file has " +
                                  std::to_string(body.size() - at) + " bytes left");
          for (unsigned long long i = 0; i < items; ++i)
            if (next_token().empty()) fail(path, place(), "the file ends inside a list");
          continue;
        }
        const std::size_t bytes = ply_type_bytes(p.type);
        if (body.size() - at < bytes) fail(path, place(), "the file ends inside the element list");
        if (!p.list) {
          at += bytes;
          continue;
        }
        const auto items = binary_count(reinterpret_cast<const unsigned char*>(body.data() + at), p.type, big_endian);
        at += bytes;
        if (!items) fail(path, place(), "a list count must be a non-negative integer (count type " + p.type + ")");
        const long double item_bytes = (long double)*items * (long double)ply_type_bytes(p.item_type);
        if (item_bytes > (long double)(body.size() - at))
          fail(path, place(), "a list of " + std::to_string(*items) + " items; the file has " +
                                std::to_string(body.size() - at) + " bytes left");
        at += std::size_t(item_bytes);
      }
}

void check_ply(const std::string& path, std::uintmax_t file_size) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  auto where = [&](std::size_t n) { return "header line " + std::to_string(n); };
  if (!std::getline(in, line) || (line != "ply" && line != "ply\r")) fail(path, where(1), "expected 'ply'");
  if (!std::getline(in, line)) fail(path, where(2), "the header ends early");
  std::istringstream format_line(line);
  std::string keyword, format, version;
  format_line >> keyword >> format >> version;
  if (keyword != "format" || (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian") ||
      version != "1.0")
    fail(path, where(2), "expected 'format ascii|binary_little_endian|binary_big_endian 1.0', found '" + line + "'");
  std::vector<PlyElement> elements;
  bool ended = false;
  for (std::size_t n = 3; n <= kMaxHeaderLines && std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ss(line);
    std::string word;
    ss >> word;
    if (word == "end_header") {
      ended = true;
      break;
    }
    if (word == "comment" || word == "obj_info" || word.empty()) continue;
    if (word == "element") {
      PlyElement e;
      std::string count_text, rest;
      if (!(ss >> e.name >> count_text) || (ss >> rest) || count_text.find_first_not_of("0123456789") != std::string::npos ||
          count_text.size() > 18)
        fail(path, where(n), "expected 'element NAME COUNT', found '" + line + "'");
      e.count = std::stoull(count_text);
      elements.push_back(e);
      continue;
    }
    if (word != "property") fail(path, where(n), "unknown keyword '" + word + "'");
    if (elements.empty()) fail(path, where(n), "a property before any element");
    std::string type, name, rest;
    if (!(ss >> type)) fail(path, where(n), "a property without a type");
    if (type == "list") {
      std::string count_type, item_type;
      if (!(ss >> count_type >> item_type >> name) || (ss >> rest) || !ply_type_bytes(count_type) || !ply_type_bytes(item_type))
        fail(path, where(n), "expected 'property list COUNT_TYPE ITEM_TYPE NAME', found '" + line + "'");
      if (!ply_type_integer(count_type)) fail(path, where(n), "a list count type must be an integer type, found " + count_type);
      elements.back().least_bytes += ply_type_bytes(count_type);
      elements.back().properties.push_back({true, count_type, item_type});
    } else {
      if (!ply_type_bytes(type) || !(ss >> name) || (ss >> rest))
        fail(path, where(n), "expected 'property TYPE NAME' with a PLY type, found '" + line + "'");
      elements.back().least_bytes += ply_type_bytes(type);
      elements.back().scalar_types[name] = type;
      elements.back().properties.push_back({false, type, ""});
    }
  }
  if (!ended) fail(path, "header", "no end_header within " + std::to_string(kMaxHeaderLines) + " lines");
  // CGAL's reader takes a vertex coordinate for a float or a double without looking (another type crashed it).
  for (const auto& e : elements)
    if (e.name == "vertex")
      for (const char* axis : {"x", "y", "z"}) {
        const auto it = e.scalar_types.find(axis);
        if (it == e.scalar_types.end()) fail(path, "header", std::string("element vertex has no property ") + axis);
        const std::string& t = it->second;
        if (t != "float" && t != "double" && t != "float32" && t != "float64")
          fail(path, "header", std::string("vertex property ") + axis + " is " + t + "; expected float or double");
      }
  const std::uintmax_t body = file_size - std::uintmax_t(in.tellg());
  // An element without properties takes no bytes, and a count of 10^10 of them kept a reader looping for
  // minutes on a 73-byte file (fuzz_mesh): a record needs a property.
  for (const auto& e : elements)
    if (e.properties.empty() && e.count > 0)
      fail(path, "header", "element " + e.name + " declares " + std::to_string(e.count) + " records but no property");
  // Each element takes at least its bytes in binary, and at least two characters a property in ASCII.
  long double least = 0;
  for (const auto& e : elements)
    least += (long double)e.count * (long double)(format == "ascii" ? 2 * e.properties.size() : e.least_bytes);
  if (least > (long double)body)
    fail(path, "header", "declares more elements than the file holds (" + std::to_string(body) + " bytes after the header)");
  std::string body_bytes(body, '\0');
  if (!in.read(body_bytes.data(), std::streamsize(body))) fail(path, "", "cannot read the mesh file's body");
  check_ply_lists(path, body_bytes, elements, format);
}

void check_off(const std::string& path, std::uintmax_t file_size) {
  std::ifstream in(path);
  std::string line;
  for (std::size_t n = 1; n <= kMaxHeaderLines && std::getline(in, line); ++n) {
    if (line.empty() || line[0] == '#' || line.rfind("OFF", 0) == 0) continue;
    std::istringstream ss(line);
    long double vertices = 0, faces = 0;
    if (!(ss >> vertices >> faces) || vertices < 0 || faces < 0)
      fail(path, "line " + std::to_string(n), "expected the counts 'VERTICES FACES EDGES'");
    // A vertex takes at least 6 characters ("0 0 0\n"), a face at least 8 ("3 0 1 2\n").
    if (vertices * 6 + faces * 8 > (long double)file_size)
      fail(path, "line " + std::to_string(n), "declares more vertices and faces than the file holds");
    return;
  }
}

void check_stl(const std::string& path, std::uintmax_t file_size) {
  std::ifstream in(path, std::ios::binary);
  char start[6] = {};
  in.read(start, 5);
  if (std::string(start, 5) == "solid") return;  // ASCII: no count to trust (a binary file may also start so)
  if (file_size < 84) fail(path, "", "a binary STL needs an 84-byte header, the file has " + std::to_string(file_size));
  std::uint32_t triangles = 0;
  in.seekg(80);
  in.read(reinterpret_cast<char*>(&triangles), 4);
  if (84 + 50ull * triangles > file_size)
    fail(path, "header", "declares " + std::to_string(triangles) + " triangles; the file holds " +
                             std::to_string((file_size - 84) / 50));
}

}  // namespace

void check_mesh_file(const std::string& path, const std::string& extension) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) fail(path, "", "cannot read the mesh file: " + ec.message());
  if (size == 0) fail(path, "", "the mesh file is empty");
  if (extension == ".ply") check_ply(path, size);
  if (extension == ".off") check_off(path, size);
  if (extension == ".stl") check_stl(path, size);
}

}  // namespace umbra::mesh
