#pragma once
// Every file a run will write, claimed before the first is written: two outputs can never share a name (views
// called x.png and x.jpg, or a render named like another view's layer), and the run stops before it has
// written anything rather than overwrite its own output with exit 0.
#include <map>
#include <string>

namespace umbra {

// One spelling per file: absolute, symbolic links of the existing part resolved, "." and ".." folded.
std::string same_file(const std::string& path);

class OutputNames {
 public:
  // `owner` says who would write the file, for the message (e.g. "view 'x.png'").
  void claim(const std::string& path, const std::string& owner);

 private:
  std::map<std::string, std::string> owner_of_;  // same_file(path) -> owner
};

}  // namespace umbra
