// scadas serve: HTTP + WebSocket on Boost.Beast. One network thread runs
// every socket; the engine thread (engine.cpp) runs every turn. Handlers
// never throw: Dispatch turns an exception into a 500 in the one error shape.
#include "scadas/server/server.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast.hpp>
#include <boost/beast/websocket.hpp>
#include <climits>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "engine.hpp"
#include "web_assets.hpp"

namespace scadas {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace asio = boost::asio;
using tcp = asio::ip::tcp;

namespace server {
namespace {

// ---------------------------------------------------------------- replies

struct Reply {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  bool close = false;
};

nlohmann::json ErrorJson(const std::string& message, const std::string& type) {
  return {{"error", {{"message", message}, {"type", type}}}};
}

Reply JsonReply(int status, const nlohmann::json& j) {
  return {status, "application/json",
          j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), false};
}

Reply ErrorReply(int status, const std::string& message, const std::string& type) {
  return JsonReply(status, ErrorJson(message, type));
}

// A Status as the HTTP status and error type it means.
std::pair<int, std::string> HttpOf(const Status& s) {
  switch (s.code()) {
    case Status::Code::kInvalidArgument:
    case Status::Code::kOutOfRange:
      return {400, "invalid_request_error"};
    case Status::Code::kNotFound:
      return {404, "not_found_error"};
    case Status::Code::kFailedPrecondition:
      return {409, "conflict_error"};
    case Status::Code::kUnavailable:
      return {503, "unavailable_error"};
    case Status::Code::kUnimplemented:
      return {501, "not_implemented_error"};
    default:
      return {500, "internal_error"};
  }
}

Reply StatusReply(const Status& s) {
  auto [code, type] = HttpOf(s);
  return ErrorReply(code, s.message(), type);
}

// ---------------------------------------------------------------- requests

struct Request {
  std::string method;
  std::string path;
  std::map<std::string, std::string> query;
  std::string body;
  std::string origin;
  std::string host;
  std::string authorization;
};

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string UrlDecode(std::string_view s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '+') {
      out += ' ';
    } else if (s[i] == '%' && i + 2 < s.size() && HexValue(s[i + 1]) >= 0 &&
               HexValue(s[i + 2]) >= 0) {
      out += static_cast<char>(HexValue(s[i + 1]) * 16 + HexValue(s[i + 2]));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

void SplitTarget(std::string_view target, std::string* path,
                 std::map<std::string, std::string>* query) {
  size_t q = target.find('?');
  *path = UrlDecode(target.substr(0, q));
  if (q == std::string_view::npos) return;
  std::string_view rest = target.substr(q + 1);
  while (!rest.empty()) {
    size_t amp = rest.find('&');
    std::string_view kv = rest.substr(0, amp);
    size_t eq = kv.find('=');
    std::string key = UrlDecode(kv.substr(0, eq));
    std::string value = eq == std::string_view::npos ? "" : UrlDecode(kv.substr(eq + 1));
    if (!key.empty()) (*query)[key] = value;
    if (amp == std::string_view::npos) break;
    rest = rest.substr(amp + 1);
  }
}

template <class Fields>
Request MakeRequest(const http::request<http::string_body, Fields>& r) {
  Request q;
  q.method = std::string(r.method_string());
  SplitTarget(std::string_view(r.target().data(), r.target().size()), &q.path, &q.query);
  q.body = r.body();
  q.origin = std::string(r[http::field::origin]);
  q.host = std::string(r[http::field::host]);
  q.authorization = std::string(r[http::field::authorization]);
  return q;
}

bool IsLoopbackHost(const std::string& host) {
  return host == "127.0.0.1" || host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

// Same-length comparison whose time does not depend on where they differ.
bool TokenEquals(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

// A message's "turn" (which proposal a confirm or cancel means). Only a whole
// number within int is one: narrowing 4294967298 would wrap it onto turn 2
// and confirm a proposal the client did not name. Absent or null: none.
bool ReadTurnNumber(const nlohmann::json& m, std::optional<int>* out) {
  if (!m.contains("turn") || m["turn"].is_null()) return true;
  const nlohmann::json& v = m["turn"];
  if (v.is_number_unsigned()) {
    if (v.get<std::uint64_t>() > static_cast<std::uint64_t>(INT_MAX)) return false;
    *out = static_cast<int>(v.get<std::uint64_t>());
    return true;
  }
  if (!v.is_number_integer()) return false;
  const std::int64_t n = v.get<std::int64_t>();
  if (n < INT_MIN || n > INT_MAX) return false;
  *out = static_cast<int>(n);
  return true;
}

}  // namespace

class WsSession;

// ---------------------------------------------------------------- the server core

class Core {
 public:
  Core(DriveSession session, ServerOptions options)
      : options_(std::move(options)),
        engine_(std::move(session), options_,
                [this](std::shared_ptr<const std::string> data, bool binary) {
                  Broadcast(std::move(data), binary);
                }) {}

  asio::io_context ioc;
  tcp::acceptor acceptor{ioc};
  const ServerOptions& options() const { return options_; }
  Engine& engine() { return engine_; }

  // Network thread: every connected page.
  void Register(const std::shared_ptr<WsSession>& s);
  void Unregister(const std::shared_ptr<WsSession>& s);
  void Broadcast(std::shared_ptr<const std::string> data, bool binary);
  void CloseAll();
  int clients() const { return clients_.load(); }
  int NextClientId() { return ++next_client_; }

  // Checks the token and the Origin; an error reply when refused.
  std::optional<Reply> Admit(const Request& r, bool api) const {
    if (api && !options_.token.empty()) {
      std::string given;
      auto it = r.query.find("token");
      if (it != r.query.end()) given = it->second;
      if (r.authorization.rfind("Bearer ", 0) == 0) given = r.authorization.substr(7);
      if (!TokenEquals(given, options_.token)) {
        return ErrorReply(401,
                          "a valid token is required (Authorization: Bearer <token> or ?token=)",
                          "authentication_error");
      }
    }
    if (!r.origin.empty() && (api || r.method != "GET")) {
      bool ok = r.origin == "http://" + r.host || r.origin == "https://" + r.host;
      for (const std::string& o : options_.allowed_origins) ok |= r.origin == o;
      if (!ok) return ErrorReply(403, "origin " + r.origin + " is not allowed", "permission_error");
    }
    return std::nullopt;
  }

  // Answers one HTTP request; `done` may be called from the engine thread.
  void Dispatch(const Request& r, std::function<void(Reply)> done);
  // One WebSocket text message from `client`.
  void OnWsMessage(const std::shared_ptr<WsSession>& s, const std::string& text);
  void SendTo(const std::weak_ptr<WsSession>& s, const nlohmann::json& j);
  void SendHello(const std::shared_ptr<WsSession>& s);
  // Engine::Post within the page's own share of the queue; false: "busy".
  bool PostFor(const std::shared_ptr<WsSession>& s, std::function<void()> task);

 private:
  using Handler = std::function<void(const Request&, std::function<void(Reply)>)>;
  struct Route {
    const char* method;
    const char* path;
    Handler handler;
  };
  const std::vector<Route>& Routes();
  void EngineTurn(TurnKind kind, const Request& r, std::function<void(Reply)> done);

  ServerOptions options_;
  Engine engine_;
  std::set<std::shared_ptr<WsSession>> sessions_;  // network thread only
  std::atomic<int> clients_{0};
  std::atomic<int> next_client_{0};
  std::vector<Route> routes_;
};

// ---------------------------------------------------------------- WebSocket session

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket socket, Core* core)
      : ws_(std::move(socket)), core_(core), id_(core->NextClientId()) {}
  int id() const { return id_; }
  // This page's messages waiting on the engine (ServerOptions::max_queued_per_client).
  // Shared with the queued tasks, which may outlive the session.
  const std::shared_ptr<std::atomic<int>>& queued() const { return queued_; }

  void Accept(http::request<http::string_body> req) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator(
        [](websocket::response_type& res) { res.set(http::field::server, "scadas"); }));
    ws_.read_message_max(core_->options().hard_message_bytes);
    ws_.async_accept(req, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return;
      self->core_->Register(self);
      self->core_->SendHello(self);
      self->Read();
    });
  }

  // Network thread. Frames are dropped for a client that is behind; a client
  // that cannot even take the text messages is disconnected.
  void Send(std::shared_ptr<const std::string> data, bool binary) {
    if (closed_) return;
    if (binary && queue_.size() > 4) return;
    if (queue_.size() > 512) {
      Close();
      return;
    }
    queue_.push_back({std::move(data), binary});
    if (queue_.size() == 1) Write();
  }

  void Close() {
    if (closed_) return;
    closed_ = true;
    ws_.async_close(websocket::close_code::going_away,
                    [self = shared_from_this()](beast::error_code) {});
  }

 private:
  struct Out {
    std::shared_ptr<const std::string> data;
    bool binary;
  };

  void Read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t n) {
      self->OnRead(ec, n);
    });
  }

  void OnRead(beast::error_code ec, std::size_t n) {
    if (ec) {
      core_->Unregister(shared_from_this());
      return;
    }
    std::string text = beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    if (!ws_.got_text()) {
      core_->SendTo(weak_from_this(),
                    {{"type", "error"},
                     {"error",
                      {{"message", "binary messages are not accepted; send JSON text"},
                       {"type", "invalid_request_error"}}}});
    } else if (n > core_->options().max_message_bytes) {
      core_->SendTo(
          weak_from_this(),
          {{"type", "error"},
           {"error",
            {{"message", "message of " + std::to_string(n) + " bytes is over the limit of " +
                             std::to_string(core_->options().max_message_bytes)},
             {"type", "payload_too_large"}}}});
    } else {
      core_->OnWsMessage(shared_from_this(), text);
    }
    Read();
  }

  void Write() {
    ws_.binary(queue_.front().binary);
    ws_.async_write(asio::buffer(*queue_.front().data),
                    [self = shared_from_this()](beast::error_code ec, std::size_t) {
                      self->queue_.pop_front();
                      if (ec) {
                        self->queue_.clear();
                        return;
                      }
                      if (!self->queue_.empty() && !self->closed_) self->Write();
                    });
  }

  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  Core* core_;
  int id_;
  std::deque<Out> queue_;
  bool closed_ = false;
  std::shared_ptr<std::atomic<int>> queued_ = std::make_shared<std::atomic<int>>(0);
};

void Core::Register(const std::shared_ptr<WsSession>& s) {
  sessions_.insert(s);
  clients_ = static_cast<int>(sessions_.size());
}

void Core::Unregister(const std::shared_ptr<WsSession>& s) {
  sessions_.erase(s);
  clients_ = static_cast<int>(sessions_.size());
}

void Core::Broadcast(std::shared_ptr<const std::string> data, bool binary) {
  asio::post(ioc, [this, data = std::move(data), binary] {
    for (const auto& s : sessions_) s->Send(data, binary);
  });
}

void Core::CloseAll() {
  for (const auto& s : sessions_) s->Close();
}

void Core::SendTo(const std::weak_ptr<WsSession>& w, const nlohmann::json& j) {
  auto data = std::make_shared<const std::string>(
      j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  asio::post(ioc, [w, data] {
    if (auto s = w.lock()) s->Send(data, false);
  });
}

void Core::SendHello(const std::shared_ptr<WsSession>& s) {
  std::weak_ptr<WsSession> w = s;
  int id = s->id();
  bool queued = engine_.Post([this, w, id] {
    nlohmann::json j = engine_.State(clients());
    j["type"] = "hello";
    j["client"] = id;
    SendTo(w, j);
    if (auto frame = engine_.LatestFrame()) {
      asio::post(ioc, [w, frame] {
        if (auto p = w.lock()) p->Send(frame, true);
      });
    }
  });
  if (!queued) {
    nlohmann::json busy = ErrorJson("the server is busy; try again", "unavailable_error");
    busy["type"] = "error";
    SendTo(w, busy);
  }
}

bool Core::PostFor(const std::shared_ptr<WsSession>& s, std::function<void()> task) {
  std::shared_ptr<std::atomic<int>> queued = s->queued();
  if (queued->fetch_add(1) >= options_.max_queued_per_client) {
    --*queued;
    return false;
  }
  // Released when the task has run, or is dropped unrun (the engine stopped).
  auto release = std::shared_ptr<void>(nullptr, [queued](void*) { --*queued; });
  return engine_.Post([task = std::move(task), release] { task(); });
}

void Core::OnWsMessage(const std::shared_ptr<WsSession>& s, const std::string& text) {
  std::weak_ptr<WsSession> w = s;
  auto error = [this, w](const std::string& message, const std::string& type,
                         const nlohmann::json& id) {
    nlohmann::json j = ErrorJson(message, type);
    j["type"] = "error";
    if (!id.is_null()) j["id"] = id;
    SendTo(w, j);
  };
  nlohmann::json m = nlohmann::json::parse(text, nullptr, false);
  if (m.is_discarded()) return error("the message is not JSON", "invalid_request_error", nullptr);
  if (!m.is_object())
    return error("the message must be a JSON object", "invalid_request_error", nullptr);
  nlohmann::json id = m.contains("id") ? m["id"] : nlohmann::json();
  if (!m.contains("type") || !m["type"].is_string()) {
    return error("the message needs a string \"type\"", "invalid_request_error", id);
  }
  const std::string type = m["type"].get<std::string>();
  if (type == "ping") return SendTo(w, {{"type", "pong"}, {"id", id}});
  if (type == "state") {
    if (!PostFor(s, [this, w] { SendTo(w, engine_.State(clients())); })) {
      error("the server is busy; try again", "unavailable_error", id);
    }
    return;
  }
  TurnKind kind;
  std::string words;
  std::optional<int> expected;
  if (type == "utterance") {
    kind = TurnKind::kUtterance;
    if (!m.contains("text") || !m["text"].is_string()) {
      return error("an utterance needs a string \"text\"", "invalid_request_error", id);
    }
    words = m["text"].get<std::string>();
  } else if (type == "confirm" || type == "cancel") {
    kind = type == "confirm" ? TurnKind::kConfirm : TurnKind::kCancel;
    if (!ReadTurnNumber(m, &expected))
      return error("\"turn\" must be a turn number", "invalid_request_error", id);
  } else {
    return error(
        "unknown message type '" + type + "' (expected utterance, confirm, cancel, state or ping)",
        "invalid_request_error", id);
  }
  int client = s->id();
  bool queued = PostFor(s, [this, kind, words, expected, id, client, error] {
    Result<nlohmann::json> r = engine_.Turn(kind, words, expected, id, client);
    if (!r.ok()) error(r.status().message(), HttpOf(r.status()).second, id);
  });
  if (!queued) error("the server is busy; try again", "unavailable_error", id);
}

// ---------------------------------------------------------------- HTTP routes

void Core::EngineTurn(TurnKind kind, const Request& r, std::function<void(Reply)> done) {
  std::string words;
  std::optional<int> expected;
  nlohmann::json id;
  if (kind == TurnKind::kUtterance || !r.body.empty()) {
    nlohmann::json j = nlohmann::json::parse(r.body, nullptr, false);
    if (j.is_discarded() || !j.is_object())
      return done(ErrorReply(400, "the body must be a JSON object", "invalid_request_error"));
    if (kind == TurnKind::kUtterance) {
      if (!j.contains("utterance") || !j["utterance"].is_string()) {
        return done(
            ErrorReply(400, "the body needs a string \"utterance\"", "invalid_request_error"));
      }
      words = j["utterance"].get<std::string>();
    }
    if (!ReadTurnNumber(j, &expected))
      return done(ErrorReply(400, "\"turn\" must be a turn number", "invalid_request_error"));
    if (j.contains("id")) id = j["id"];
  }
  auto shared_done = std::make_shared<std::function<void(Reply)>>(std::move(done));
  bool queued = engine_.Post([this, kind, words, expected, id, shared_done] {
    Result<nlohmann::json> t = engine_.Turn(kind, words, expected, id, 0);
    (*shared_done)(t.ok() ? JsonReply(200, *t) : StatusReply(t.status()));
  });
  if (!queued)
    (*shared_done)(ErrorReply(503, "the server is busy; try again", "unavailable_error"));
}

const std::vector<Core::Route>& Core::Routes() {
  if (!routes_.empty()) return routes_;
  auto on_engine = [this](std::function<Reply()> work, std::function<void(Reply)> done) {
    auto d = std::make_shared<std::function<void(Reply)>>(std::move(done));
    if (!engine_.Post([work = std::move(work), d] { (*d)(work()); })) {
      (*d)(ErrorReply(503, "the server is busy; try again", "unavailable_error"));
    }
  };
  routes_ = {
      {"GET", "/api/state",
       [this, on_engine](const Request&, std::function<void(Reply)> done) {
         on_engine([this] { return JsonReply(200, engine_.State(clients())); }, std::move(done));
       }},
      {"POST", "/api/turn",
       [this](const Request& r, std::function<void(Reply)> done) {
         EngineTurn(TurnKind::kUtterance, r, std::move(done));
       }},
      {"POST", "/api/confirm",
       [this](const Request& r, std::function<void(Reply)> done) {
         EngineTurn(TurnKind::kConfirm, r, std::move(done));
       }},
      {"POST", "/api/cancel",
       [this](const Request& r, std::function<void(Reply)> done) {
         EngineTurn(TurnKind::kCancel, r, std::move(done));
       }},
      {"GET", "/api/memory/audit",
       [this, on_engine](const Request& r, std::function<void(Reply)> done) {
         AuditFilter f;
         f.limit = 100;
         if (auto it = r.query.find("weather"); it != r.query.end()) {
           Weather w;
           if (!ParseWeather(it->second, &w))
             return done(
                 ErrorReply(400, "unknown weather '" + it->second + "'", "invalid_request_error"));
           f.weather = w;
         }
         if (auto it = r.query.find("road"); it != r.query.end()) {
           RoadType t;
           if (!ParseRoadType(it->second, &t))
             return done(
                 ErrorReply(400, "unknown road '" + it->second + "'", "invalid_request_error"));
           f.road = t;
         }
         if (auto it = r.query.find("since"); it != r.query.end()) f.since = it->second;
         if (auto it = r.query.find("decided"); it != r.query.end())
           f.decided_only = it->second != "0" && it->second != "false";
         if (auto it = r.query.find("limit"); it != r.query.end()) {
           char* end = nullptr;
           long v = std::strtol(it->second.c_str(), &end, 10);
           if (it->second.empty() || *end != '\0' || v < 1 || v > 10000) {
             return done(
                 ErrorReply(400, "limit must be an integer 1..10000", "invalid_request_error"));
           }
           f.limit = static_cast<int>(v);
         }
         on_engine(
             [this, f] {
               Result<nlohmann::json> a = engine_.Audit(f);
               return a.ok() ? JsonReply(200, *a) : StatusReply(a.status());
             },
             std::move(done));
       }},
      {"GET", "/api/frame.jpg",
       [this, on_engine](const Request&, std::function<void(Reply)> done) {
         on_engine(
             [this] {
               auto f = engine_.LatestFrame();
               if (!f)
                 return ErrorReply(404, "no camera frame yet (the virtual vehicle has no camera)",
                                   "not_found_error");
               return Reply{200, "image/jpeg", *f, false};
             },
             std::move(done));
       }},
  };
  return routes_;
}

void Core::Dispatch(const Request& r, std::function<void(Reply)> done) {
  try {
    const bool api = r.path.rfind("/api/", 0) == 0;
    if (std::optional<Reply> refused = Admit(r, api)) return done(std::move(*refused));
    bool path_known = false;
    for (const Route& route : Routes()) {
      if (r.path != route.path) continue;
      path_known = true;
      if (r.method == route.method) return route.handler(r, done);
    }
    if (path_known)
      return done(ErrorReply(405, "method " + r.method + " is not allowed on " + r.path,
                             "invalid_request_error"));
    if (!api && (r.method == "GET" || r.method == "HEAD")) {
      std::string name = r.path == "/" ? "index.html" : r.path.substr(1);
      if (const WebAsset* a = FindWebAsset(name))
        return done(Reply{200, a->content_type, std::string(a->data), false});
    }
    done(ErrorReply(404, "no such resource: " + r.path, "not_found_error"));
  } catch (const std::exception& e) {
    spdlog::error("serve: {} {} failed: {}", r.method, r.path, e.what());
    done(ErrorReply(500, std::string("internal error: ") + e.what(), "internal_error"));
  } catch (...) {
    done(ErrorReply(500, "internal error", "internal_error"));
  }
}

// ---------------------------------------------------------------- HTTP session

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket socket, Core* core) : stream_(std::move(socket)), core_(core) {}

  void Read() {
    parser_.emplace();
    parser_->body_limit(core_->options().max_body_bytes);
    parser_->header_limit(16 * 1024);
    stream_.expires_after(std::chrono::seconds(60));
    http::async_read(
        stream_, buffer_, *parser_,
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->OnRead(ec); });
  }

 private:
  void OnRead(beast::error_code ec) {
    if (ec == http::error::end_of_stream || ec == beast::error::timeout ||
        ec == asio::error::operation_aborted) {
      beast::error_code ignored;
      stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
      return;
    }
    if (ec == http::error::body_limit) {
      return Write(ErrorReply(413,
                              "request body over the limit of " +
                                  std::to_string(core_->options().max_body_bytes) + " bytes",
                              "payload_too_large"),
                   11, false);
    }
    if (ec == http::error::header_limit) {
      return Write(ErrorReply(431, "request headers too large", "invalid_request_error"), 11,
                   false);
    }
    if (ec) {
      if (ec.category() == http::make_error_code(http::error::bad_target).category()) {
        return Write(
            ErrorReply(400, "malformed HTTP request: " + ec.message(), "invalid_request_error"), 11,
            false);
      }
      return;  // the peer went away
    }
    http::request<http::string_body> req = parser_->release();
    if (websocket::is_upgrade(req)) {
      Request r = MakeRequest(req);
      if (r.path != "/ws")
        return Write(ErrorReply(404, "WebSocket lives at /ws", "not_found_error"), req.version(),
                     false);
      // WebSocket clients from other sites are refused even without a token.
      Request check = r;
      check.method = "WS";
      if (std::optional<Reply> refused = core_->Admit(check, true))
        return Write(std::move(*refused), req.version(), false);
      stream_.expires_never();
      std::make_shared<WsSession>(stream_.release_socket(), core_)->Accept(std::move(req));
      return;
    }
    const unsigned version = req.version();
    const bool keep_alive = req.keep_alive();
    const bool head = req.method() == http::verb::head;
    Request r = MakeRequest(req);
    auto self = shared_from_this();
    core_->Dispatch(r, [self, version, keep_alive, head](Reply reply) {
      asio::post(self->stream_.get_executor(),
                 [self, reply = std::move(reply), version, keep_alive, head]() mutable {
                   if (head) reply.body.clear();
                   self->Write(std::move(reply), version, keep_alive);
                 });
    });
  }

  void Write(Reply reply, unsigned version, bool keep_alive) {
    auto res = std::make_shared<http::response<http::string_body>>(
        static_cast<http::status>(reply.status), version);
    res->set(http::field::server, "scadas");
    res->set(http::field::content_type, reply.content_type);
    res->set(http::field::cache_control, "no-store");
    res->set("X-Content-Type-Options", "nosniff");
    res->body() = std::move(reply.body);
    res->keep_alive(keep_alive && !reply.close);
    res->prepare_payload();
    http::async_write(stream_, *res,
                      [self = shared_from_this(), res](beast::error_code ec, std::size_t) {
                        if (ec) return;
                        if (!res->keep_alive()) {
                          beast::error_code ignored;
                          self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
                          return;
                        }
                        self->Read();
                      });
  }

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  Core* core_;
};

void Accept(Core* core) {
  core->acceptor.async_accept(asio::make_strand(core->ioc),
                              [core](beast::error_code ec, tcp::socket socket) {
                                if (ec) {
                                  if (ec == asio::error::operation_aborted) return;
                                  spdlog::warn("serve: accept failed: {}", ec.message());
                                } else {
                                  // A turn's reply follows the telemetry sent just
                                  // before it: with Nagle it would wait for the
                                  // page's delayed ACK (40 ms a turn).
                                  beast::error_code ignored;
                                  socket.set_option(tcp::no_delay(true), ignored);
                                  std::make_shared<HttpSession>(std::move(socket), core)->Read();
                                }
                                Accept(core);
                              });
}

}  // namespace server

// ---------------------------------------------------------------- Server

struct Server::Impl {
  std::unique_ptr<server::Core> core;
  std::thread net;
  std::mutex mu;
  std::condition_variable cv;
  bool stopped = false;
  int port = 0;
  std::string host;
};

Server::Server(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Server::~Server() { Stop(); }

Result<std::unique_ptr<Server>> Server::Start(DriveSession session, ServerOptions options) {
  if (session.agent == nullptr || session.vehicle == nullptr) {
    return Status::InvalidArgument("the server needs an agent and a vehicle");
  }
  if (options.port < 0 || options.port > 65535)
    return Status::InvalidArgument("port must be 0..65535");
  if (!server::IsLoopbackHost(options.host) && options.token.empty()) {
    return Status::InvalidArgument(
        "binding " + options.host +
        " (beyond this machine) needs a token: pass --token or set SCADAS_TOKEN");
  }
  auto impl = std::make_unique<Impl>();
  impl->host = options.host;
  const std::string host = options.host == "localhost" ? "127.0.0.1" : options.host;
  impl->core = std::make_unique<server::Core>(std::move(session), std::move(options));
  server::Core* core = impl->core.get();
  beast::error_code ec;
  asio::ip::address address = asio::ip::make_address(host, ec);
  if (ec) return Status::InvalidArgument("bad host address '" + host + "': " + ec.message());
  tcp::endpoint ep(address, static_cast<unsigned short>(core->options().port));
  core->acceptor.open(ep.protocol(), ec);
  if (!ec) core->acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) core->acceptor.bind(ep, ec);
  if (!ec) core->acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    return Status::IOError("cannot listen on " + host + ":" + std::to_string(core->options().port) +
                           ": " + ec.message());
  }
  impl->port = core->acceptor.local_endpoint().port();
  server::Accept(core);
  core->engine().Start();
  impl->net = std::thread([core] {
    try {
      core->ioc.run();
    } catch (const std::exception& e) {
      spdlog::error("serve: network loop stopped: {}", e.what());
    }
  });
  return std::unique_ptr<Server>(new Server(std::move(impl)));
}

int Server::port() const { return impl_->port; }

std::string Server::url() const {
  std::string h = impl_->host;
  if (h.find(':') != std::string::npos) h = "[" + h + "]";
  return "http://" + h + ":" + std::to_string(impl_->port) + "/";
}

void Server::Wait() {
  std::unique_lock<std::mutex> lock(impl_->mu);
  impl_->cv.wait(lock, [this] { return impl_->stopped; });
}

void Server::Stop() {
  {
    std::lock_guard<std::mutex> lock(impl_->mu);
    if (impl_->stopped) return;
    impl_->stopped = true;
  }
  impl_->cv.notify_all();
  server::Core* core = impl_->core.get();
  core->engine().Stop();
  asio::post(core->ioc, [core] {
    beast::error_code ec;
    core->acceptor.close(ec);
    core->CloseAll();
  });
  // Give the close frames a moment, then stop the loop.
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  core->ioc.stop();
  if (impl_->net.joinable()) impl_->net.join();
}

}  // namespace scadas
