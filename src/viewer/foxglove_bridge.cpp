#include "stereonav/viewer/foxglove_bridge.hpp"

#include <cmath>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <atomic>
#include <thread>
#include <vector>

#include <boost/asio.hpp>
#include <boost/beast.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "stereonav/core/error.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/log/foxglove_messages.hpp"

namespace stereonav::viewer {
namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace ws = beast::websocket;
using tcp = net::ip::tcp;

constexpr const char* kSubprotocol = "foxglove.websocket.v1";

// The channels, with the schemas the MCAP logs use (log/foxglove_messages.hpp).
struct ChannelInfo {
  int id;
  const char* topic;
  log::FoxgloveSchema schema;
};
const ChannelInfo kChannels[] = {{1, "/camera/left", log::compressedImageSchema()},
                                 {2, "/pose", log::poseInFrameSchema()},
                                 {3, "/map", log::gridSchema()}};

/// One client: its subscriptions (subscription id -> channel) and its queue of messages to send.
class Session : public std::enable_shared_from_this<Session> {
 public:
  explicit Session(tcp::socket socket) : ws_(std::move(socket)) {}

  void start(const std::vector<std::string>& hello) {
    beast::http::async_read(ws_.next_layer(), buffer_, request_,
                            [self = shared_from_this(), hello](beast::error_code ec, std::size_t) {
                              if (!ec) self->accept(hello);
                            });
  }

  /// Queues a message data frame for `channel` if subscribed; keeps at most one unsent per channel.
  void publish(int channel, std::uint64_t time_ns, const std::string& payload) {
    int subscription = -1;
    for (const auto& [sub, ch] : subscriptions_)
      if (ch == channel) subscription = sub;
    if (subscription < 0 || !open_) return;
    std::string frame(1 + 4 + 8, '\0');
    frame[0] = 1;  // MESSAGE_DATA
    const auto sub = static_cast<std::uint32_t>(subscription);
    for (int b = 0; b < 4; ++b) frame[1 + b] = static_cast<char>((sub >> (8 * b)) & 0xff);
    for (int b = 0; b < 8; ++b) frame[5 + b] = static_cast<char>((time_ns >> (8 * b)) & 0xff);
    frame += payload;
    for (auto it = queue_.begin(); it != queue_.end(); ++it) {
      if (it->channel == channel && !(writing_ && it == queue_.begin())) {
        it->data = std::move(frame);  // the newest replaces one not yet sent
        return;
      }
    }
    send(Outgoing{channel, true, std::move(frame)});
  }

 private:
  struct Outgoing {
    int channel;  ///< 0: a text (JSON) message
    bool binary;
    std::string data;
  };

  void accept(const std::vector<std::string>& hello) {
    const std::string offered(request_[beast::http::field::sec_websocket_protocol]);
    if (offered.find(kSubprotocol) == std::string::npos) return;  // not a Foxglove client: close
    ws_.set_option(ws::stream_base::decorator([](ws::response_type& res) {
      res.set(beast::http::field::sec_websocket_protocol, kSubprotocol);
    }));
    ws_.read_message_max(64 * 1024);  // client operations are small JSON texts
    ws_.async_accept(request_, [self = shared_from_this(), hello](beast::error_code ec) {
      if (ec) return;
      self->open_ = true;
      for (const std::string& h : hello) self->send(Outgoing{0, false, h});
      self->read();
    });
  }

  void read() {
    ws_.async_read(in_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {
        self->open_ = false;
        return;
      }
      self->handle(beast::buffers_to_string(self->in_.data()));
      self->in_.consume(self->in_.size());
      self->read();
    });
  }

  /// subscribe / unsubscribe; anything else is answered with a status message.
  void handle(const std::string& text) {
    const nlohmann::json op = nlohmann::json::parse(text, nullptr, false);
    const auto status = [&](const std::string& message) {
      send(Outgoing{0, false, nlohmann::json{{"op", "status"}, {"level", 2}, {"message", message}}.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)});
    };
    if (op.is_discarded() || !op.is_object() || !op.contains("op") || !op["op"].is_string()) {
      status("expected a JSON operation");
      return;
    }
    const std::string name = op["op"];
    if (name == "subscribe" && op.contains("subscriptions") && op["subscriptions"].is_array()) {
      for (const auto& s : op["subscriptions"]) {
        if (!s.is_object() || !s.contains("id") || !s.contains("channelId") || !s["id"].is_number_integer() ||
            !s["channelId"].is_number_integer()) {
          status("subscribe: each subscription needs integer id and channelId");
          continue;
        }
        if (subscriptions_.size() < 64) subscriptions_[s["id"].get<int>()] = s["channelId"].get<int>();
      }
    } else if (name == "unsubscribe" && op.contains("subscriptionIds") && op["subscriptionIds"].is_array()) {
      for (const auto& id : op["subscriptionIds"])
        if (id.is_number_integer()) subscriptions_.erase(id.get<int>());
    } else {
      status("unsupported operation: " + name);
    }
  }

  void send(Outgoing message) {
    if (queue_.size() >= 32) return;  // a client far behind: drop rather than grow
    queue_.push_back(std::move(message));
    if (!writing_) write();
  }

  void write() {
    writing_ = true;
    ws_.binary(queue_.front().binary);
    ws_.async_write(net::buffer(queue_.front().data), [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->queue_.pop_front();
      self->writing_ = false;
      if (ec) {
        self->open_ = false;
        self->queue_.clear();
        return;
      }
      if (!self->queue_.empty()) self->write();
    });
  }

  ws::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_, in_;
  beast::http::request<beast::http::string_body> request_;
  std::map<int, int> subscriptions_;
  std::deque<Outgoing> queue_;
  bool writing_ = false, open_ = false;
};

}  // namespace

struct FoxgloveBridge::Impl {
  net::io_context io{1};
  tcp::acceptor acceptor{io};
  std::thread thread;
  std::string host;
  int port = 0;
  std::vector<std::string> hello;  ///< serverInfo and advertise, sent to every new client
  std::vector<std::weak_ptr<Session>> sessions;  ///< touched on the io thread only
  std::atomic<int> clients{0};                   ///< connections accepted and not yet closed (about)
  double last_grid_s = -1e9;

  /// Runs `encode` on the io thread (not the mission's) and sends its result on `channel`.
  template <class Encode>
  void publishLater(int channel, double time_s, Encode encode) {
    if (clients.load() == 0) return;
    net::post(io, [this, channel, time_s, encode = std::move(encode)] { publishNow(channel, time_s, encode()); });
  }

  void acceptNext() {
    acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
      if (ec) return;
      auto session = std::make_shared<Session>(std::move(socket));
      sessions.push_back(session);
      clients = static_cast<int>(sessions.size());
      session->start(hello);
      acceptNext();
    });
  }

  /// On the io thread: sends the message to the subscribers.
  void publishNow(int channel, double time_s, const std::string& payload) {
    const auto ns = static_cast<std::uint64_t>(std::max(0.0, time_s) * 1e9);
    std::erase_if(sessions, [](const std::weak_ptr<Session>& s) { return s.expired(); });
    clients = static_cast<int>(sessions.size());
    for (const auto& w : sessions)
      if (const auto s = w.lock()) s->publish(channel, ns, payload);
  }
};

FoxgloveBridge::FoxgloveBridge(const ServeAddress& address) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  if (!isLoopback(address.host)) {
    throw Error(fmt::format("--foxglove {}:{}: the Foxglove bridge has no token, so it listens on loopback only "
                            "(reach it through an SSH tunnel)",
                            address.host, address.port));
  }
  m.host = address.host == "localhost" ? "127.0.0.1" : address.host;
  beast::error_code ec;
  const auto ip = net::ip::make_address(m.host, ec);
  if (!ec) m.acceptor.open(ip.is_v6() ? tcp::v6() : tcp::v4(), ec);
  if (!ec) m.acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) m.acceptor.bind(tcp::endpoint(ip, static_cast<unsigned short>(address.port)), ec);
  if (!ec) m.acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec) {
    throw Error(fmt::format("--foxglove {}:{}: cannot listen there ({})", address.host, address.port, ec.message()));
  }
  m.port = m.acceptor.local_endpoint().port();
  nlohmann::json channels = nlohmann::json::array();
  for (const ChannelInfo& c : kChannels) {
    channels.push_back({{"id", c.id}, {"topic", c.topic}, {"encoding", "json"}, {"schemaName", c.schema.name},
                        {"schema", c.schema.json}, {"schemaEncoding", "jsonschema"}});
  }
  // serverInfo first, then advertise.
  m.hello.push_back(nlohmann::json{{"op", "serverInfo"}, {"name", "stereonav"}, {"capabilities", nlohmann::json::array()},
                                   {"supportedEncodings", {"json"}}}
                        .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  m.hello.push_back(nlohmann::json{{"op", "advertise"}, {"channels", channels}}.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  m.acceptNext();
  m.thread = std::thread([&m] { m.io.run(); });
}

FoxgloveBridge::~FoxgloveBridge() {
  impl_->io.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

std::string FoxgloveBridge::url() const { return fmt::format("ws://{}:{}", impl_->host, impl_->port); }
int FoxgloveBridge::port() const { return impl_->port; }

void FoxgloveBridge::onCycle(const behavior::CycleRecord& c) {
  impl_->publishLater(2, c.time_s, [t = c.time_s, p = c.estimated] { return log::poseInFrameJson(t, "world", p); });
}

void FoxgloveBridge::onFrame(const behavior::FrameRecord& f) {
  if (impl_->clients.load() == 0) return;
  impl_->publishLater(1, f.time_s, [t = f.time_s, left = *f.left] {
    std::vector<std::uint8_t> jpeg;
    cv::imencode(".jpg", io::toMat(left), jpeg, {cv::IMWRITE_JPEG_QUALITY, 80});
    return log::compressedImageJson(t, "camera_left", "jpeg", jpeg);
  });
  if (f.world_grid && f.time_s - impl_->last_grid_s >= 1.0) {
    impl_->last_grid_s = f.time_s;
    impl_->publishLater(3, f.time_s, [t = f.time_s, grid = std::make_shared<const mapping::WorldGrid>(*f.world_grid)] {
      return log::gridJson(*grid, t);
    });
  }
}

void FoxgloveBridge::onEnd(const behavior::MissionResult& r, const mapping::WorldGrid& g) {
  impl_->publishLater(3, r.time_s, [t = r.time_s, grid = std::make_shared<const mapping::WorldGrid>(g)] {
    return log::gridJson(*grid, t);
  });
}

}  // namespace stereonav::viewer
