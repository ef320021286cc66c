// Test helpers for scadas serve over real loopback sockets (server_test,
// server_load_test): blocking HTTP and WebSocket clients (Beast) and a
// fixture that starts a server on a free port driving a virtual car.
#pragma once

#include <gtest/gtest.h>

#include <boost/asio.hpp>
#include <boost/beast.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "scadas/agent/agent.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/memory/scene_memory.hpp"
#include "scadas/server/server.hpp"
#include "scadas/sim/virtual_vehicle.hpp"

namespace scadas::test {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using nlohmann::json;

inline constexpr const char* kAsk = "what speed do you recommend for this road";

struct HttpResult {
  int status = 0;
  std::string content_type;
  std::string body;
  json Json() const { return json::parse(body, nullptr, false); }
};

inline HttpResult Http(int port, http::verb method, const std::string& target,
                       const std::string& body = "",
                       std::vector<std::pair<std::string, std::string>> headers = {}) {
  asio::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.connect(
      tcp::endpoint(asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)));
  http::request<http::string_body> req{method, target, 11};
  req.set(http::field::host, "127.0.0.1:" + std::to_string(port));
  for (const auto& [k, v] : headers) req.set(k, v);
  if (!body.empty() || method == http::verb::post) {
    req.set(http::field::content_type, "application/json");
    req.body() = body;
    req.prepare_payload();
  }
  http::write(stream, req);
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.body_limit(64 * 1024 * 1024);
  beast::error_code ec;
  http::read(stream, buffer, parser, ec);
  HttpResult r;
  if (ec) return r;
  r.status = static_cast<int>(parser.get().result_int());
  r.content_type = std::string(parser.get()[http::field::content_type]);
  r.body = parser.get().body();
  return r;
}

inline void ExpectErrorShape(const HttpResult& r, int status, const std::string& type) {
  EXPECT_EQ(r.status, status) << r.body;
  json j = r.Json();
  ASSERT_TRUE(j.is_object()) << r.body;
  ASSERT_TRUE(j.contains("error")) << r.body;
  EXPECT_TRUE(j["error"]["message"].is_string());
  EXPECT_FALSE(j["error"]["message"].get<std::string>().empty());
  EXPECT_EQ(j["error"]["type"], type) << r.body;
}

// A blocking WebSocket client with a read timeout.
class WsClient {
 public:
  explicit WsClient(int port, const std::string& target = "/ws", const std::string& origin = "")
      : ws_(ioc_) {
    beast::get_lowest_layer(ws_).connect(
        tcp::endpoint(asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)));
    ws_.set_option(websocket::stream_base::decorator([origin](websocket::request_type& req) {
      if (!origin.empty()) req.set(http::field::origin, origin);
    }));
    ws_.read_message_max(64 * 1024 * 1024);
    ws_.handshake("127.0.0.1:" + std::to_string(port), target, ec_);
  }
  bool ok() const { return !ec_; }
  void SendText(const std::string& s) {
    ws_.text(true);
    ws_.write(asio::buffer(s), ec_);
  }
  void SendJson(const json& j) { SendText(j.dump()); }
  void SendBinary(const std::string& s) {
    ws_.binary(true);
    ws_.write(asio::buffer(s), ec_);
  }
  // The next text message (binary frames are counted and skipped); null on
  // timeout or a closed connection.
  json Next(double timeout_s = 10) {
    while (true) {
      beast::flat_buffer buf;
      beast::get_lowest_layer(ws_).expires_after(
          std::chrono::duration_cast<std::chrono::steady_clock::duration>(
              std::chrono::duration<double>(timeout_s)));
      // Asynchronous, because the stream's timer applies only to asynchronous
      // reads: a blocking read would wait forever for a server that is silent.
      ws_.async_read(buf, [this](beast::error_code ec, std::size_t) { ec_ = ec; });
      ioc_.restart();
      ioc_.run();
      if (ec_) return nullptr;
      if (!ws_.got_text()) {
        ++binary_frames;
        continue;
      }
      return json::parse(beast::buffers_to_string(buf.data()), nullptr, false);
    }
  }
  // The next message of `type`, skipping others.
  json NextOf(const std::string& type, double timeout_s = 10) {
    auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < deadline) {
      json m = Next(timeout_s);
      if (m.is_null()) return nullptr;
      if (m.value("type", "") == type) return m;
    }
    return nullptr;
  }
  beast::error_code error() const { return ec_; }
  int binary_frames = 0;

 private:
  asio::io_context ioc_;
  websocket::stream<beast::tcp_stream> ws_;
  beast::error_code ec_;
};

// A server on a free port driving a virtual downtown car (35 mph limit).
class ServerTest : public ::testing::Test {
 protected:
  void StartServer(ServerOptions o = {}, SceneMemory* memory = nullptr,
                   AgentModules modules = MakeLocalModules()) {
    Result<Telemetry> start = PresetTelemetry("downtown");
    ASSERT_TRUE(start.ok());
    vehicle_ = std::make_unique<VirtualVehicle>(*start);
    AgentOptions ao;
    ao.memory = memory;
    agent_ = std::make_unique<Agent>(std::move(modules), vehicle_.get(), nullptr, ao);
    SceneFacts scene;
    scene.road_type = RoadType::kUrban;
    scene.weather = Weather::kClear;
    scene.light = Light::kDay;
    scene.traffic = Traffic::kModerate;
    scene.visibility_m = 1000;
    DriveSession s;
    s.agent = agent_.get();
    s.vehicle = vehicle_.get();
    s.memory = memory;
    s.recognizer = recognizer_;
    s.make_input = [scene](const std::string& u) { return TurnInput{u, scene, std::nullopt}; };
    s.info = {{"mode", "virtual"}, {"scenario", "downtown"}};
    o.port = 0;
    Result<std::unique_ptr<Server>> server = Server::Start(std::move(s), o);
    ASSERT_TRUE(server.ok()) << server.status().ToString();
    server_ = std::move(*server);
    port_ = server_->port();
  }
  void TearDown() override {
    server_.reset();
    agent_.reset();
  }
  HttpResult Post(const std::string& target, const std::string& body) {
    return Http(port_, http::verb::post, target, body);
  }
  HttpResult Get(const std::string& target) { return Http(port_, http::verb::get, target); }

  std::unique_ptr<VirtualVehicle> vehicle_;
  std::unique_ptr<Agent> agent_;
  std::unique_ptr<Server> server_;
  int port_ = 0;
  SpeechRecognizer* recognizer_ = nullptr;  // push-to-talk heard by this (set before StartServer)
};

}  // namespace scadas::test
