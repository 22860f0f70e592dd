#pragma once
// The stereonav CLI: each subcommand registers itself; main() turns every input error into one line.
#include <CLI/CLI.hpp>

namespace stereonav::app {

void registerDemo(CLI::App& app);
void registerStereo(CLI::App& app);
void registerStereoEval(CLI::App& app);
void registerStereoMiddlebury(CLI::App& app);
void registerCalibrate(CLI::App& app);
void registerSim(CLI::App& app);
void registerSimDrive(CLI::App& sim);
void registerPositioningEval(CLI::App& app);
void registerVoEval(CLI::App& app);
void registerCalibrateOdometry(CLI::App& app);
void registerMap(CLI::App& app);
void registerMapEval(CLI::App& app);
void registerRun(CLI::App& app);
void registerBenchNav(CLI::App& app);
void registerFaultMatrix(CLI::App& app);
void registerSoak(CLI::App& app);
void registerCamera(CLI::App& app);
void registerReplay(CLI::App& app);
void registerView(CLI::App& app);
void registerLog(CLI::App& app);

}  // namespace stereonav::app
