#include "stereonav/log/recorder.hpp"

#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "stereonav/io/image_io.hpp"
#include "stereonav/log/foxglove_messages.hpp"
#include "stereonav/log/robot_messages.hpp"

namespace stereonav::log {

/// The seam's recorder: commands and sensor frames logged as they cross.
class RecordingRobotIO final : public RobotIO {
 public:
  RecordingRobotIO(RobotIO& inner, Recorder& recorder) : inner_(inner), recorder_(recorder) {}
  void command(const MotorCommand& command) override {
    recorder_.logCommand(recorder_.clock_s_, command);
    inner_.command(command);
  }
  SensorFrame advance(double dt_s, bool want_stereo) override {
    SensorFrame frame = inner_.advance(dt_s, want_stereo);
    recorder_.logSensors(frame, dt_s, want_stereo);
    return frame;
  }

 private:
  RobotIO& inner_;
  Recorder& recorder_;
};

Recorder::Recorder(const std::filesystem::path& path, const io::mcap::KeyValues& run_info, RecorderOptions options)
    : path_(path),
      options_(options),
      writer_(path, io::mcap::WriterOptions{.profile = "",
                                            .library = "stereonav",
                                            .compression = options.compression,
                                            .zstd_level = 3,
                                            .chunk_size_bytes = 4u << 20}) {
  writer_.addMetadata(kRunMetadata, run_info);
  const auto schema = [this](const char* name, const std::string& json) {
    return writer_.addSchema(name, "jsonschema", json);
  };
  const std::uint16_t sensors = schema("stereonav.SensorFrame", kSensorFrameSchema);
  const std::uint16_t command = schema("stereonav.MotorCommand", kMotorCommandSchema);
  const std::uint16_t cycle = schema("stereonav.Cycle", kCycleSchema);
  const std::uint16_t plan = schema("stereonav.Plan", kPlanSchema);
  const std::uint16_t goal = schema("stereonav.Goal", kGoalSchema);
  const std::uint16_t image = schema(compressedImageSchema().name, compressedImageSchema().json);
  const std::uint16_t pose = schema(poseInFrameSchema().name, poseInFrameSchema().json);
  const std::uint16_t tf = schema(frameTransformSchema().name, frameTransformSchema().json);
  const std::uint16_t grid = schema(gridSchema().name, gridSchema().json);
  sensors_ = writer_.addChannel(sensors, "/robot/sensors", "json");
  command_ = writer_.addChannel(command, "/robot/command", "json");
  left_ = writer_.addChannel(image, "/camera/left", "json");
  right_ = writer_.addChannel(image, "/camera/right", "json");
  pose_ = writer_.addChannel(pose, "/pose", "json");
  tf_ = writer_.addChannel(tf, "/tf", "json");
  truth_ = writer_.addChannel(pose, "/truth/pose", "json");
  cycle_ = writer_.addChannel(cycle, "/mission/cycle", "json");
  plan_ = writer_.addChannel(plan, "/mission/plan", "json");
  goal_ = writer_.addChannel(goal, "/mission/goal", "json");
  grid_ = writer_.addChannel(grid, "/map", "json");
}

Recorder::~Recorder() = default;

std::unique_ptr<RobotIO> Recorder::wrap(RobotIO& inner) { return std::make_unique<RecordingRobotIO>(inner, *this); }

void Recorder::logCommand(double time_s, const MotorCommand& c) {
  writer_.write(command_, toNanoseconds(time_s), motorCommandJson(time_s, c));
}

void Recorder::logSensors(const SensorFrame& f, double dt_s, bool want_stereo) {
  clock_s_ = f.time_s;
  const std::uint64_t ns = toNanoseconds(f.time_s);
  writer_.write(sensors_, ns, sensorFrameJson(f, dt_s, want_stereo));
  if (!f.stereo) return;
  // Lossless and fast: a replay must see the very pixels the stack saw.
  const std::vector<int> png_fast{cv::IMWRITE_PNG_COMPRESSION, 1};
  std::vector<std::uint8_t> png;
  cv::imencode(".png", io::toMat(f.stereo->left), png, png_fast);
  writer_.write(left_, ns, compressedImageJson(f.stereo->time_s, "camera_left", "png", png));
  cv::imencode(".png", io::toMat(f.stereo->right), png, png_fast);
  writer_.write(right_, ns, compressedImageJson(f.stereo->time_s, "camera_right", "png", png));
}

void Recorder::truth(double time_s, const Pose3& pose) {
  writer_.write(truth_, toNanoseconds(time_s), poseInFrameJson(time_s, "world", pose));
}

void Recorder::onGoal(const behavior::GoalRecord& g) { writer_.write(goal_, toNanoseconds(g.time_s), goalJson(g)); }

void Recorder::onCycle(const behavior::CycleRecord& c) {
  const std::uint64_t ns = toNanoseconds(c.time_s);
  writer_.write(cycle_, ns, cycleJson(c));
  writer_.write(pose_, ns, poseInFrameJson(c.time_s, "world", c.estimated));
  writer_.write(tf_, ns, frameTransformJson(c.time_s, "world", "base_link", c.estimated));
}

void Recorder::onFrame(const behavior::FrameRecord& f) {
  if (!f.world_grid || f.time_s - last_grid_s_ < options_.grid_period_s) return;
  last_grid_s_ = f.time_s;
  writer_.write(grid_, toNanoseconds(f.time_s), gridJson(*f.world_grid, f.time_s));
}

void Recorder::onPlan(const behavior::PlanRecord& p) {
  if (p.plan) writer_.write(plan_, toNanoseconds(p.time_s), planJson(p));
}

void Recorder::onEnd(const behavior::MissionResult& r, const mapping::WorldGrid& grid) {
  writer_.write(grid_, toNanoseconds(r.time_s), gridJson(grid, r.time_s));
}

void Recorder::close(const io::mcap::KeyValues& outcome) {
  writer_.addMetadata(kOutcomeMetadata, outcome);
  writer_.close();
}

}  // namespace stereonav::log
