// Image files: PFM round trips bit for bit, PNG is sRGB-encoded, failures
// leave no file behind, RMSE compares images.
#include <gtest/gtest.h>

#include <stb/stb_image.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include "base/error.h"
#include "base/image.h"
#include "test_util.h"

namespace pmlab {
namespace {

namespace fs = std::filesystem;

Image test_image() {
  Image image(5, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x)
      image.at(x, y) = Rgb(0.1f * x + y, -1.5e-7f * (x + 1), 3e30f / (y + 1) + x);
  image.at(4, 2) = Rgb(std::numeric_limits<float>::denorm_min(), 0, -0.0f);
  return image;
}

bool same_bits(const Rgb& a, const Rgb& b) {
  return std::memcmp(&a, &b, sizeof(Rgb)) == 0;
}

// Files left in dir, temporaries included.
size_t entries(const std::string& dir) {
  size_t n = 0;
  for (auto it = fs::directory_iterator(dir); it != fs::directory_iterator(); ++it) ++n;
  return n;
}

TEST(ImageFiles, PfmRoundTripIsBitwise) {
  std::string dir = test::fresh_dir("pfm");
  std::string path = dir + "/a.pfm";
  Image image = test_image();
  write_pfm(path, image);
  Image back = read_pfm(path);
  ASSERT_EQ(back.width, 5);
  ASSERT_EQ(back.height, 3);
  for (size_t i = 0; i < image.pixels.size(); ++i)
    EXPECT_TRUE(same_bits(image.pixels[i], back.pixels[i])) << "pixel " << i;
  EXPECT_EQ(entries(dir), 1u);  // no temporary left beside it
}

TEST(ImageFiles, PfmIsLittleEndianBottomRowFirst) {
  std::string path = test::fresh_dir("pfm_layout") + "/a.pfm";
  Image image(2, 2);
  image.at(0, 1) = Rgb(1, 2, 3);  // bottom-left: the first pixel of the raster
  write_pfm(path, image);
  std::string bytes = test::read_file(path);
  std::string header = "PF\n2 2\n-1.0\n";
  ASSERT_EQ(bytes.size(), header.size() + 4 * 12);
  EXPECT_EQ(bytes.substr(0, header.size()), header);
  // 1.0f is 0x3f800000, least significant byte first.
  EXPECT_EQ(bytes.substr(header.size(), 4), std::string("\x00\x00\x80\x3f", 4));
}

TEST(ImageFiles, ReadsBigEndianAndGreyPfm) {
  std::string big = test::write_file(
      "big.pfm", std::string("PF\n1 1\n1.0\n") + std::string("\x3f\x80\x00\x00", 4) +
                     std::string("\x40\x00\x00\x00", 4) + std::string("\x40\x40\x00\x00", 4));
  Image a = read_pfm(big);
  EXPECT_EQ(a.at(0, 0), Rgb(1, 2, 3));
  std::string grey = test::write_file(
      "grey.pfm", std::string("Pf\n1 1\n-1.0\n") + std::string("\x00\x00\x80\x3f", 4));
  EXPECT_EQ(read_pfm(grey).at(0, 0), Rgb(1));
}

TEST(ImageFiles, BadPfmIsAnInputErrorNamingTheFile) {
  std::string truncated = test::write_file("short.pfm", "PF\n4 4\n-1.0\n0123");
  std::string junk = test::write_file("junk.pfm", "P6\n1 1\n255\nabc");
  std::string header = test::write_file("header.pfm", "PF\n-3 1\n-1.0\n");
  for (const std::string& path : {truncated, junk, header, test::temp_dir() + "/absent.pfm"}) {
    try {
      read_pfm(path);
      ADD_FAILURE() << path << " was read";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
}

TEST(ImageFiles, PngIsSrgbEncoded) {
  std::string path = test::fresh_dir("png") + "/a.png";
  Image image(4, 2);
  image.at(0, 0) = Rgb(0, 0.5f, 1);
  image.at(1, 0) = Rgb(0.25f, 2, -1);  // exposure 2: 0.5, clamped 1, clamped 0
  image.at(2, 0) = Rgb(std::nanf(""), 0.001f, 0.0031308f);
  image.at(3, 1) = Rgb(0.18f);
  write_png(path, image, 1);
  std::string bytes = test::read_file(path);
  ASSERT_GE(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));

  int w = 0, h = 0, n = 0;
  unsigned char* px = stbi_load_from_memory(reinterpret_cast<const unsigned char*>(bytes.data()),
                                            int(bytes.size()), &w, &h, &n, 3);
  ASSERT_NE(px, nullptr);
  EXPECT_EQ(w, 4);
  EXPECT_EQ(h, 2);
  auto at = [&](int x, int y, int c) { return int(px[3 * (y * w + x) + c]); };
  EXPECT_EQ(at(0, 0, 0), 0);
  EXPECT_EQ(at(0, 0, 1), 188);  // 1.055 * 0.5^(1/2.4) - 0.055 = 0.7354
  EXPECT_EQ(at(0, 0, 2), 255);
  EXPECT_EQ(at(1, 0, 0), 137);  // 0.25 -> 0.5371
  EXPECT_EQ(at(1, 0, 1), 255);
  EXPECT_EQ(at(1, 0, 2), 0);
  EXPECT_EQ(at(2, 0, 0), 0);  // NaN
  EXPECT_EQ(at(2, 0, 1), 3);  // linear segment: 12.92 * 0.001 * 255 = 3.3
  EXPECT_EQ(at(2, 0, 2), 10);
  EXPECT_EQ(at(3, 1, 0), 118);  // 18 % grey
  stbi_image_free(px);

  write_png(path, image, 2);  // replaces the file
  bytes = test::read_file(path);
  px = stbi_load_from_memory(reinterpret_cast<const unsigned char*>(bytes.data()),
                             int(bytes.size()), &w, &h, &n, 3);
  ASSERT_NE(px, nullptr);
  EXPECT_EQ(int(px[3 * 1 + 0]), 188);  // 0.25 * 2
  stbi_image_free(px);
}

TEST(ImageFiles, WriteImageChoosesByExtension) {
  std::string dir = test::fresh_dir("by_extension");
  Image image = test_image();
  write_image(dir + "/a.PFM", image, 1);
  EXPECT_TRUE(same_bits(read_pfm(dir + "/a.PFM").at(1, 1), image.at(1, 1)));
  write_image(dir + "/b.png", image, 1);
  EXPECT_EQ(test::read_file(dir + "/b.png").substr(1, 3), "PNG");
}

TEST(ImageFiles, UnknownExtensionIsAUsageErrorAndWritesNothing) {
  std::string dir = test::fresh_dir("bad_extension");
  for (std::string name : {"a.jpg", "a", "png", "dir.png/a"}) {
    try {
      write_image(dir + "/" + name, test_image(), 1);
      ADD_FAILURE() << name << " was written";
    } catch (const ParamError& e) {  // the CLI says --out
      EXPECT_EQ(e.param(), "out") << e.what();
    }
  }
  EXPECT_EQ(entries(dir), 0u);
}

TEST(ImageFiles, UnwritablePathFailsWithoutAFile) {
  std::string dir = test::fresh_dir("unwritable");
  fs::create_directory(dir + "/d.png");
  for (std::string path : {dir + "/missing/a.png", dir + "/missing/a.pfm"}) {
    EXPECT_THROW(write_image(path, test_image(), 1), InputError) << path;
  }
  // A directory is not a file pmlab writes to (base/output_path.h).
  EXPECT_THROW(write_image(dir + "/d.png", test_image(), 1), UsageError);
  EXPECT_EQ(entries(dir), 1u);  // d.png only
  EXPECT_EQ(entries(dir + "/d.png"), 0u);
  // A failed write leaves an existing file as it was.
  std::string kept = dir + "/kept.png";
  test::write_file("unwritable/kept.png", "old");
  EXPECT_THROW(write_image(kept, Image(), 1), InputError);  // an empty image
  EXPECT_EQ(test::read_file(kept), "old");
  EXPECT_EQ(entries(dir), 2u);
}

TEST(ImageFiles, Rmse) {
  Image a(2, 1), b(2, 1);
  b.at(0, 0) = Rgb(3, 0, 0);
  b.at(1, 0) = Rgb(0, 0, -3);
  EXPECT_DOUBLE_EQ(rmse(a, b), std::sqrt(18.0 / 6));
  EXPECT_EQ(rmse(b, b), 0);
  EXPECT_EQ(rmse(Image(), Image()), 0);
  EXPECT_THROW(rmse(a, Image(1, 2)), UsageError);
}

}  // namespace
}  // namespace pmlab
