# Every external dependency, found in one place, each with its purpose.
# All come from Debian 12 packages (scripts/install-deps.sh installs them).
include(FeatureSummary)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
set_package_properties(Eigen3 PROPERTIES TYPE REQUIRED PURPOSE "Matrices and poses (core, calibration types)")

find_package(OpenCV 4.5 REQUIRED COMPONENTS core imgproc imgcodecs calib3d video videoio)
set_package_properties(OpenCV PROPERTIES TYPE REQUIRED
  PURPOSE "Image I/O, calibration, rectification, speckle filter, corner tracking (visual odometry), camera capture (VideoCapture), and cv::StereoBM as the peer to beat")

find_package(yaml-cpp REQUIRED)
set_package_properties(yaml-cpp PROPERTIES TYPE REQUIRED PURPOSE "World and config files")

find_package(fmt REQUIRED)
set_package_properties(fmt PROPERTIES TYPE REQUIRED PURPOSE "Message and report formatting")

find_package(CLI11 REQUIRED)
set_package_properties(CLI11 PROPERTIES TYPE REQUIRED PURPOSE "Command-line parsing of the stereonav tool")

find_package(nlohmann_json 3.10 REQUIRED)
set_package_properties(nlohmann_json PROPERTIES TYPE REQUIRED PURPOSE "The viewer's JSON requests")

# cpp-httplib: Debian builds it as a shared library; pkg-config carries the defines it was built with.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib>=0.11)
set_package_properties(cpp-httplib PROPERTIES TYPE REQUIRED PURPOSE "The live view's HTTP server (Server-Sent Events)")

find_package(Boost 1.74 REQUIRED)
set_package_properties(Boost PROPERTIES TYPE REQUIRED PURPOSE "Boost.Beast: the Foxglove WebSocket bridge")

pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd>=1.4)
set_package_properties(libzstd PROPERTIES TYPE REQUIRED PURPOSE "zstd-compressed chunks of the MCAP logs")
find_package(ZLIB REQUIRED)
set_package_properties(ZLIB PROPERTIES TYPE REQUIRED PURPOSE "CRC-32 of the MCAP logs' records")

find_package(Threads REQUIRED)

if(STEREONAV_BUILD_TESTS)
  find_package(GTest REQUIRED)
  set_package_properties(GTest PROPERTIES TYPE OPTIONAL PURPOSE "Unit and integration tests (CTest)")
endif()
if(STEREONAV_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  set_package_properties(benchmark PROPERTIES TYPE OPTIONAL PURPOSE "Speed benchmarks (bench/)")
endif()
