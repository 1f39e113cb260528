#include "base/image.h"

#include <stb_image_write.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include "base/atomic_file.h"
#include "base/error.h"
#include "base/memory_budget.h"

namespace pmlab {

size_t image_bytes(int width, int height, size_t extra_per_pixel) {
  // The PNG writer's 8-bit copy, its filtered rows and its zlib output: 12 B
  // a pixel at most.
  const size_t per_pixel = saturating_add(sizeof(Rgb) + 12, extra_per_pixel);
  const size_t pixels = saturating_bytes(size_t(std::max(width, 0)), size_t(std::max(height, 0)));
  return saturating_bytes(pixels, per_pixel);
}

namespace {

void check_image(const Image& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != size_t(image.width) * size_t(image.height))
    throw InputError(path + ": cannot write an image of " + std::to_string(image.width) + " x " +
                     std::to_string(image.height) + " pixels holding " +
                     std::to_string(image.pixels.size()));
}

void put_le32(std::string& out, float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  for (int i = 0; i < 4; ++i) out.push_back(char((u >> (8 * i)) & 0xff));
}

float get32(const unsigned char* p, bool little) {
  uint32_t u = 0;
  for (int i = 0; i < 4; ++i) u |= uint32_t(p[little ? i : 3 - i]) << (8 * i);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

// The sRGB transfer function (IEC 61966-2-1) of a value clamped to [0, 1].
uint8_t srgb_byte(float linear) {
  if (!(linear > 0)) return 0;  // also NaN
  if (linear >= 1) return 255;
  double v = linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1 / 2.4) - 0.055;
  return uint8_t(std::lround(v * 255));
}

void to_stream(void* context, void* data, int size) {
  static_cast<std::ostream*>(context)->write(static_cast<const char*>(data), size);
}

std::string lower_extension(const std::string& path) {
  size_t slash = path.find_last_of('/');
  size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot);
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace

void write_pfm(const std::string& path, const Image& image) {
  check_image(image, path);
  AtomicFile file(path);
  std::string data =
      "PF\n" + std::to_string(image.width) + " " + std::to_string(image.height) + "\n-1.0\n";
  data.reserve(data.size() + image.pixels.size() * 12);
  for (int y = image.height - 1; y >= 0; --y)
    for (int x = 0; x < image.width; ++x) {
      const Rgb& c = image.at(x, y);
      put_le32(data, c.r), put_le32(data, c.g), put_le32(data, c.b);
    }
  file.stream().write(data.data(), std::streamsize(data.size()));
  file.commit();
}

void write_png(const std::string& path, const Image& image, float exposure) {
  check_image(image, path);
  std::vector<uint8_t> bytes(image.pixels.size() * 3);
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    const Rgb c = image.pixels[i] * exposure;
    bytes[3 * i] = srgb_byte(c.r), bytes[3 * i + 1] = srgb_byte(c.g),
              bytes[3 * i + 2] = srgb_byte(c.b);
  }
  AtomicFile file(path);
  if (!stbi_write_png_to_func(to_stream, &file.stream(), image.width, image.height, 3, bytes.data(),
                              image.width * 3))
    throw InputError(path + ": PNG encoding failed");
  file.commit();
}

void check_image_extension(const std::string& path, const std::string& flag) {
  std::string ext = lower_extension(path);
  if (ext != ".png" && ext != ".pfm")
    throw UsageError(flag + ": '" + path + "' must end in .png or .pfm");
}

void write_image(const std::string& path, const Image& image, float exposure) {
  std::string ext = lower_extension(path);
  if (ext == ".png") return write_png(path, image, exposure);
  if (ext == ".pfm") return write_pfm(path, image);
  throw ParamError("out", " '" + path + "': unknown image format '" + ext +
                              "' (the extension must be .png or .pfm)");
}

Image read_pfm(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read (" + std::strerror(errno) + ")");
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(path + ": read error");

  // Header: three whitespace-separated tokens after the magic, then exactly
  // one whitespace byte before the raster.
  size_t pos = 0;
  auto token = [&]() {
    while (pos < data.size() && std::isspace(static_cast<unsigned char>(data[pos]))) ++pos;
    size_t start = pos;
    while (pos < data.size() && !std::isspace(static_cast<unsigned char>(data[pos]))) ++pos;
    return data.substr(start, pos - start);
  };
  std::string magic = token();
  if (magic != "PF" && magic != "Pf") throw InputError(path + ": not a PFM file (no PF/Pf magic)");
  int channels = magic == "PF" ? 3 : 1;
  std::string ws = token(), hs = token(), ss = token();
  long w = 0, h = 0;
  double scale = 0;
  {
    char* end = nullptr;
    w = std::strtol(ws.c_str(), &end, 10);
    bool ok = !ws.empty() && *end == '\0';
    h = std::strtol(hs.c_str(), &end, 10);
    ok = ok && !hs.empty() && *end == '\0';
    scale = std::strtod(ss.c_str(), &end);
    ok = ok && !ss.empty() && *end == '\0' && std::isfinite(scale) && scale != 0;
    if (!ok || w <= 0 || h <= 0 || w > (1 << 20) || h > (1 << 20))
      throw InputError(path + ": bad PFM header (width, height, scale)");
  }
  if (pos >= data.size()) throw InputError(path + ": PFM header ends without a raster");
  ++pos;  // the single whitespace byte after the scale
  bool little = scale < 0;
  size_t floats = size_t(w) * size_t(h) * channels;
  if (data.size() - pos < floats * 4)
    throw InputError(path + ": truncated PFM (" + std::to_string(data.size() - pos) +
                     " raster bytes, expected " + std::to_string(floats * 4) + ")");

  Image image{int(w), int(h)};
  const auto* p = reinterpret_cast<const unsigned char*>(data.data() + pos);
  for (int y = image.height - 1; y >= 0; --y)
    for (int x = 0; x < image.width; ++x) {
      Rgb& c = image.at(x, y);
      if (channels == 3) {
        c.r = get32(p, little), c.g = get32(p + 4, little), c.b = get32(p + 8, little);
      } else {
        c = Rgb(get32(p, little));
      }
      p += 4 * channels;
    }
  return image;
}

double rmse(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height)
    throw UsageError("images of different sizes: " + std::to_string(a.width) + " x " +
                     std::to_string(a.height) + " and " + std::to_string(b.width) + " x " +
                     std::to_string(b.height));
  if (a.pixels.empty()) return 0;
  double sum = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    const Rgb &p = a.pixels[i], &q = b.pixels[i];
    double dr = double(p.r) - q.r, dg = double(p.g) - q.g, db = double(p.b) - q.b;
    sum += dr * dr + dg * dg + db * db;
  }
  return std::sqrt(sum / (3.0 * a.pixels.size()));
}

}  // namespace pmlab
