// The agent's perceive stage: the car's telemetry and signals, the camera's
// frames read (beside refinement when the words ask for it, or recalled from
// memory when this place looked like this before) and fused into the belief.
#include <future>

#include "scadas/agent/agent.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/memory/scene_memory.hpp"
#include "turn_notes.hpp"

namespace scadas {

Telemetry Agent::SenseCar(TurnTrace* tr) {
  Result<Telemetry> telemetry = vehicle_->ReadTelemetry();
  if (telemetry.ok()) return *telemetry;
  Telemetry t;
  t.valid = false;
  tr->notes.push_back("telemetry: " + telemetry.status().message());
  return t;
}

Agent::EarlyVision Agent::StartPerceiving(const TurnInput& in, const std::string& words,
                                          const Telemetry& t, TurnTrace* tr) {
  // The frame this turn looks at; facts given directly need none.
  frame_.reset();
  if (!in.scene) frame_ = in.frame ? in.frame : vehicle_->LatestFrameJpeg();
  FuseLateReadings(tr);
  to_read_ = FramesToRead(in, t);
  // When the words already say the camera is needed, the scene is read
  // beside refinement (the paper ran them one after the other): from memory
  // when this place looked like this before, else by vision.
  EarlyVision early;
  if (!frame_ || !LooksSceneRelated(words)) return early;
  early.remembered = RememberView(t, tr);
  if (!early.remembered && vision_ != nullptr) {
    early.future = std::async(std::launch::async, [this, frames = to_read_] {
      Stopwatch sw(*options_.clock);
      TimedReadings r;
      r.readings = ReadFrames(frames);
      r.ms = sw.ms();
      return r;
    });
  }
  return early;
}

void Agent::Perceive(const TurnInput& in, const Telemetry& t, const Metadata& m, EarlyVision* early,
                     TurnTrace* tr) {
  // The car's own signals (wipers, lights) as they are now: the belief weighs
  // them on the camera's reading whenever a turn reads it.
  belief_.ObserveSignals(t.signals);
  ReadScene(in, t, m, early, tr);
  if (early->future.valid()) early->future.wait();  // started for nothing: the refiner said no
}

std::optional<RememberedView> Agent::RememberView(const Telemetry& t, TurnTrace* tr) {
  if (options_.memory == nullptr || !options_.reuse_remembered_views || !frame_)
    return std::nullopt;
  if (!t.valid || t.edge.empty()) return std::nullopt;  // no map anchor: no "here"
  Stopwatch sw(*options_.clock);
  Result<std::optional<RememberedView>> v = options_.memory->RecallSameView(t, *frame_);
  tr->modules["memory"].ms += sw.ms();
  if (!v.ok()) {
    tr->notes.push_back("memory: " + v.status().message());
    return std::nullopt;
  }
  return std::move(*v);
}

std::vector<CameraFrame> Agent::FramesToRead(const TurnInput& in, const Telemetry& t) const {
  std::vector<CameraFrame> out;
  if (in.scene || !frame_) return out;
  if (!in.frame) {
    std::vector<CameraFrame> recent = vehicle_->RecentFrames();
    if (!recent.empty()) {
      // Only frames not fused yet: none new means the belief is up to date.
      for (CameraFrame& f : recent) {
        if (f.time_s > fused_until_s_) out.push_back(std::move(f));
      }
      const size_t keep = static_cast<size_t>(std::max(1, options_.belief_frames));
      if (out.size() > keep) out.erase(out.begin(), out.end() - static_cast<long>(keep));
      return out;
    }
  }
  out.push_back({t.time_s, t.edge, *frame_});  // no history: the turn's one frame
  return out;
}

std::vector<Agent::FrameReading> Agent::ReadFrames(std::vector<CameraFrame> frames) {
  std::vector<FrameReading> out;
  for (CameraFrame& f : frames) {
    FrameReading r;
    r.analysis = vision_->Analyze(f.jpeg);
    // The model may still read it after the turn has moved on (FuseLateReadings).
    if (r.analysis.ok() && r.analysis->usage.fallback &&
        r.analysis->usage.fallback->reason == FallbackReason::kTooSlow) {
      if (late_frames_.size() >= kLateFramesKept) late_frames_.erase(late_frames_.begin());
      late_frames_.push_back(f);
    }
    r.frame = std::move(f);
    out.push_back(std::move(r));
  }
  return out;
}

bool Agent::Fuse(std::vector<FrameReading> readings, TurnTrace* tr) {
  bool any = false;
  for (FrameReading& r : readings) {
    if (!r.analysis.ok()) {
      tr->notes.push_back("vision: " + r.analysis.status().message());
      continue;
    }
    Account("vision", r.analysis->usage, tr);
    belief_.Observe(FrameEvidence::From(*r.analysis, r.frame.time_s, r.frame.edge));
    fused_until_s_ = std::max(fused_until_s_, r.frame.time_s);
    any = true;
  }
  return any;
}

void Agent::ReadScene(const TurnInput& in, const Telemetry& t, const Metadata& m,
                      EarlyVision* early, TurnTrace* tr) {
  if (in.scene) {
    // Facts given directly are the truth of one moment: the belief rests on them alone.
    belief_.Reset("the scene was given");
    belief_.Observe(FrameEvidence::FromFacts(*in.scene, t.time_s, t.edge, 1.0, "replay"));
    scene_ = *in.scene;
    scene_description_ = Describe(scene_);
    scene_source_ = "replay";
    tr->scene_read = true;
    return;
  }
  if (!m.vision_required || !frame_) return;
  if (!early->future.valid() && !early->remembered) early->remembered = RememberView(t, tr);
  if (early->remembered) {
    // The camera shows what it showed last time here: those facts, no vision
    // call. The stored view is one reading of the belief.
    const RememberedView& v = *early->remembered;
    if (in.frame) belief_.Reset("one frame was given");
    belief_.Observe(FrameEvidence::FromFacts(v.facts, t.time_s, t.edge, 0.9, "memory"));
    scene_ = belief_.MostLikely();
    scene_description_ = Describe(scene_);
    scene_source_ = "memory";
    tr->scene_read = true;
    tr->notes.push_back("scene from memory: the view matches the scene stored here at " + v.when +
                        "; vision skipped");
    return;
  }
  if (vision_ == nullptr) {
    tr->notes.push_back("a camera frame was given but no scene analyser is configured");
    return;
  }
  Stopwatch sw(*options_.clock);
  std::vector<FrameReading> readings;
  if (early->future.valid()) {
    TimedReadings beside = early->future.get();  // started beside the refiner
    readings = std::move(beside.readings);
    tr->modules["vision"].ms = beside.ms;
  } else {
    readings = ReadFrames(to_read_);
    tr->modules["vision"].ms = sw.ms();
  }
  // A frame given with the turn (replay, --frame) is the whole belief.
  if (in.frame) belief_.Reset("one frame was given");
  Fuse(std::move(readings), tr);
  if (belief_.empty()) return;
  scene_ = belief_.MostLikely();
  scene_description_ = Describe(scene_);
  scene_source_ = "vision";
  tr->scene_read = true;
}

void Agent::FuseLateReadings(TurnTrace* tr) {
  if (vision_ == nullptr) return;
  for (SceneAnalyzer::LateReading& late : vision_->TakeLateReadings()) {
    for (const CameraFrame& f : late_frames_) {
      if (f.jpeg != late.image) continue;
      belief_.Observe(FrameEvidence::From(late.analysis, f.time_s, f.edge));
      tr->notes.push_back("vision: the model's late reading of the frame at " +
                          std::to_string(f.time_s) + " s fed the belief");
      break;
    }
  }
}

void Agent::TakeWeatherFact(Weather w, const Telemetry& t, TurnTrace* tr) {
  belief_.TellWeather(w, t.time_s);
  tr->notes.push_back(std::string("the driver said the weather is ") + std::string(ToString(w)));
  if (options_.memory == nullptr) return;
  // Stored as a scene of this place and time whose weather is the driver's word.
  SceneFacts f = belief_.MostLikely();
  f.weather = w;
  SceneObservation o;
  o.telemetry = t;
  o.facts = f;
  o.description = "the driver said: " + std::string(ToString(w));
  if (Result<long long> id = options_.memory->RecordScene(o); !id.ok())
    NoteUnsaved(id.status(), tr);
}

}  // namespace scadas
