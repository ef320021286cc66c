// The load generator behind `scadas serve bench` (server.hpp): one thread and
// one Beast WebSocket connection per page, on loopback only. Each page runs
// its operations asynchronously on its own io_context for a bounded time, so
// a server that stops answering is a counted "dropped" reply, not a hang.
#include "scadas/server/server.hpp"  // first, as in server.cpp: it brings <utility>, which
                                     // Boost 1.74's asio/awaitable.hpp needs but lacks

#include <algorithm>
#include <boost/asio.hpp>
#include <boost/beast.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cmath>
#include <optional>
#include <thread>

namespace scadas {

namespace {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using SteadyClock = std::chrono::steady_clock;

// What a driver says in a session: proposals, questions, and answers to
// whatever is pending (on a shared conversation, often another page's).
const std::vector<std::string>& DefaultUtterances() {
  static const std::vector<std::string> kWords = {
      "could you recommend a safe speed for this road",
      "what is my set speed",
      "yes go ahead",
      "set the speed to 25",
      "no thanks",
      "what speed do you recommend for this road",
      "yes",
      "set the following distance to 3",
      "yes please",
  };
  return kWords;
}

struct PageResult {
  bool connected = false;
  long turns = 0, errors = 0, dropped = 0;
  std::vector<double> latency_ms, server_ms;
  std::vector<std::string> errors_seen;
  std::optional<SteadyClock::time_point> first_send, last_reply;
};

class Page {
 public:
  Page(int index, const ServerLoadOptions& o) : index_(index), o_(o), ws_(ioc_) {}

  // Connects and waits for the server's "hello" (which names this page).
  void Connect() {
    const auto timeout = o_.reply_timeout_s;
    tcp::endpoint ep(asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(o_.port));
    beast::error_code ec =
        Await([&](auto h) { beast::get_lowest_layer(ws_).async_connect(ep, h); }, timeout);
    if (ec) return Error("connect: " + ec.message());
    ws_.read_message_max(64 * 1024 * 1024);
    const std::string target = o_.token.empty() ? "/ws" : "/ws?token=" + o_.token;
    ec = Await(
        [&](auto h) { ws_.async_handshake("127.0.0.1:" + std::to_string(o_.port), target, h); },
        timeout);
    if (ec) return Error("handshake: " + ec.message());
    const auto deadline = SteadyClock::now() + Seconds(timeout);
    while (true) {
      std::optional<std::string> text = ReadUntil(deadline);
      if (!text) return Error("no hello from the server");
      nlohmann::json m = nlohmann::json::parse(*text, nullptr, false);
      if (m.is_object() && m.value("type", "") == "hello" && m["client"].is_number_integer()) {
        client_ = m["client"].get<int>();
        r.connected = true;
        return;
      }
    }
  }

  // Sends turns one at a time until `end` or the turn limit.
  void Run(SteadyClock::time_point end) {
    const std::vector<std::string>& words =
        o_.utterances.empty() ? DefaultUtterances() : o_.utterances;
    for (long n = 0; n < o_.max_turns_per_client && SteadyClock::now() < end; ++n) {
      const std::string& said = words[(index_ + n) % words.size()];
      const std::string id = "load-" + std::to_string(index_) + "-" + std::to_string(n);
      // Every page gets every turn; only a message carrying this id is parsed.
      const std::string marker = "\"id\":\"" + id + "\"";
      const std::string out =
          nlohmann::json{{"type", "utterance"}, {"text", said}, {"id", id}}.dump();
      const auto sent = SteadyClock::now();
      if (!r.first_send) r.first_send = sent;
      ws_.text(true);
      beast::error_code ec =
          Await([&](auto h) { ws_.async_write(asio::buffer(out), h); }, o_.reply_timeout_s);
      if (ec) return Error("send: " + ec.message());
      std::optional<std::string> reply;
      while ((reply = ReadUntil(sent + Seconds(o_.reply_timeout_s)))) {
        if (reply->find(marker) != std::string::npos) break;
      }
      if (!reply) {
        if (read_error_ == asio::error::timed_out) {
          ++r.dropped;
          return Note("no reply to '" + said + "' within " + std::to_string(o_.reply_timeout_s) +
                      " s");
        }
        return Error("connection lost: " + read_error_.message());
      }
      const auto got = SteadyClock::now();
      nlohmann::json m = nlohmann::json::parse(*reply, nullptr, false);
      if (!m.is_object()) {
        Error("a reply that is not JSON");
      } else if (m.value("type", "") == "error") {
        Error("error reply to '" + said + "': " + m["error"].value("message", "?"));
        std::this_thread::sleep_for(std::chrono::milliseconds(50));  // not a hot loop of "busy"
      } else if (m.value("type", "") != "turn" || m.value("client", -1) != client_ ||
                 !m["trace"].is_object() || m["trace"].value("utterance", "") != said) {
        Error("the reply to " + id + " is not the turn it sent: " + reply->substr(0, 200));
      } else {
        ++r.turns;
        r.latency_ms.push_back(std::chrono::duration<double, std::milli>(got - sent).count());
        if (m["server_ms"].is_number()) r.server_ms.push_back(m["server_ms"].get<double>());
        r.last_reply = got;
      }
    }
  }

  void Close() {
    if (!r.connected || read_error_) return;
    Await([&](auto h) { ws_.async_close(websocket::close_code::normal, h); }, 2);
  }

  PageResult r;

 private:
  static SteadyClock::duration Seconds(double s) {
    return std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(s));
  }

  // Starts one asynchronous operation and runs this page's io_context until
  // it completes or `timeout_s` passes (then the socket is closed, which ends
  // the operation with an error; the page is finished after that).
  template <class Start>
  beast::error_code Await(Start start, double timeout_s) {
    std::optional<beast::error_code> done;
    start([&done](beast::error_code ec, auto&&...) { done = ec; });
    ioc_.restart();
    ioc_.run_for(Seconds(timeout_s));
    if (done) return *done;
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().close(ignored);
    ioc_.restart();
    ioc_.run();
    return asio::error::timed_out;
  }

  // The next text message before `deadline` (binary camera frames skipped);
  // nullopt with read_error_ set on timeout or a closed connection.
  std::optional<std::string> ReadUntil(SteadyClock::time_point deadline) {
    while (true) {
      const double left = std::chrono::duration<double>(deadline - SteadyClock::now()).count();
      if (left <= 0) {
        read_error_ = asio::error::timed_out;
        return std::nullopt;
      }
      buffer_.clear();
      read_error_ = Await([&](auto h) { ws_.async_read(buffer_, h); }, left);
      if (read_error_) return std::nullopt;
      if (ws_.got_text()) return beast::buffers_to_string(buffer_.data());
    }
  }

  void Note(const std::string& what) {
    if (r.errors_seen.size() < 3)
      r.errors_seen.push_back("page " + std::to_string(index_) + ": " + what);
  }
  void Error(const std::string& what) {
    ++r.errors;
    Note(what);
  }

  int index_;
  const ServerLoadOptions& o_;
  asio::io_context ioc_;
  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  beast::error_code read_error_;
  int client_ = -1;  // the server's number for this page
};

// Nearest-rank percentile of an unsorted sample (0 for none).
double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  size_t rank = static_cast<size_t>(std::ceil(p * static_cast<double>(v.size())));
  return v[std::clamp<size_t>(rank, 1, v.size()) - 1];
}

}  // namespace

Result<ServerLoadResult> RunServerLoad(const ServerLoadOptions& o) {
  if (o.port <= 0 || o.port > 65535) return Status::InvalidArgument("port must be 1..65535");
  if (o.clients < 1 || o.clients > 1000) return Status::InvalidArgument("clients must be 1..1000");
  if (!(o.seconds > 0) || o.seconds > 3600)
    return Status::InvalidArgument("seconds must be above 0 and at most 3600");
  if (!(o.reply_timeout_s > 0)) return Status::InvalidArgument("the reply timeout must be above 0");
  std::vector<std::unique_ptr<Page>> pages;
  for (int i = 0; i < o.clients; ++i) {
    pages.push_back(std::make_unique<Page>(i, o));
    pages.back()->Connect();  // all connected before the first turn: 50 really at once
  }
  const auto end = SteadyClock::now() + std::chrono::duration_cast<SteadyClock::duration>(
                                            std::chrono::duration<double>(o.seconds));
  std::vector<std::thread> threads;
  for (auto& p : pages) {
    if (!p->r.connected) continue;
    threads.emplace_back([&p, end] {
      p->Run(end);
      p->Close();
    });
  }
  for (std::thread& t : threads) t.join();

  ServerLoadResult out;
  std::vector<double> latency, server;
  std::optional<SteadyClock::time_point> first, last;
  for (const auto& p : pages) {
    const PageResult& r = p->r;
    out.clients += r.connected ? 1 : 0;
    out.turns += r.turns;
    out.errors += r.errors;
    out.dropped += r.dropped;
    latency.insert(latency.end(), r.latency_ms.begin(), r.latency_ms.end());
    server.insert(server.end(), r.server_ms.begin(), r.server_ms.end());
    for (const std::string& e : r.errors_seen)
      if (out.first_errors.size() < 10) out.first_errors.push_back(e);
    if (r.first_send && (!first || *r.first_send < *first)) first = r.first_send;
    if (r.last_reply && (!last || *r.last_reply > *last)) last = r.last_reply;
  }
  if (first && last) out.seconds = std::chrono::duration<double>(*last - *first).count();
  if (out.seconds > 0) out.turns_per_s = static_cast<double>(out.turns) / out.seconds;
  out.p50_ms = Percentile(latency, 0.50);
  out.p99_ms = Percentile(latency, 0.99);
  out.max_ms = latency.empty() ? 0 : *std::max_element(latency.begin(), latency.end());
  out.server_p50_ms = Percentile(server, 0.50);
  out.server_p99_ms = Percentile(server, 0.99);
  return out;
}

nlohmann::json ToJson(const ServerLoadResult& r) {
  auto round = [](double v, double f) { return std::round(v * f) / f; };
  return {{"clients", r.clients},
          {"turns", r.turns},
          {"errors", r.errors},
          {"dropped", r.dropped},
          {"seconds", round(r.seconds, 100)},
          {"turns_per_s", round(r.turns_per_s, 10)},
          {"p50_ms", round(r.p50_ms, 100)},
          {"p99_ms", round(r.p99_ms, 100)},
          {"max_ms", round(r.max_ms, 100)},
          {"server_p50_ms", round(r.server_p50_ms, 1000)},
          {"server_p99_ms", round(r.server_p99_ms, 1000)},
          {"first_errors", r.first_errors}};
}

}  // namespace scadas
