#include "core/output_names.hpp"

#include <filesystem>

#include "core/error.hpp"
#include "core/input_files.hpp"

namespace umbra {

std::string same_file(const std::string& path) {
  std::error_code ec;
  const auto absolute = std::filesystem::absolute(path, ec);
  if (ec) return path;
  const auto canonical = std::filesystem::weakly_canonical(absolute, ec);
  return (ec ? absolute : canonical).lexically_normal().string();
}

void OutputNames::claim(const std::string& path, const std::string& owner) {
  refuse_overwriting_input(path);
  const auto [it, inserted] = owner_of_.emplace(same_file(path), owner);
  if (!inserted)
    fail(path, "", "would be written twice in one run, by " + it->second + " and by " + owner +
                       " (outputs are named after the view without its extension): give them distinct names");
}

}  // namespace umbra
