// stereonav: stereo vision navigation of a differential-drive robot (see README.md).
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <opencv2/core.hpp>

#include "commands.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/core/memory.hpp"

int main(int argc, char** argv) {
  stereonav::retainFreedMemory();  // frame after frame, the same buffers (core/memory.hpp)
  CLI::App app{"stereonav: stereo vision navigation with complex positioning (Lu, Li, Yan)", "stereonav"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "stereonav 0.1.0");
  stereonav::app::registerDemo(app);
  stereonav::app::registerStereo(app);
  stereonav::app::registerStereoEval(app);
  stereonav::app::registerStereoMiddlebury(app);
  stereonav::app::registerCalibrate(app);
  stereonav::app::registerSim(app);
  stereonav::app::registerPositioningEval(app);
  stereonav::app::registerVoEval(app);
  stereonav::app::registerCalibrateOdometry(app);
  stereonav::app::registerMap(app);
  stereonav::app::registerMapEval(app);
  stereonav::app::registerRun(app);
  stereonav::app::registerBenchNav(app);
  stereonav::app::registerFaultMatrix(app);
  stereonav::app::registerSoak(app);
  stereonav::app::registerCamera(app);
  stereonav::app::registerReplay(app);
  stereonav::app::registerView(app);
  stereonav::app::registerLog(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "stereonav: error: {} (see stereonav --help)\n", e.what());
    return 2;
  } catch (const stereonav::Error& e) {
    fmt::print(stderr, "stereonav: error: {}\n", e.what());
    return 1;
  } catch (const cv::Exception& e) {
    fmt::print(stderr, "stereonav: error: OpenCV could not process the input: {}\n", e.err);
    return 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "stereonav: internal error: {}\n", e.what());
    return 3;
  }
  return 0;
}
