#include <fstream>

#include <gtest/gtest.h>

#include "stereonav/core/error.hpp"
#include "stereonav/io/calibration_io.hpp"
#include "test_support.hpp"

namespace stereonav::io {
namespace {

StereoCalibration sample() {
  StereoCalibration c;
  c.width_px = 640;
  c.height_px = 480;
  c.M1 << 500, 0, 320, 0, 501, 240, 0, 0, 1;
  c.M2 = c.M1;
  c.D1 = Eigen::VectorXd::Constant(5, 0.01);
  c.D2 = Eigen::VectorXd::Constant(5, -0.02);
  c.T = Eigen::Vector3d(-0.12, 0.001, 0.0);
  return c;
}

std::string errorOf(const std::filesystem::path& p) {
  try {
    readStereoCalibration(p);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(CalibrationIo, YamlAndXmlRoundTrip) {
  const auto dir = test::freshTempDir("calib_io");
  for (const char* name : {"c.yaml", "c.xml"}) {
    writeStereoCalibration(dir / name, sample());
    const StereoCalibration back = readStereoCalibration(dir / name);
    EXPECT_EQ(back.width_px, 640);
    EXPECT_TRUE(back.M1.isApprox(sample().M1));
    EXPECT_TRUE(back.D2.isApprox(sample().D2));
    EXPECT_TRUE(back.T.isApprox(sample().T));
    EXPECT_FALSE(back.rectification.has_value());
  }
}

TEST(CalibrationIo, ReadsOpenCvSampleLayoutInMillimetres) {
  // What OpenCV's stereo_calib writes (no image size), with T_unit telling the unit of T.
  const auto dir = test::freshTempDir("calib_mm");
  std::ofstream(dir / "mm.yml") << "%YAML:1.0\n---\n"
                                   "M1: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]\n"
                                   "D1: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n"
                                   "M2: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]\n"
                                   "D2: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n"
                                   "R: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]\n"
                                   "T: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ -120., 0., 0. ]\n"
                                   "T_unit: mm\n";
  const StereoCalibration c = readStereoCalibration(dir / "mm.yml");
  EXPECT_NEAR(c.T.x(), -0.12, 1e-12);
  EXPECT_EQ(c.width_px, 0);
}

TEST(CalibrationIo, MissingOrMalformedFieldsAreNamed) {
  const auto dir = test::freshTempDir("calib_bad");
  std::ofstream(dir / "nofield.yml") << "%YAML:1.0\n---\nimage_width: 640\n";
  EXPECT_NE(errorOf(dir / "nofield.yml").find("lacks field 'M1'"), std::string::npos);
  std::ofstream(dir / "garbage.yml") << "this: [is not: closed\n";
  EXPECT_NE(errorOf(dir / "garbage.yml").find("garbage.yml"), std::string::npos);
  EXPECT_NE(errorOf(dir / "absent.yml").find("no such file"), std::string::npos);
  writeStereoCalibration(dir / "ok.yml", sample());
  std::ifstream in(dir / "ok.yml");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const auto pos = text.find("T_unit: m");
  text.replace(pos, 9, "T_unit: furlong");
  std::ofstream(dir / "unit.yml") << text;
  EXPECT_NE(errorOf(dir / "unit.yml").find("T_unit"), std::string::npos);
}

}  // namespace
}  // namespace stereonav::io
