#include "scadas/sim/sumo_vehicle.hpp"

#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "scadas/core/bridge_messages.hpp"

namespace scadas {

struct SumoVehicle::Impl {
  SumoVehicleOptions o;
  zmq::context_t ctx{1};
  std::unique_ptr<zmq::socket_t> req;
  std::thread rx;
  std::atomic<bool> stop{false};
  std::mutex mu;
  std::condition_variable cv;
  nlohmann::json telemetry;  // newest
  double telemetry_at = -1;  // our monotonic receive time
  std::string frame;
  nlohmann::json frame_header;
  std::deque<CameraFrame> recent;  // the newest kKeptFrames, oldest first
  long next_id = 1;

  double MonoNow() const { return o.clock->MonoSeconds(); }

  // send/recv on the REQ socket, again when a signal interrupted the call
  // (EINTR is not a lost command; the timeouts still bound the wait).
  template <typename Call>
  static auto RetryOnEintr(Call call) {
    while (true) {
      try {
        return call();
      } catch (const zmq::error_t& e) {
        if (e.num() != EINTR) throw;
      }
    }
  }

  void Receive() {
    zmq::socket_t sub(ctx, zmq::socket_type::sub);
    sub.set(zmq::sockopt::linger, 0);
    sub.set(zmq::sockopt::rcvtimeo, 100);
    sub.set(zmq::sockopt::subscribe, "");
    sub.connect(o.telemetry_endpoint);
    while (!stop.load()) {
      std::vector<zmq::message_t> parts;
      zmq::recv_result_t r;
      try {
        r = zmq::recv_multipart(sub, std::back_inserter(parts));
      } catch (const zmq::error_t& e) {
        // A signal landed on this thread (Ctrl-C): whoever owns the stop
        // decides; this loop keeps listening until told to stop.
        if (e.num() == EINTR) continue;
        break;  // context terminated
      }
      if (!r || parts.empty()) continue;
      std::vector<std::string> bytes;
      for (const zmq::message_t& part : parts) bytes.push_back(part.to_string());
      Result<BridgeMessage> msg = DecodeBridgeMessage(bytes);
      if (!msg.ok()) continue;  // garbage is dropped; silence then makes us unavailable
      std::lock_guard<std::mutex> l(mu);
      if (msg->kind == BridgeMessage::Kind::kTelemetry) {
        telemetry = std::move(msg->header);
        telemetry_at = MonoNow();
        cv.notify_all();
      } else {
        frame_header = std::move(msg->header);
        frame = std::move(msg->jpeg);
        CameraFrame f;
        f.time_s = frame_header.value("sim_time_s", 0.0);
        if (frame_header.contains("ego") && frame_header["ego"].is_object())
          f.edge = frame_header["ego"].value("edge", std::string());
        f.jpeg = frame;
        recent.push_back(std::move(f));
        while (recent.size() > static_cast<size_t>(kKeptFrames)) recent.pop_front();
      }
    }
  }

  void NewReq() {
    req = std::make_unique<zmq::socket_t>(ctx, zmq::socket_type::req);
    req->set(zmq::sockopt::linger, 0);
    req->set(zmq::sockopt::rcvtimeo, static_cast<int>(o.command_timeout_s * 1000));
    req->set(zmq::sockopt::sndtimeo, static_cast<int>(o.command_timeout_s * 1000));
    req->connect(o.command_endpoint);
  }

  // Checks the newest telemetry under the lock.
  Result<Telemetry> Current() {
    if (telemetry_at < 0) {
      return Status::Unavailable("the simulator bridge is silent (no telemetry from " +
                                 o.telemetry_endpoint + ")");
    }
    double age = MonoNow() - telemetry_at;
    if (age > o.stale_after_s) {
      return Status::Unavailable("the simulator bridge went silent (last telemetry " +
                                 std::to_string(static_cast<int>(age * 10) / 10.0).substr(0, 4) +
                                 " s ago)");
    }
    // The bridge stamps CLOCK_MONOTONIC too: a message delayed in a queue is stale as well.
    auto sent = telemetry.find("mono_time_s");
    double sent_age =
        sent != telemetry.end() && sent->is_number() ? MonoNow() - sent->get<double>() : 0;
    if (sent_age > o.stale_after_s) {
      return Status::Unavailable("the simulator's telemetry is stale (sent " +
                                 std::to_string(static_cast<int>(sent_age)) + " s ago)");
    }
    Result<Telemetry> t = DecodeTelemetry(telemetry);
    if (!t.ok() && t.status().code() == Status::Code::kInvalidArgument) {
      return Status::Internal(t.status().message());
    }
    return t;
  }
};

SumoVehicle::SumoVehicle(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

SumoVehicle::~SumoVehicle() {
  impl_->stop.store(true);
  if (impl_->rx.joinable()) impl_->rx.join();
  impl_->req.reset();
}

Result<std::unique_ptr<SumoVehicle>> SumoVehicle::Connect(const SumoVehicleOptions& o) {
  auto impl = std::make_unique<Impl>();
  impl->o = o;
  try {
    impl->NewReq();
  } catch (const zmq::error_t& e) {
    return Status::InvalidArgument("cannot connect to " + o.command_endpoint + ": " + e.what());
  }
  Impl* raw = impl.get();
  impl->rx = std::thread([raw] { raw->Receive(); });
  return std::unique_ptr<SumoVehicle>(new SumoVehicle(std::move(impl)));
}

Result<Telemetry> SumoVehicle::ReadTelemetry() {
  std::lock_guard<std::mutex> l(impl_->mu);
  return impl_->Current();
}

CommandResult SumoVehicle::Apply(const FunctionCall& call) {
  CommandResult r{call, false, "", std::nullopt};
  {
    std::lock_guard<std::mutex> l(impl_->mu);
    Result<Telemetry> t = impl_->Current();
    if (!t.ok()) {
      r.error = "the vehicle is not reachable: " + t.status().message();
      return r;
    }
  }
  long id = impl_->next_id++;
  nlohmann::json req{{"id", id}, {"name", call.name}, {"arguments", call.arguments}};
  try {
    std::string body = req.dump();
    if (!Impl::RetryOnEintr(
            [&] { return impl_->req->send(zmq::buffer(body), zmq::send_flags::none); })) {
      impl_->NewReq();
      r.error = "the vehicle is not reachable: the command could not be sent";
      return r;
    }
    zmq::message_t m;
    if (!Impl::RetryOnEintr([&] { return impl_->req->recv(m, zmq::recv_flags::none); })) {
      impl_->NewReq();  // a REQ socket without its reply is stuck: start over
      r.error = "the vehicle is not reachable: no acknowledgement within " +
                std::to_string(static_cast<int>(impl_->o.command_timeout_s)) + " s";
      return r;
    }
    Result<CommandAck> ack = DecodeCommandAck(m.to_string(), id);
    if (!ack.ok()) {
      r.error = "the simulator sent a malformed acknowledgement";
      return r;
    }
    r.ok = ack->ok;
    if (!r.ok) r.error = ack->error;
    // Wait for telemetry from after the change, so the next turn sees it.
    const double applied_at = ack->sim_time_s;
    const double until = impl_->MonoNow() + impl_->o.command_timeout_s;
    std::unique_lock<std::mutex> l(impl_->mu);
    auto sim_time = [this] {
      auto it = impl_->telemetry.find("sim_time_s");
      return it != impl_->telemetry.end() && it->is_number() ? it->get<double>() : -1.0;
    };
    while (r.ok && sim_time() <= applied_at && impl_->MonoNow() < until) {
      impl_->cv.wait_for(l, std::chrono::milliseconds(50));
    }
  } catch (const zmq::error_t& e) {
    impl_->NewReq();
    r.error = std::string("the vehicle is not reachable: ") + e.what();
  }
  return r;
}

std::optional<std::string> SumoVehicle::LatestFrameJpeg() {
  std::lock_guard<std::mutex> l(impl_->mu);
  if (impl_->frame.empty()) return std::nullopt;
  return impl_->frame;
}

std::vector<CameraFrame> SumoVehicle::RecentFrames() {
  std::lock_guard<std::mutex> l(impl_->mu);
  return {impl_->recent.begin(), impl_->recent.end()};
}

nlohmann::json SumoVehicle::LatestTelemetryJson() {
  std::lock_guard<std::mutex> l(impl_->mu);
  return impl_->telemetry;
}

std::optional<SceneFacts> SumoVehicle::LatestSceneTruth() {
  std::lock_guard<std::mutex> l(impl_->mu);
  if (!impl_->frame_header.contains("truth")) return std::nullopt;
  SceneFacts f;
  if (!SceneFactsFromJson(impl_->frame_header["truth"]["facts"], &f).ok()) return std::nullopt;
  return f;
}

Result<Telemetry> SumoVehicle::WaitFor(const std::function<bool(const Telemetry&)>& done,
                                       double timeout_s) {
  const double deadline = impl_->MonoNow() + timeout_s;
  double seen_at = -2;  // receive time of the last message the predicate saw
  while (true) {
    Result<Telemetry> t = Status::Unavailable("");
    bool fatal = false, stale = false, fresh = false;
    {
      std::unique_lock<std::mutex> l(impl_->mu);
      if (impl_->telemetry_at == seen_at) {
        impl_->cv.wait_for(l, std::chrono::milliseconds(200));
      }
      t = impl_->Current();
      const bool heard = impl_->telemetry_at >= 0;
      fatal = heard && impl_->telemetry.value("fatal", nlohmann::json(false)) == true;
      stale = heard && impl_->MonoNow() - impl_->telemetry_at > impl_->o.stale_after_s;
      fresh = impl_->telemetry_at != seen_at;
      seen_at = impl_->telemetry_at;
    }
    // The predicate runs unlocked: it may read the vehicle too.
    if (t.ok() && fresh && done(*t)) return t;
    // SUMO died, or the bridge went quiet after talking: no point waiting.
    if (fatal || stale) return t.status();
    if (impl_->MonoNow() >= deadline) {
      if (!t.ok()) return t.status();
      return Status::OutOfRange("the vehicle did not reach the awaited state in time");
    }
  }
}

}  // namespace scadas
