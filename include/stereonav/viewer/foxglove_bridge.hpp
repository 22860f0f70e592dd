#pragma once
// The running mission over Foxglove's WebSocket protocol (foxglove.websocket.v1), so that Foxglove
// Studio (Open connection -> Foxglove WebSocket -> ws://127.0.0.1:8765) shows the run: the left
// image (/camera/left, foxglove.CompressedImage), the estimated pose (/pose, foxglove.PoseInFrame)
// and the world grid (/map, foxglove.Grid), JSON-encoded with JSON schemas. Like the live view it
// copies on the mission's thread and encodes and sends on its own; a client that cannot keep up
// loses older messages of a channel, never the robot's time. Boost.Beast serves the WebSockets.
#include <memory>
#include <string>

#include "stereonav/behavior/mission.hpp"
#include "stereonav/behavior/mission_observer.hpp"
#include "stereonav/viewer/live_view.hpp"

namespace stereonav::viewer {

class FoxgloveBridge final : public behavior::MissionObserver {
 public:
  /// Binds and starts serving. Throws Error for a non-loopback address (this bridge has no token:
  /// Foxglove Studio cannot send one) or an address that cannot be bound.
  explicit FoxgloveBridge(const ServeAddress& address);
  ~FoxgloveBridge() override;
  FoxgloveBridge(const FoxgloveBridge&) = delete;
  FoxgloveBridge& operator=(const FoxgloveBridge&) = delete;

  std::string url() const;  ///< ws://HOST:PORT
  int port() const;

  void onCycle(const behavior::CycleRecord& cycle) override;
  void onFrame(const behavior::FrameRecord& frame) override;
  void onEnd(const behavior::MissionResult& result, const mapping::WorldGrid& grid) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stereonav::viewer
