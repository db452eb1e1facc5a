// Internal: a Cairo drawing that becomes an SVG, PNG or PDF file (by extension), written to a
// temporary file and renamed into place, so a picture is never seen half-written.
#pragma once

#include <cairo.h>

#include <string>

namespace headstart::detail {

class PictureFile {
 public:
  /// Throws InputError for an unknown extension; creates missing parent folders.
  PictureFile(const std::string& path, double width, double height);
  ~PictureFile();
  PictureFile(const PictureFile&) = delete;
  PictureFile& operator=(const PictureFile&) = delete;

  /// A white page with the sans-serif font selected.
  cairo_t* context() { return cr_; }
  /// Writes the file (throws std::runtime_error on failure).
  void save();

 private:
  std::string path_, tmp_, ext_, dir_;
  cairo_surface_t* surface_ = nullptr;
  cairo_t* cr_ = nullptr;
};

}  // namespace headstart::detail
