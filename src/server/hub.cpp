#include "hub.hpp"

#include <spdlog/spdlog.h>

#include "sessions.hpp"
#include "web_assets.hpp"

namespace scadas::server {

namespace asio = boost::asio;

Hub::Hub(DriveSession session, ServerOptions options)
    : options_(std::move(options)),
      engine_(std::move(session), options_,
              [this](std::shared_ptr<const std::string> data, bool binary) {
                Broadcast(std::move(data), binary);
              }) {}

// ---------------------------------------------------------------- connected pages

void Hub::Register(const std::shared_ptr<WsSession>& s) {
  sessions_.insert(s);
  clients_ = static_cast<int>(sessions_.size());
}

void Hub::Unregister(const std::shared_ptr<WsSession>& s) {
  sessions_.erase(s);
  clients_ = static_cast<int>(sessions_.size());
}

void Hub::Broadcast(std::shared_ptr<const std::string> data, bool binary) {
  asio::post(ioc, [this, data = std::move(data), binary] {
    for (const auto& s : sessions_) s->Send(data, binary);
  });
}

void Hub::CloseAll() {
  for (const auto& s : sessions_) s->Close();
}

void Hub::SendText(const std::weak_ptr<WsSession>& w, std::string text) {
  auto data = std::make_shared<const std::string>(std::move(text));
  asio::post(ioc, [w, data] {
    if (auto s = w.lock()) s->Send(data, false);
  });
}

void Hub::SendTo(const std::weak_ptr<WsSession>& w, const nlohmann::json& j) {
  SendText(w, j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

void Hub::SendError(const std::weak_ptr<WsSession>& w, const Status& error,
                    const nlohmann::json& id) {
  nlohmann::json j = ErrorJson(error.message(), HttpOf(error).second);
  j["type"] = "error";
  if (!id.is_null()) j["id"] = id;
  SendTo(w, j);
}

void Hub::SendHello(const std::shared_ptr<WsSession>& s) {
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
  if (!queued) SendError(w, Status::Unavailable("the server is busy; try again"), nullptr);
}

bool Hub::PostFor(const std::shared_ptr<WsSession>& s, std::function<void()> task) {
  std::shared_ptr<std::atomic<int>> queued = s->queued();
  if (queued->fetch_add(1) >= options_.max_queued_per_client) {
    --*queued;
    return false;
  }
  // Released when the task has run, or is dropped unrun (the engine stopped).
  auto release = std::shared_ptr<void>(nullptr, [queued](void*) { --*queued; });
  return engine_.Post([task = std::move(task), release] { task(); });
}

// ---------------------------------------------------------------- front doors

std::optional<Reply> Hub::Admit(const Request& r, bool api) const {
  if (api && !options_.token.empty()) {
    std::string given;
    auto it = r.query.find("token");
    if (it != r.query.end()) given = it->second;
    if (r.authorization.rfind("Bearer ", 0) == 0) given = r.authorization.substr(7);
    if (!TokenEquals(given, options_.token)) {
      return ErrorReply(401, "a valid token is required (Authorization: Bearer <token> or ?token=)",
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

void Hub::Run(const Operation& op, const OperationInput& in,
              const std::function<bool(std::function<void()>)>& post,
              std::function<void(Result<Answer>)> answer) {
  Result<Work> work = op.read(in);
  if (!work.ok()) return answer(work.status());
  if (!op.on_engine) return answer((*work)({engine_, clients()}));
  auto shared = std::make_shared<std::function<void(Result<Answer>)>>(std::move(answer));
  if (!post([this, run = std::move(*work), shared] { (*shared)(run({engine_, clients()})); }))
    (*shared)(Status::Unavailable("the server is busy; try again"));
}

namespace {

// An HTTP request as an operation's input: the query of a GET, the JSON
// object of a POST's body.
Result<OperationInput> HttpInput(const Request& r) {
  OperationInput in;
  in.via = Transport::kHttp;
  if (r.method == "GET") {
    for (const auto& [key, value] : r.query) in.fields[key] = value;
    return in;
  }
  if (r.body.empty()) return in;
  in.fields = nlohmann::json::parse(r.body, nullptr, false);
  if (in.fields.is_discarded() || !in.fields.is_object())
    return Status::InvalidArgument("the body must be a JSON object");
  if (in.fields.contains("id")) in.id = in.fields["id"];
  return in;
}

}  // namespace

void Hub::Dispatch(const Request& r, std::function<void(Reply)> done) {
  try {
    const bool api = r.path.rfind("/api/", 0) == 0;
    if (std::optional<Reply> refused = Admit(r, api)) return done(std::move(*refused));
    bool path_known = false;
    for (const Operation& op : Operations()) {
      if (op.http_path == nullptr || r.path != op.http_path) continue;
      path_known = true;
      if (r.method != op.http_method) continue;
      Result<OperationInput> in = HttpInput(r);
      if (!in.ok()) return done(StatusReply(in.status()));
      return Run(
          op, *in, [this](std::function<void()> task) { return engine_.Post(std::move(task)); },
          [done](Result<Answer> a) {
            done(a.ok() ? Reply{200, a->content_type, std::move(a->body), false}
                        : StatusReply(a.status()));
          });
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

void Hub::OnWsMessage(const std::shared_ptr<WsSession>& s, const std::string& text) {
  std::weak_ptr<WsSession> w = s;
  auto bad = [this, w](const std::string& message, const nlohmann::json& id) {
    SendError(w, Status::InvalidArgument(message), id);
  };
  OperationInput in;
  in.via = Transport::kWebSocket;
  in.client = s->id();
  in.fields = nlohmann::json::parse(text, nullptr, false);
  if (in.fields.is_discarded()) return bad("the message is not JSON", nullptr);
  if (!in.fields.is_object()) return bad("the message must be a JSON object", nullptr);
  if (in.fields.contains("id")) in.id = in.fields["id"];
  if (!in.fields.contains("type") || !in.fields["type"].is_string())
    return bad("the message needs a string \"type\"", in.id);
  const std::string type = in.fields["type"].get<std::string>();
  // Push-to-talk's recording lives in the page's session (network thread).
  if (type == "audio_start") {
    s->BeginAudio();
    return SendTo(w, {{"type", "listening"}, {"id", in.id}});
  }
  if (type == "audio_end") {
    std::optional<std::string> audio = s->TakeAudio();
    if (!audio) return bad("audio_end without audio_start", in.id);
    in.audio = std::move(*audio);
  }
  for (const Operation& op : Operations()) {
    if (op.ws_type == nullptr || type != op.ws_type) continue;
    const bool answers = op.ws_answers;
    return Run(
        op, in, [this, s](std::function<void()> task) { return PostFor(s, std::move(task)); },
        [this, w, answers, id = in.id](Result<Answer> a) {
          if (!a.ok()) return SendError(w, a.status(), id);
          if (answers) SendText(w, std::move(a->body));
        });
  }
  bad("unknown message type '" + type + "' (expected " + WebSocketTypesInWords() + ")", in.id);
}

}  // namespace scadas::server
