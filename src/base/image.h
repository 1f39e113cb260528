// A linear RGB image and its files: PFM (linear, exact) and PNG (sRGB, 8 bit).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "base/rgb.h"

namespace pmlab {

struct Image {
  int width = 0, height = 0;
  std::vector<Rgb> pixels;  // row-major, top row first

  Image() = default;
  Image(int w, int h) : width(w), height(h), pixels(size_t(w) * size_t(h)) {}

  Rgb& at(int x, int y) { return pixels[size_t(y) * width + x]; }
  const Rgb& at(int x, int y) const { return pixels[size_t(y) * width + x]; }
};

// Bytes of a width x height image on its way to a file: its pixels and a
// PNG's 8-bit copy, plus extra_per_pixel of the caller's; saturating at
// SIZE_MAX (base/memory_budget.h checks it against the budget).
size_t image_bytes(int width, int height, size_t extra_per_pixel = 0);

// Little-endian colour PFM ("PF", scale -1), bottom row first as PFM requires.
// Through AtomicFile: InputError naming `path` on failure, no partial file.
void write_pfm(const std::string& path, const Image& image);

// 8-bit sRGB PNG of the radiance times `exposure`, clamped to [0, 1]; NaN is
// written black. InputError naming `path` on failure, no partial file.
void write_png(const std::string& path, const Image& image, float exposure);

// UsageError naming `flag` unless `path` ends in .png or .pfm (any case): for
// a command to check its image path before the work.
void check_image_extension(const std::string& path, const std::string& flag);

// By the extension of `path` (.png or .pfm, any case); ParamError naming out
// for any other. `exposure` applies to PNG only: a PFM keeps the radiance.
void write_image(const std::string& path, const Image& image, float exposure);

// Reads a colour ("PF") or grey ("Pf") PFM of either byte order. InputError
// naming `path` for anything else or a short file.
Image read_pfm(const std::string& path);

// Root mean square difference over every channel of every pixel (0 for two
// empty images). UsageError when the sizes differ.
double rmse(const Image& a, const Image& b);

}  // namespace pmlab
