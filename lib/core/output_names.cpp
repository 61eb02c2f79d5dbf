#include "core/output_names.hpp"

#include <filesystem>

#include "core/error.hpp"

namespace umbra {

void OutputNames::claim(const std::string& path, const std::string& owner) {
  const std::string key = std::filesystem::absolute(path).lexically_normal().string();
  const auto [it, inserted] = owner_of_.emplace(key, owner);
  if (!inserted && it->second != owner)
    fail(path, "", "would be written twice in one run, by " + it->second + " and by " + owner +
                       " (outputs are named after the view without its extension): give them distinct names");
  if (!inserted) fail(path, "", "would be written twice in one run by " + owner);
}

}  // namespace umbra
