#pragma once
// The one owner of the file names umbra's tools write per view into a folder (as MVE's View owns its files):
// DIR/STEM.KIND.EXT, STEM the view's name without its extension. Writers and readers (umbra-render reading
// umbra-itembuf's buffers or umbra-albedo's albedo) both ask here.
#include <filesystem>
#include <string>

namespace umbra::io {

class ViewFiles {
 public:
  ViewFiles(const std::string& dir, const std::string& view_name)
      : base_((std::filesystem::path(dir) / std::filesystem::path(view_name).stem()).string()) {}

  // umbra-itembuf
  std::string ids() const { return base_ + ".ids.tif"; }
  std::string depth() const { return base_ + ".depth.tif"; }
  std::string overlay() const { return base_ + ".overlay.png"; }
  // umbra-shadowbuf
  std::string shadow() const { return base_ + ".shadow.tif"; }
  std::string cast() const { return base_ + ".cast.png"; }
  std::string attached() const { return base_ + ".attached.png"; }
  // umbra-albedo
  std::string albedo() const { return base_ + ".albedo.tif"; }
  std::string albedo_filtered() const { return base_ + ".albedo-filtered.tif"; }
  std::string out_of_range() const { return base_ + ".out-of-range.png"; }
  std::string original_preview() const { return base_ + ".original.png"; }
  std::string albedo_preview() const { return base_ + ".albedo.png"; }
  // umbra-render --leave-one-out
  std::string render() const { return base_ + ".png"; }

 private:
  std::string base_;
};

}  // namespace umbra::io
