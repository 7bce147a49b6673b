#pragma once
// A textured grayscale test image drawn with OpenCV: random blobs and rectangles, slightly blurred, so SIFT
// finds a few hundred well-separated features. Same seed, same image.
#include <random>

#include <opencv2/imgproc.hpp>

namespace sppnet::test {

inline cv::Mat synthetic_image(int width, int height, unsigned seed, int shapes = 120) {
  cv::Mat img(height, width, CV_8UC1, cv::Scalar(128));
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> x(0, width - 1), y(0, height - 1), r(3, 18), gray(0, 255);
  for (int i = 0; i < shapes; ++i) {
    const cv::Point p(x(rng), y(rng));
    if (i % 2 == 0) {
      cv::circle(img, p, r(rng), cv::Scalar(gray(rng)), cv::FILLED, cv::LINE_AA);
    } else {
      cv::rectangle(img, p, p + cv::Point(r(rng), r(rng)), cv::Scalar(gray(rng)), cv::FILLED);
    }
  }
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
  return img;
}

}  // namespace sppnet::test
