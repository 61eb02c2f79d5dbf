#pragma once
// The one owner of the file names umbra's tools write per view into a folder (as MVE's View owns its files):
// DIR/STEM.KIND.EXT, STEM the view's name without its extension, in the view's own subfolders (a COLMAP rig's
// cam1/0001.jpg and cam2/0001.jpg stay apart: DIR/cam1/0001.ids.tif). Writers and readers (umbra-render reading
// umbra-itembuf's buffers or umbra-albedo's albedo) both ask here. View names are clean relative paths
// (io::check_view_name), so these never leave DIR.
#include <filesystem>
#include <string>

#include "core/atomic_file.hpp"
#include "core/output_names.hpp"

namespace umbra::io {

class ViewFiles {
 public:
  ViewFiles(const std::string& dir, const std::string& view_name)
      : owner_("view '" + view_name + "'"),
        base_((std::filesystem::path(dir) / std::filesystem::path(view_name).parent_path() /
               std::filesystem::path(view_name).stem()).string()) {}

  // Claims `path` (one of the names below) for this view in `names`, so that no other output takes it.
  void claim(OutputNames& names, const std::string& path) const { names.claim(path, owner_); }
  // The view's subfolder of DIR, made before its files are written.
  void create_folder() const { create_folders(std::filesystem::path(base_).parent_path()); }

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
  std::string sky_visibility() const { return base_ + ".sky.tif"; }   // the light's terms: V per pixel
  std::string bounced() const { return base_ + ".bounced.tif"; }      // and B = a·from_sky + b·from_sun
  // umbra-render --leave-one-out
  std::string render() const { return base_ + ".png"; }

 private:
  std::string owner_;
  std::string base_;
};

}  // namespace umbra::io
