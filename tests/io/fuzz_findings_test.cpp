// The libFuzzer harnesses' findings (tests/fuzz, docs/fuzzing.md), each kept as a regression test:
// the input that crashed, hung or escaped as the wrong exception is now one line of Error.
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "stereonav/io/calibration_io.hpp"
#include "stereonav/io/frame_io.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/io/pfm.hpp"
#include "test_support.hpp"

namespace stereonav::io {
namespace {

namespace fs = std::filesystem;

fs::path file(const std::string& name, const std::string& bytes) {
  const fs::path path = test::freshTempDir("fuzz_findings") / name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

const std::string kMatrixHead = "%YAML:1.0\nM1: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n";

TEST(FuzzFindings, ACalibrationMatrixIsSizedBeforeOpenCvAllocatesIt) {
  // fuzz_calibration: a 60-byte file declaring a 40000 x 40000 matrix made OpenCV allocate 12 GB.
  const fs::path huge =
      file("huge.yaml", "%YAML:1.0\nM1: !!opencv-matrix\n   rows: 40000\n   cols: 40000\n   dt: d\n   data: [ 1. ]\n");
  test::expectErrorMentioning([&] { readStereoCalibration(huge); }, "field 'M1' is not a matrix of at most 16x16");
}

TEST(FuzzFindings, ACalibrationWithControlBytesIsRefusedBeforeOpenCvParsesIt) {
  // fuzz_calibration: a NUL byte in an XML header crashed OpenCV 4.6's parser (a null dereference).
  constexpr char kNulHead[] = "<?xml version=\0\0\0\"1.0\"?>\n<opencv_storage>\n";
  const fs::path nul = file("nul.xml", std::string(kNulHead, sizeof kNulHead - 1));
  test::expectErrorMentioning([&] { readStereoCalibration(nul); }, "is 0x00, not printable ASCII");
  // fuzz_calibration, later: a malformed XML declaration crashed it the same way.
  test::expectErrorMentioning([&] { readStereoCalibration(file("head.xml", "<?xml \tLn-=")); },
                              "an XML file must begin <?xml version=\"1.0\"?> <opencv_storage>");
}

TEST(FuzzFindings, CarriageReturnsInACalibrationDoNotHangTheParser) {
  // fuzz_calibration: a run of carriage returns inside a flow sequence made OpenCV 4.6's YAML parser
  // loop for ever; line ends are now newlines before it parses (here: a refusal, in time).
  const fs::path cr = file("cr.yaml", kMatrixHead + "   data: [ 9.99e+02, 2.4\r\r\r\r\r\r\r\r\r@\r\r\r835e+01, 0. ]\n");
  EXPECT_THROW(readStereoCalibration(cr), Error);
  // Windows line ends are just line ends.
  std::string crlf;
  for (const char c : kMatrixHead) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  test::expectErrorMentioning([&] { readStereoCalibration(file("crlf.yaml", crlf + "   data: [ 1, 0 ]\r\n")); },
                              "field 'M1' is not a matrix");
}

TEST(FuzzFindings, APfmHeaderIsCheckedAgainstTheFileBeforeAllocating) {
  // fuzz_pfm: a 30-byte file declaring 100000 x 20000 floats allocated 8 GB before reading them.
  test::expectErrorMentioning([&] { readPfm(file("big.pfm", "Pf\n100000\n20000\n-1\n0123")); },
                              "is truncated: its header says 100000x20000 floats, more than the file holds");
}

TEST(FuzzFindings, AnImageOverOpenCvsSizeLimitIsAnError) {
  // fuzz_image: a PGM header of 1 x 2000000000 pixels escaped as OpenCV's size assertion (cv::Exception).
  test::expectErrorMentioning([&] { readGreyImage(file("tall.pgm", "P5\n1 2000000000\n255\n\x01")); }, "tall.pgm");
}

TEST(FuzzFindings, AnImageHeaderIsCheckedBeforeADecoderAllocatesForIt) {
  // fuzz_image, the 10-minute run: a 60-byte PGM whose header says 4033 x 233333 pixels made OpenCV
  // allocate 941 MB (and time out under the sanitizers).
  const std::string pgm = "P5\n4033\n233333d333<Paaaaaaaaaaaaaaax3\x8c\xa0\xb4\xc8\xdc";
  test::expectErrorMentioning([&] { readGreyImage(file("bomb.pgm", pgm)); },
                              "its PNM header says 4033x233333 pixels; stereonav reads images of at most 64 megapixels");
  // Under that bound, a PNM's uncompressed samples must fit in the file.
  test::expectErrorMentioning([&] { readColourImage(file("short.ppm", "P6\n4000 2000\n255\n\x01\x02")); },
                              "truncated: its PNM header says 4000x2000 pixels, more than its 19 bytes hold");
  // A PNG whose IHDR says 100000 x 100000 pixels: refused on its header, whatever its data.
  std::string png("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR\0\x01\x86\xa0\0\x01\x86\xa0\x08\0\0\0\0", 29);
  test::expectErrorMentioning([&] { readGreyImage(file("huge.png", png)); },
                              "its PNG header says 100000x100000 pixels; stereonav reads images of at most 64 megapixels");
  // A JPEG's frame header the same way, after an application segment.
  std::string jpeg("\xff\xd8\xff\xe0\0\x04" "ab\xff\xc0\0\x11\x08\xea\x60\xea\x60\x01", 18);
  test::expectErrorMentioning([&] { readColourImage(file("huge.jpg", jpeg)); }, "its JPEG header says 60000x60000 pixels");
  // A progressive JPEG whose few kilobytes repeat a scan 300 times over 8000 x 8000 pixels took 12 s
  // a decode (the bomb probe of docs/fuzzing.md): the scans are counted before libjpeg sees them.
  std::string progressive("\xff\xd8\xff\xc2\0\x11\x08\x1f\x40\x1f\x40\x03", 12);
  for (int scan = 0; scan < 16; ++scan) progressive += std::string("\xff\xda\0\x08\x01\x01\0\x01\x05\x00\x12\xff\x00", 13);
  test::expectErrorMentioning([&] { readColourImage(file("bomb.jpg", progressive)); },
                              "its JPEG holds 16 scans over 8000x8000 pixels; stereonav reads at most 15 scans at that size");
  // fuzz_image, CI's run: "P3#..." is no PNM to OpenCV (its signature wants whitespace after "P3"), so
  // imdecode gave the file to the next decoder that claimed it, GDCM's DICOM reader ("DICM" at byte
  // 128), which hung. stereonav tests the signature as OpenCV does.
  std::string dicom = "P3#\n4 3\n255\n" + std::string(128 - 12, ' ') + std::string("DICM\0\0\x02\x89", 8);
  test::expectErrorMentioning([&] { readGreyImage(file("dicom.pgm", dicom)); }, "not a PNG, PPM/PGM or JPEG image");
  // A log's image messages go through the same checks (log::LogPlayer decodes them from memory).
  test::expectErrorMentioning([&] { decodeChecked(dicom, cv::IMREAD_UNCHANGED, "the log's stereo pair at 1.00 s"); },
                              "cannot read the log's stereo pair at 1.00 s: not a PNG, PPM/PGM or JPEG image");
  // Formats stereonav does not read never reach OpenCV's decoders (a BMP here).
  test::expectErrorMentioning([&] { readGreyImage(file("a.bmp", "BM\x3e\0\0\0\0\0")); },
                              "not a PNG, PPM/PGM or JPEG image");
  // A 10 GB file is refused on its size before a byte is read (a sparse file: it takes no disk).
  const fs::path big = file("big.png", "");
  fs::resize_file(big, std::uintmax_t{10} << 30);
  test::expectErrorMentioning([&] { readGreyImage(big); }, "such a file is at most 512 MB");
}

TEST(FuzzFindings, AFrameFileThatIsNotAMapIsAnError) {
  // fuzz_frame: a top level that is a sequence escaped as OpenCV's "isMap()" assertion (cv::Exception).
  test::expectErrorMentioning([&] { readFrameInfo(file("seq.yaml", "%YAML:1.0\n---\n- 1\n- 2\n")); }, "frame file");
  // fuzz_frame, later: a second %YAML directive, bytes over 0x7f, and runs of '-' and ')' between
  // blank lines made OpenCV 4.6's YAML parser loop for ever. YAML is now read by yaml-cpp: each is a
  // refusal, in time. (The third input was not kept; these are of its shape.)
  for (const std::string& hang : {std::string("%YAML:1.0\n---\n%YAML:1.0\n- 1\n"), std::string("%YAML:1.0\n---\xff\xff st\n"),
                                  std::string("-\n\n))--)\n\n---)\n\n-)-)-\n\n)\n"), std::string("---\n\n- )\n\n--\n\n- - )))\n")}) {
    test::expectErrorMentioning([&] { readFrameInfo(file("hang.yaml", hang)); }, "cannot parse frame file");
  }
  test::expectErrorMentioning(
      [&] { readFrameInfo(file("wide.yaml", "%YAML:1.0\nimage_width: 1e300\nimage_height: 480\n")); },
      "field 'image_width' = 1e+300 must be a whole number of pixels");
}

}  // namespace
}  // namespace stereonav::io
