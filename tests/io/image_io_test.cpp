#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "stereonav/core/error.hpp"
#include "stereonav/io/disparity_io.hpp"
#include "stereonav/io/image_io.hpp"
#include "test_support.hpp"

namespace stereonav::io {
namespace {

TEST(ImageIo, PngRoundTripAndColourToGrey) {
  const auto dir = test::freshTempDir("image_io");
  const ImageU8 grey = test::randomImage(17, 9, 3);
  writePng(dir / "g.png", grey);
  EXPECT_EQ(readGreyImage(dir / "g.png"), grey);
  ImageRgb8 colour(4, 2, Rgb8{200, 100, 50});
  writePng(dir / "c.png", colour);
  EXPECT_EQ(readColourImage(dir / "c.png"), colour);
  EXPECT_NEAR(readGreyImage(dir / "c.png")(0, 0), 0.299 * 200 + 0.587 * 100 + 0.114 * 50, 1.0);
}

TEST(ImageIo, BadFilesAreOneLineErrorsNamingTheFile) {
  const auto dir = test::freshTempDir("image_bad");
  std::ofstream(dir / "fake.png") << "not a png";
  cv::imwrite((dir / "deep.png").string(), cv::Mat(4, 4, CV_16UC1, cv::Scalar(1000)));
  for (const char* name : {"fake.png", "missing.png", "deep.png"}) {
    try {
      readGreyImage(dir / name);
      FAIL() << name;
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(name), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
}

TEST(DisparityIo, PngGroundTruthUsesScaleAndUnknown) {
  const auto dir = test::freshTempDir("disp_io");
  cv::Mat gt(1, 3, CV_8UC1);
  gt.at<std::uint8_t>(0) = 0;
  gt.at<std::uint8_t>(1) = 80;
  gt.at<std::uint8_t>(2) = 255;
  cv::imwrite((dir / "gt.png").string(), gt);
  const DisparityImage d = readDisparity(dir / "gt.png", 16.0, 0);
  EXPECT_TRUE(std::isnan(d(0, 0)));
  EXPECT_FLOAT_EQ(d(1, 0), 5.0f);
  EXPECT_FLOAT_EQ(d(2, 0), 255.0f / 16.0f);
  EXPECT_THROW(readDisparity(dir / "gt.png", 0.0, 0), Error);
}

}  // namespace
}  // namespace stereonav::io
