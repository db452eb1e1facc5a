#include "picture.hpp"

#include <cairo-pdf.h>
#include <cairo-svg.h>

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <stdlib.h>

#include "headstart/core/error.hpp"
#include "headstart/core/files.hpp"

namespace headstart::detail {

PictureFile::PictureFile(const std::string& path, double width, double height)
    : path_(path), ext_(std::filesystem::path(path).extension().string()) {
  if (ext_ != ".svg" && ext_ != ".png" && ext_ != ".pdf")
    throw InputError(path + ": unknown picture format \"" + ext_ + "\" (use .svg, .png or .pdf)");
  // Drawn into a private temporary folder, then handed to writeFileAtomic: the one writer
  // of every output (symlinks followed, FIFOs and devices written in place, a folder that
  // cannot be written an InputError naming the file).
  {
    std::error_code ec;
    std::string dir =
        (std::filesystem::temp_directory_path(ec) / "headstart-picture-XXXXXX").string();
    if (ec || !::mkdtemp(dir.data()))
      throw InputError("cannot write " + path + ": no temporary folder for the picture");
    dir_ = dir;
  }
  tmp_ = (std::filesystem::path(dir_) / ("picture" + ext_)).string();
  if (ext_ == ".svg")
    surface_ = cairo_svg_surface_create(tmp_.c_str(), width, height);
  else if (ext_ == ".pdf")
    surface_ = cairo_pdf_surface_create(tmp_.c_str(), width, height);
  else
    surface_ = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, static_cast<int>(width),
                                          static_cast<int>(height));
  if (cairo_surface_status(surface_) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(surface_);
    surface_ = nullptr;
    throw std::runtime_error("cannot create picture " + path);
  }
  cr_ = cairo_create(surface_);
  cairo_set_source_rgb(cr_, 1, 1, 1);
  cairo_paint(cr_);
  cairo_select_font_face(cr_, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
}

PictureFile::~PictureFile() {
  if (cr_) cairo_destroy(cr_);
  if (surface_) cairo_surface_destroy(surface_);
  std::error_code ec;
  if (!dir_.empty()) std::filesystem::remove_all(dir_, ec);  // leave nothing behind
}

void PictureFile::save() {
  cairo_destroy(cr_);
  cr_ = nullptr;
  cairo_surface_flush(surface_);
  cairo_status_t status = CAIRO_STATUS_SUCCESS;
  if (ext_ == ".png") status = cairo_surface_write_to_png(surface_, tmp_.c_str());
  cairo_surface_finish(surface_);
  if (status == CAIRO_STATUS_SUCCESS) status = cairo_surface_status(surface_);
  cairo_surface_destroy(surface_);
  surface_ = nullptr;
  if (status != CAIRO_STATUS_SUCCESS)
    throw InputError("cannot write " + path_ + ": " + cairo_status_to_string(status));
  writeFileAtomic(path_, readFile(tmp_));
}

}  // namespace headstart::detail
