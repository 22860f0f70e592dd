#include "interrupt.hpp"

#include <signal.h>

#include <atomic>

namespace stereonav::app {
namespace {

std::atomic<bool> g_interrupted{false};

extern "C" void onInterrupt(int signal_number) {
  if (g_interrupted.exchange(true)) {
    ::signal(signal_number, SIG_DFL);
    ::raise(signal_number);
  }
}

}  // namespace

InterruptStop::InterruptStop(behavior::MissionControl& control) : control_(control) {
  ::signal(SIGINT, onInterrupt);
  ::signal(SIGTERM, onInterrupt);
}

InterruptStop::~InterruptStop() {
  ::signal(SIGINT, SIG_DFL);
  ::signal(SIGTERM, SIG_DFL);
}

void InterruptStop::onCycle(const behavior::CycleRecord&) {
  if (g_interrupted.load()) control_.stop();
}

bool InterruptStop::interrupted() { return g_interrupted.load(); }

}  // namespace stereonav::app
