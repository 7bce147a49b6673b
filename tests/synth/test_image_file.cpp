// synth/sfm/image_file.h: a damaged image is a FormatError naming the file and what is wrong (truncated, a chunk
// failing its CRC, a JPEG cut off) before the codec libraries see it; a whole one decodes as OpenCV decodes it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "synth/sfm/image_file.h"
#include "tests/support/temp_dir.h"

namespace sppnet::test {
namespace {

std::vector<unsigned char> bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void put(const std::string& path, const std::vector<unsigned char>& d) {
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(d.data()), std::streamsize(d.size()));
}

cv::Mat pattern() {
  cv::Mat m(48, 64, CV_8UC3);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) m.at<cv::Vec3b>(y, x) = cv::Vec3b(uchar(x * 4), uchar(y * 5), uchar((x * y) % 251));
  return m;
}

TEST(ImageFile, AWholePngOrJpegDecodes) {
  TempDir dir;
  for (const char* name : {"a.png", "a.jpg"}) {
    ASSERT_TRUE(cv::imwrite(dir.file(name), pattern()));
    const cv::Mat m = synth::read_image(dir.file(name), cv::IMREAD_GRAYSCALE);
    EXPECT_EQ(m.cols, 64);
    EXPECT_EQ(m.rows, 48);
  }
}

TEST(ImageFile, ATruncatedOrDamagedPngIsNamedBeforeLibpngSeesIt) {
  TempDir dir;
  ASSERT_TRUE(cv::imwrite(dir.file("a.png"), pattern()));
  const std::vector<unsigned char> whole = bytes_of(dir.file("a.png"));
  put(dir.file("cut.png"), {whole.begin(), whole.begin() + std::ptrdiff_t(whole.size() / 2)});
  synth::FormatError e = expect_format_error([&] { synth::read_image(dir.file("cut.png"), cv::IMREAD_COLOR); });
  EXPECT_EQ(e.file(), dir.file("cut.png"));
  EXPECT_NE(e.found().find("cut off by the end of the file"), std::string::npos) << e.what();
  std::vector<unsigned char> flipped = whole;
  flipped[whole.size() / 2] ^= 0x40;  // inside IDAT
  put(dir.file("flipped.png"), flipped);
  e = expect_format_error([&] { synth::read_image(dir.file("flipped.png"), cv::IMREAD_COLOR); });
  EXPECT_NE(e.found().find("\"IDAT\""), std::string::npos) << e.what();
  EXPECT_NE(e.found().find("damaged"), std::string::npos) << e.what();
}

TEST(ImageFile, AJpegCutOffOrAMissingFileIsNamed) {
  TempDir dir;
  ASSERT_TRUE(cv::imwrite(dir.file("a.jpg"), pattern()));
  const std::vector<unsigned char> whole = bytes_of(dir.file("a.jpg"));
  put(dir.file("cut.jpg"), {whole.begin(), whole.begin() + std::ptrdiff_t(whole.size() * 2 / 3)});
  EXPECT_EQ(expect_format_error([&] { synth::read_image(dir.file("cut.jpg"), cv::IMREAD_COLOR); }).found(),
            "the file cut off");
  EXPECT_EQ(expect_format_error([&] { synth::read_image(dir.file("none.png"), cv::IMREAD_COLOR); }).file(),
            dir.file("none.png"));
  dir.write("text.png", "not an image at all");
  EXPECT_EQ(expect_format_error([&] { synth::read_image(dir.file("text.png"), cv::IMREAD_COLOR); }).found(),
            "a missing or undecodable file");
}

}  // namespace
}  // namespace sppnet::test
