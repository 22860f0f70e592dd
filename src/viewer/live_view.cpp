#include "stereonav/viewer/live_view.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include <httplib.h>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "stereonav/core/error.hpp"
#include "stereonav/io/base64.hpp"
#include "stereonav/io/colormap.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/io/json.hpp"
#include "stereonav/viz/map_view.hpp"
#include "web_assets.hpp"

namespace stereonav::viewer {
namespace {

using Clock = std::chrono::steady_clock;

/// The newest message of each topic, with a sequence number; streams send what they have not sent.
class Hub {
 public:
  void publish(const std::string& topic, std::string data) {
    {
      const std::lock_guard lock(mutex_);
      Slot& s = slots_[topic];
      s.seq = ++seq_;
      s.data = std::move(data);
    }
    changed_.notify_all();
  }
  /// Waits up to `timeout` for anything newer than `sent`; returns the (topic, data) pairs to send
  /// and updates `sent`. Empty on time-out, or when closed with nothing pending.
  std::vector<std::pair<std::string, std::string>> next(std::map<std::string, std::uint64_t>& sent,
                                                        std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    const auto fresh = [&] {
      for (const auto& [topic, slot] : slots_)
        if (slot.seq > sent[topic]) return true;
      return false;
    };
    changed_.wait_for(lock, timeout, [&] { return closed_ || fresh(); });
    std::vector<std::pair<std::string, std::string>> out;
    for (const auto& [topic, slot] : slots_) {
      if (slot.seq <= sent[topic]) continue;
      sent[topic] = slot.seq;
      out.emplace_back(topic, slot.data);
    }
    return out;
  }
  std::string latest(const std::string& topic) const {
    const std::lock_guard lock(mutex_);
    const auto it = slots_.find(topic);
    return it == slots_.end() ? std::string() : it->second.data;
  }
  void close() {
    {
      const std::lock_guard lock(mutex_);
      closed_ = true;
    }
    changed_.notify_all();
  }
  bool closed() const {
    const std::lock_guard lock(mutex_);
    return closed_;
  }

 private:
  struct Slot {
    std::uint64_t seq = 0;
    std::string data;
  };
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::map<std::string, Slot> slots_;
  std::uint64_t seq_ = 0;
  bool closed_ = false;
};

/// A recorded run's messages by topic in time order: what the page's time slider seeks.
class Timeline {
 public:
  void add(const std::string& topic, double time_s, const std::string& data) {
    const std::lock_guard lock(mutex_);
    std::vector<Entry>& e = topics_[topic];
    if (!e.empty() && time_s < e.back().time_s) time_s = e.back().time_s;  // kept in time order
    e.push_back({time_s, data});
  }
  /// The last message of each topic at or before `time_s` (topics with none yet are left out).
  std::vector<std::pair<std::string, std::string>> at(double time_s) const {
    const std::lock_guard lock(mutex_);
    std::vector<std::pair<std::string, std::string>> out;
    for (const auto& [topic, entries] : topics_) {
      const auto after = std::upper_bound(entries.begin(), entries.end(), time_s,
                                          [](double t, const Entry& e) { return t < e.time_s; });
      if (after != entries.begin()) out.emplace_back(topic, std::prev(after)->data);
    }
    return out;
  }
  /// The robot time of the first and the last state (0, 0 when there is none).
  std::pair<double, double> span() const {
    const std::lock_guard lock(mutex_);
    const auto it = topics_.find("state");
    if (it == topics_.end() || it->second.empty()) return {0.0, 0.0};
    return {it->second.front().time_s, it->second.back().time_s};
  }
  std::size_t bytes() const {
    const std::lock_guard lock(mutex_);
    std::size_t n = 0;
    for (const auto& [topic, entries] : topics_)
      for (const Entry& e : entries) n += e.data.size();
    return n;
  }

 private:
  struct Entry {
    double time_s;
    std::string data;
  };
  mutable std::mutex mutex_;
  std::map<std::string, std::vector<Entry>> topics_;
};

/// A mapped frame copied off the mission's thread for drawing and encoding.
struct FrameCopy {
  double time_s = 0;
  ImageU8 left;
  DisparityImage disparity;
  mapping::TerrainMap window;
  planning::Plan plan;
  Eigen::Vector2d goal_level = Eigen::Vector2d::Zero();
  perception::StageTimes times;
  double fuse_ms = 0, route_ms = 0;
  std::shared_ptr<const mapping::WorldGrid> world_grid;  ///< copied at most once a second
};

std::string pngDataUrl(const cv::Mat& image) {
  std::vector<std::uint8_t> bytes;
  cv::imencode(".png", image, bytes);
  return "data:image/png;base64," + io::base64Encode(bytes);
}

std::string jpegDataUrl(const cv::Mat& image) {
  std::vector<std::uint8_t> bytes;
  cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, 85});
  return "data:image/jpeg;base64," + io::base64Encode(bytes);
}

nlohmann::json errorJson(const std::string& message) { return {{"error", message}}; }

void reply(httplib::Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  res.set_content(body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), "application/json");
}

std::string hostForUrl(const std::string& host) {
  return host.find(':') != std::string::npos ? "[" + host + "]" : host;
}

}  // namespace

ServeAddress parseServeAddress(const std::string& text) {
  ServeAddress a;
  std::string port = text;
  const std::size_t colon = text.rfind(':');
  if (colon != std::string::npos) {
    a.host = text.substr(0, colon);
    if (a.host.size() > 2 && a.host.front() == '[' && a.host.back() == ']') a.host = a.host.substr(1, a.host.size() - 2);
    port = text.substr(colon + 1);
  }
  std::size_t used = 0;
  int p = -1;
  try {
    p = std::stoi(port, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != port.size() || p < 0 || p > 65535 || a.host.empty()) {
    throw Error(fmt::format("--serve '{}': write [ADDR:]PORT with a port in 0..65535, e.g. 127.0.0.1:8080", text));
  }
  a.port = p;
  return a;
}

bool isLoopback(const std::string& host) {
  return host == "localhost" || host == "::1" || host.starts_with("127.");
}

struct LiveView::Impl {
  behavior::MissionControl& control;
  LiveViewOptions options;
  httplib::Server server;
  std::thread server_thread, encoder_thread;
  Hub hub;
  Timeline timeline;                       ///< a recorded run's messages (options.recorded)
  std::atomic<bool> timeline_open{false};  ///< the slider may seek
  std::string end_json;                    ///< a recorded run's end, shown with the slider
  int port = 0;
  std::atomic<int> streams{0};
  std::atomic<double> last_time_s{0.0};  ///< the robot time of the latest cycle

  // Mission thread -> encoder thread: the newest frame (replacing one not yet encoded).
  std::mutex frame_mutex;
  std::condition_variable frame_ready;
  std::optional<FrameCopy> pending;
  bool stopping = false;
  std::shared_ptr<const planning::ArcPlanner> planner;  ///< copied once: the arcs do not change
  double last_grid_copy_s = -1e9;
  std::shared_ptr<const mapping::WorldGrid> grid;       ///< the latest copy

  // The tracks (every 0.2 s of robot time), the goal, for the map.
  std::mutex track_mutex;
  std::vector<Eigen::Vector2d> est_track, true_track;
  std::optional<Eigen::Vector2d> goal;
  double last_est_s = -1e9, last_true_s = -1e9;

  Impl(behavior::MissionControl& c, LiveViewOptions o) : control(c), options(std::move(o)) {}

  /// To the streams, and onto the timeline of a recorded run.
  void publish(const std::string& topic, double time_s, std::string data) {
    if (options.recorded) timeline.add(topic, time_s, data);
    hub.publish(topic, std::move(data));
  }

  bool authorised(const httplib::Request& req) const {
    if (options.token.empty()) return true;
    if (req.has_param("token") && req.get_param_value("token") == options.token) return true;
    return req.get_header_value("X-Stereonav-Token") == options.token;
  }

  std::string goalRefusal(const Eigen::Vector2d& g) const {
    if (!g.allFinite()) return "the goal must be finite x, y metres";
    return options.check_goal ? options.check_goal(g) : std::string();
  }

  void routes() {
    server.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
      if (!authorised(req)) {
        reply(res, 401, errorJson("this viewer needs its token: open the URL stereonav printed (…?token=T)"));
        return httplib::Server::HandlerResponse::Handled;
      }
      // A body's size must be known before it is read (the payload limit applies to Content-Length).
      if (req.get_header_value("Transfer-Encoding").find("chunked") != std::string::npos) {
        reply(res, 411, errorJson("send the body with a Content-Length (at most 4096 bytes), not chunked"));
        return httplib::Server::HandlerResponse::Handled;
      }
      return httplib::Server::HandlerResponse::Unhandled;
    });
    for (const EmbeddedText& a : webAssets()) {
      const std::string path = a.name == "index.html" ? "/" : "/" + std::string(a.name);
      const std::string type(a.content_type);
      const std::string body(a.text);
      server.Get(path, [type, body](const httplib::Request&, httplib::Response& res) {
        res.set_header("Cache-Control", "no-store");
        res.set_content(body, type);
      });
    }
    server.Get("/api/state", [this](const httplib::Request&, httplib::Response& res) {
      const std::string state = hub.latest("state");
      res.set_content(state.empty() ? std::string("{}") : state, "application/json");
    });
    server.Get("/events", [this](const httplib::Request&, httplib::Response& res) {
      if (streams.fetch_add(1) >= options.max_streams) {
        streams.fetch_sub(1);
        reply(res, 503, errorJson(fmt::format("at most {} viewers at once", options.max_streams)));
        return;
      }
      res.set_header("Cache-Control", "no-store");
      auto sent = std::make_shared<std::map<std::string, std::uint64_t>>();
      res.set_chunked_content_provider(
          "text/event-stream",
          [this, sent](std::size_t, httplib::DataSink& sink) {
            // Closing, the stream still delivers what is pending (the mission's end) before it ends.
            const bool closing = hub.closed();
            const auto messages = hub.next(*sent, std::chrono::milliseconds(closing ? 0 : 1000));
            if (closing && messages.empty()) {
              sink.done();
              return true;
            }
            std::string chunk;
            if (messages.empty()) chunk = ": keep-alive\n\n";
            for (const auto& [topic, data] : messages) chunk += "event: " + topic + "\ndata: " + data + "\n\n";
            return sink.write(chunk.data(), chunk.size());  // false when the browser went away
          },
          [this](bool) { streams.fetch_sub(1); });
    });
    // A recorded run takes no commands: the robot's decisions are the log's.
    const auto live_only = [this](auto handler) {
      return [this, handler](const httplib::Request& req, httplib::Response& res) {
        if (options.recorded) {
          reply(res, 409, errorJson("this is a recorded run (stereonav view): it takes no goals or stops; "
                                    "move the time slider"));
          return;
        }
        handler(req, res);
      };
    };
    server.Post("/api/goal", live_only([this](const httplib::Request& req, httplib::Response& res) { postGoal(req, res); }));
    server.Post("/api/stop", live_only([this](const httplib::Request&, httplib::Response& res) {
      control.stop();
      reply(res, 200, {{"ok", true}});
    }));
    server.Post("/api/estop", live_only([this](const httplib::Request&, httplib::Response& res) {
      control.emergencyStop();
      reply(res, 200, {{"ok", true}, {"after_time_s", last_time_s.load()}});  // the last cycle finished before it
    }));
    server.Post("/api/resume", live_only([this](const httplib::Request&, httplib::Response& res) {
      control.resume();
      reply(res, 200, {{"ok", true}});
    }));
    server.Post("/api/seek", [this](const httplib::Request& req, httplib::Response& res) { postSeek(req, res); });
    server.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
      if (res.status == 404) reply(res, 404, errorJson("no such page: " + req.path));
      else if (res.status == 413) reply(res, 413, errorJson("request body too large (at most 4096 bytes)"));
      else if (res.status == 400 && res.body.empty() && req.method == "POST" && !req.has_header("Content-Length"))
        reply(res, 400, errorJson("a POST needs a body with a Content-Length: send {} (curl -d '{}')"));
      else if (res.status >= 400 && res.body.empty()) reply(res, res.status, errorJson("bad request"));
    });
  }

  void postSeek(const httplib::Request& req, httplib::Response& res) {
    if (!options.recorded) {
      reply(res, 409, errorJson("a live mission has no timeline: only stereonav view LOG.mcap seeks"));
      return;
    }
    if (!timeline_open.load()) {
      reply(res, 409, errorJson(fmt::format("the log is still being replayed ({:.1f} of {:.1f} s): seek when the "
                                            "slider appears",
                                            last_time_s.load(), options.recorded_duration_s)));
      return;
    }
    const nlohmann::json body = nlohmann::json::parse(req.body, nullptr, /*allow_exceptions=*/false);
    const auto it = body.is_object() ? body.find("time_s") : body.end();
    if (it == body.end() || !it->is_number() || !std::isfinite(it->get<double>())) {
      reply(res, 400, errorJson("the body must be JSON: {\"time_s\": seconds of robot time}"));
      return;
    }
    const double t = it->get<double>();
    const auto [first_s, last_s] = timeline.span();
    if (t < first_s - 1e-9 || t > last_s + 1e-9) {
      reply(res, 422, errorJson(fmt::format("time_s {} is outside the recording ({:.2f} to {:.2f} s)", t, first_s,
                                            last_s)));
      return;
    }
    for (auto& [topic, data] : timeline.at(t)) hub.publish(topic, std::move(data));
    reply(res, 200, {{"time_s", t}});
  }

  void postGoal(const httplib::Request& req, httplib::Response& res) {
    const nlohmann::json body = nlohmann::json::parse(req.body, nullptr, /*allow_exceptions=*/false);
    if (body.is_discarded() || !body.is_object()) {
      reply(res, 400, errorJson("the body must be JSON: {\"x\": metres, \"y\": metres} or {\"u\": px, \"v\": px}"));
      return;
    }
    const auto number = [&](const char* key) -> std::optional<double> {
      const auto it = body.find(key);
      if (it == body.end() || !it->is_number()) return std::nullopt;
      return it->get<double>();
    };
    behavior::GoalAnswer answer;
    if (const auto x = number("x"), y = number("y"); x && y) {
      const Eigen::Vector2d g(*x, *y);
      if (const std::string why = goalRefusal(g); !why.empty()) {
        reply(res, 422, errorJson(why));
        return;
      }
      answer = control.setGoal(g);
    } else if (const auto u = number("u"), v = number("v"); u && v) {
      if (!std::isfinite(*u) || !std::isfinite(*v) || std::abs(*u) > 1e6 || std::abs(*v) > 1e6) {
        reply(res, 400, errorJson("u and v must be pixel coordinates"));
        return;
      }
      // The pixel's world point must be a goal the robot may have: check it before setting it.
      answer = control.goalForPixel(static_cast<int>(std::lround(*u)), static_cast<int>(std::lround(*v)));
      if (answer.accepted) {
        if (const std::string why = goalRefusal(answer.goal_m); !why.empty()) {
          reply(res, 422, errorJson(why));
          return;
        }
        answer = control.setGoal(answer.goal_m);
      }
    } else {
      reply(res, 400, errorJson("give {\"x\": metres, \"y\": metres} or {\"u\": px, \"v\": px}"));
      return;
    }
    if (!answer.accepted) {
      reply(res, 422, errorJson(answer.reason));
      return;
    }
    reply(res, 200, {{"accepted", true}, {"goal", {answer.goal_m.x(), answer.goal_m.y()}}});
  }

  void encodeLoop() {
    for (;;) {
      FrameCopy f;
      {
        std::unique_lock lock(frame_mutex);
        frame_ready.wait(lock, [&] { return stopping || pending.has_value(); });
        if (stopping) return;
        f = std::move(*pending);
        pending.reset();
      }
      if (streams.load() == 0) continue;  // nobody to show it to
      encode(f);
    }
  }

  void encode(const FrameCopy& f) {
    publishFrame(f);
    if (f.world_grid) publishMap(*f.world_grid, f.time_s);
  }

  void publishFrame(const FrameCopy& f) {
    nlohmann::json j;
    j["time_s"] = f.time_s;
    j["left"] = jpegDataUrl(io::toMat(f.left));
    j["disparity"] = pngDataUrl(io::colourise(f.disparity, io::ColourScale{0, 128, "disparity px"}));
    j["image_size"] = {f.left.width(), f.left.height()};
    // The local map without arcs: the page draws them, to show each one's reason on hover.
    constexpr int kPxPerCell = 12;
    viz::LocalMapPicture pic{nullptr, nullptr, f.goal_level, kPxPerCell};
    j["local_map"] = pngDataUrl(viz::drawLocalMap(f.window, pic));
    const mapping::GridGeometry& g = f.window.geometry;
    j["grid"] = {{"cols", g.cols}, {"rows", g.rows}, {"cell_m", g.cell_m}, {"x_min_m", g.x_min_m},
                 {"y_min_m", g.y_min_m}, {"px_per_cell", kPxPerCell}};
    nlohmann::json arcs = nlohmann::json::array();
    if (planner) {
      for (std::size_t a = 0; a < planner->arcs().size() && a < f.plan.verdicts.size(); ++a) {
        const planning::Arc& arc = planner->arcs()[a];
        const planning::ArcVerdict& v = f.plan.verdicts[a];
        nlohmann::json pts = nlohmann::json::array();
        for (int k = 0; k <= 24; ++k) {
          const Pose2 p = arc.poseAt(arc.length_m * k / 24.0);
          pts.push_back({std::round(p.x_m * 1000) / 1000, std::round(p.y_m * 1000) / 1000});
        }
        arcs.push_back({{"points", pts},
                        {"feasible", v.feasible},
                        {"reason", std::string(planning::toString(v.reason))},
                        {"chosen", static_cast<int>(a) == f.plan.chosen},
                        {"diameter_m", std::isinf(arc.diameter_m) ? -1.0 : arc.diameter_m}});
      }
    }
    j["arcs"] = arcs;
    j["plan_status"] = std::string(planning::toString(f.plan.status));
    j["times_ms"] = {{"match", f.times.match_ms}, {"grid", f.times.grid_ms}, {"evaluate", f.times.evaluate_ms},
                     {"plan", f.times.plan_ms}, {"fuse", f.fuse_ms}, {"route", f.route_ms}};
    publish("frame", f.time_s, j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  }

  void publishMap(const mapping::WorldGrid& world_grid, double time_s) {
    viz::WorldPicture pic;
    if (options.backdrop) pic = {options.backdrop->top_view.clone(), options.backdrop->px_per_m, options.backdrop->x0_m,
                                 options.backdrop->y0_m};
    pic = viz::drawWorldGrid(world_grid, pic);
    nlohmann::json j;
    j["image"] = pngDataUrl(pic.base);
    j["px_per_m"] = pic.px_per_m;
    j["x0_m"] = pic.x0_m;
    j["y0_m"] = pic.y0_m;
    j["size"] = {pic.base.cols, pic.base.rows};
    publish("map", time_s, j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  }

  void publishTracks(double time_s) {
    nlohmann::json j;
    {
      const std::lock_guard lock(track_mutex);
      nlohmann::json est = nlohmann::json::array(), truth = nlohmann::json::array();
      for (const auto& p : est_track) est.push_back({std::round(p.x() * 1000) / 1000, std::round(p.y() * 1000) / 1000});
      for (const auto& p : true_track) truth.push_back({std::round(p.x() * 1000) / 1000, std::round(p.y() * 1000) / 1000});
      j["estimated"] = est;
      j["truth"] = truth;
      if (goal) j["goal"] = {goal->x(), goal->y()};
    }
    publish("tracks", time_s, j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  }
};

LiveView::LiveView(behavior::MissionControl& control, LiveViewOptions options)
    : impl_(std::make_unique<Impl>(control, std::move(options))) {
  Impl& m = *impl_;
  const ServeAddress& a = m.options.address;
  if (!isLoopback(a.host) && m.options.token.empty()) {
    throw Error(fmt::format("--serve {}:{}: a non-loopback address needs --token T (every request must carry it)", a.host,
                            a.port));
  }
  m.routes();
  // A thread per connection from a pool: the event streams (at most max_streams) hold theirs, and
  // as many again serve the page and the buttons.
  const std::size_t threads = static_cast<std::size_t>(2 * std::max(1, m.options.max_streams) + 4);
  m.server.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  m.server.set_payload_max_length(4096);
  m.server.set_read_timeout(5, 0);
  m.server.set_write_timeout(5, 0);
  m.server.set_keep_alive_max_count(100);
  if (a.port == 0) {
    m.port = m.server.bind_to_any_port(a.host);
  } else {
    m.port = m.server.bind_to_port(a.host, a.port) ? a.port : -1;
  }
  if (m.port <= 0) {
    throw Error(fmt::format("--serve {}:{}: cannot listen there (the port is in use, or the address is not this machine's)",
                            a.host, a.port));
  }
  m.hub.publish("hello", nlohmann::json{{"title", m.options.title},
                                        {"simulated", m.options.backdrop.has_value()},
                                        {"recorded", m.options.recorded},
                                        {"duration_s", m.options.recorded_duration_s}}
                             .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  m.server_thread = std::thread([&m] { m.server.listen_after_bind(); });
  m.encoder_thread = std::thread([&m] { m.encodeLoop(); });
}

LiveView::~LiveView() {
  Impl& m = *impl_;
  {
    const std::lock_guard lock(m.frame_mutex);
    m.stopping = true;
  }
  m.frame_ready.notify_all();
  m.hub.close();
  // The streams end with their closing chunk before the server goes (a page must not see a stream
  // cut mid-chunk); a browser that does not read is not waited for longer than a second.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  while (m.streams.load() > 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  m.server.stop();
  if (m.server_thread.joinable()) m.server_thread.join();
  if (m.encoder_thread.joinable()) m.encoder_thread.join();
}

std::string LiveView::url() const {
  const std::string host = impl_->options.address.host == "0.0.0.0" ? "127.0.0.1" : impl_->options.address.host;
  std::string u = fmt::format("http://{}:{}/", hostForUrl(host), impl_->port);
  if (!impl_->options.token.empty()) u += "?token=" + impl_->options.token;
  return u;
}

int LiveView::port() const { return impl_->port; }
int LiveView::streams() const { return impl_->streams.load(); }

void LiveView::onTruth(double time_s, const Pose3& truth) {
  const std::lock_guard lock(impl_->track_mutex);
  if (time_s - impl_->last_true_s < 0.2) return;
  impl_->last_true_s = time_s;
  impl_->true_track.emplace_back(truth.x_m, truth.y_m);
}

void LiveView::onGoal(const behavior::GoalRecord& g) {
  {
    const std::lock_guard lock(impl_->track_mutex);
    impl_->goal = g.goal_m;
  }
  impl_->publishTracks(g.time_s);
}

void LiveView::onCycle(const behavior::CycleRecord& c) {
  Impl& m = *impl_;
  bool track_changed = false;
  {
    const std::lock_guard lock(m.track_mutex);
    if (c.time_s - m.last_est_s >= 0.2) {
      m.last_est_s = c.time_s;
      m.est_track.emplace_back(c.estimated.x_m, c.estimated.y_m);
      track_changed = true;
    }
  }
  const behavior::ControlState control = m.control.state();
  const positioning::EstimatorStats& st = c.positioning;
  const std::string state = fmt::format(
      "{{\"time_s\": {:.2f}, \"pose\": {{\"x_m\": {:.4f}, \"y_m\": {:.4f}, \"yaw_deg\": {:.2f}}}, \"layer\": {}, "
      "\"command\": {{\"v_mps\": {:.3f}, \"omega_radps\": {:.3f}}}, \"goal\": {}, \"goals_reached\": {}, "
      "\"control\": \"{}\", \"running\": true, \"viewers\": {}, \"positioning\": {{\"compass_used\": {}, \"compass_rejected\": {}, "
      "\"visual_used\": {}, \"visual_rejected\": {}}}}}",
      c.time_s, c.estimated.x_m, c.estimated.y_m, c.estimated.yaw_rad * 180.0 / 3.14159265358979323846, io::jsonString(c.layer),
      c.command.v_mps, c.command.omega_radps,
      c.has_goal ? fmt::format("[{:.4f}, {:.4f}]", c.goal_m.x(), c.goal_m.y()) : std::string("null"), c.goals_reached,
      control == behavior::ControlState::kHeld ? "held" : control == behavior::ControlState::kStopping ? "stopping" : "running",
      m.streams.load(), st.compass_used, st.compass_rejected, st.visual_used, st.visual_rejected);
  m.publish("state", c.time_s, state);
  m.last_time_s = c.time_s;
  if (track_changed) m.publishTracks(c.time_s);
}

void LiveView::onFrame(const behavior::FrameRecord& f) {
  Impl& m = *impl_;
  if (!m.planner && f.planner) m.planner = std::make_shared<const planning::ArcPlanner>(*f.planner);
  if (m.streams.load() == 0 && !m.options.recorded) return;  // nothing is copied while nobody watches
  FrameCopy copy;
  copy.time_s = f.time_s;
  copy.left = *f.left;
  copy.disparity = *f.disparity;
  copy.window = *f.window;
  copy.plan = *f.plan;
  copy.goal_level = f.goal_level;
  copy.times = f.times;
  copy.fuse_ms = f.fuse_ms;
  copy.route_ms = f.route_ms;
  if (f.world_grid && (f.time_s - m.last_grid_copy_s >= 1.0 || !m.grid)) {
    m.last_grid_copy_s = f.time_s;
    m.grid = std::make_shared<const mapping::WorldGrid>(*f.world_grid);
    copy.world_grid = m.grid;
  }
  if (m.options.recorded) {  // every frame onto the timeline; the replay waits for it
    m.encode(copy);
    return;
  }
  {
    const std::lock_guard lock(m.frame_mutex);
    m.pending = std::move(copy);  // replaces a frame not yet encoded
  }
  m.frame_ready.notify_one();
}

void LiveView::onEnd(const behavior::MissionResult& r, const mapping::WorldGrid& grid) {
  Impl& m = *impl_;
  const double t = m.last_time_s.load();
  m.publishMap(grid, t);
  const std::string end = fmt::format("{{\"status\": \"{}\", \"reason\": {}}}", behavior::toString(r.status),
                                      io::jsonString(r.reason));
  if (m.options.recorded) {
    m.end_json = end;  // shown with the slider; the page's stream stays open to seek
  } else {
    m.hub.publish("end", end);
  }
  std::string state = m.hub.latest("state");
  if (const std::size_t at = state.find("\"running\": true"); at != std::string::npos) {
    state.replace(at, 15, "\"running\": false");
    m.publish("state", t, state);
  }
}

void LiveView::openTimeline(const std::string& summary) {
  Impl& m = *impl_;
  if (!m.options.recorded) throw InternalError("LiveView::openTimeline needs LiveViewOptions::recorded");
  const auto [first_s, last_s] = m.timeline.span();
  nlohmann::json j{{"start_s", first_s}, {"end_s", last_s}, {"summary", summary}, {"megabytes", m.timeline.bytes() / 1e6}};
  if (!m.end_json.empty()) j["end"] = nlohmann::json::parse(m.end_json);
  m.timeline_open = true;
  m.hub.publish("timeline", j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

}  // namespace stereonav::viewer
