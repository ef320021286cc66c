// The consistency regression: recorded sessions re-run and diffed turn by turn.
#include <algorithm>
#include <filesystem>
#include <map>
#include <random>

#include "scadas/agent.hpp"
#include "scadas/eval.hpp"
#include "scadas/local_scene_analyzer.hpp"
#include "scadas/replay.hpp"
#include "scadas/responder.hpp"
#include "scadas/scene_memory.hpp"
#include "scadas/vehicle.hpp"

namespace scadas {
namespace fs = std::filesystem;

namespace {

// A scratch directory removed on scope exit.
struct ScratchDir {
  fs::path path;
  ScratchDir() {
    std::random_device rd;
    path = fs::temp_directory_path() / ("scadas-eval-" + std::to_string(rd()) + std::to_string(rd()));
    fs::create_directories(path);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

Result<nlohmann::json> RunOneSession(const std::string& file, const std::string& name,
                                     const SpeedPolicyParams& policy, const fs::path& scratch) {
  Result<std::vector<ReplayTurn>> turns = ReadReplayFile(file);
  if (!turns.ok()) return turns.status();
  fs::path db = scratch / (fs::path(file).stem().string() + ".db");
  Result<std::unique_ptr<SceneMemory>> memory = SceneMemory::Open(SceneMemoryOptions{}, db.string());
  if (!memory.ok()) return memory.status();
  AgentModules modules = MakeLocalModules();
  modules.responder = MakeLocalResponder(policy);
  std::unique_ptr<SceneAnalyzer> vision = MakeLocalSceneAnalyzer();
  VirtualVehicle vehicle(Telemetry{});
  AgentOptions options;
  options.memory = memory->get();
  Agent agent(std::move(modules), &vehicle, vision.get(), options);
  nlohmann::json out_turns = nlohmann::json::array();
  for (const ReplayTurn& t : *turns) {
    if (t.telemetry) {
      if (Status s = vehicle.Override(*t.telemetry); !s.ok()) {
        return Status::InvalidArgument(file + ":" + std::to_string(t.line) + ": " + s.message());
      }
    }
    TurnInput in{t.utterance, t.scene, std::nullopt};
    if (t.frame_path) {
      Result<std::string> bytes = ReadFileBytes(*t.frame_path);
      if (!bytes.ok()) return bytes.status();
      in.frame = std::move(*bytes);
    }
    TurnTrace trace = agent.RunTurn(in);
    nlohmann::json j;
    j["turn"] = trace.turn;
    j["line"] = t.line;
    j["utterance"] = t.utterance;
    j["intent"] = nlohmann::json(trace.metadata)["intent"];
    j["proposal"] = trace.proposal ? nlohmann::json(*trace.proposal) : nlohmann::json();
    if (trace.command) {
      j["command"] = {{"name", trace.command->call.name},
                      {"arguments", trace.command->call.arguments},
                      {"ok", trace.command->ok}};
    } else {
      j["command"] = nullptr;
    }
    out_turns.push_back(std::move(j));
  }
  return nlohmann::json{{"session", name}, {"turns", std::move(out_turns)}};
}

std::string Call(const nlohmann::json& c) {
  if (c.is_null()) return "none";
  std::string s = c.value("name", "?") + c.value("arguments", nlohmann::json::object()).dump();
  if (c.contains("ok")) s += c["ok"].get<bool>() ? " ok" : " refused";
  return s;
}

}  // namespace

std::vector<std::string> DefaultConsistencySessions(const std::string& source_dir) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fs::path(source_dir) / "data" / "sessions", ec)) {
    if (e.path().extension() == ".jsonl") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

Result<nlohmann::json> RunConsistencySessions(const ConsistencyOptions& options) {
  ScratchDir scratch;
  nlohmann::json sessions = nlohmann::json::array();
  for (const std::string& file : options.sessions) {
    std::string name = file;
    if (!options.base_dir.empty()) {
      std::error_code ec;
      fs::path rel = fs::relative(file, options.base_dir, ec);
      if (!ec && !rel.empty()) name = rel.generic_string();
    }
    Result<nlohmann::json> s = RunOneSession(file, name, options.policy, scratch.path);
    if (!s.ok()) return s.status();
    sessions.push_back(std::move(*s));
  }
  return nlohmann::json{{"version", 1}, {"sessions", std::move(sessions)}};
}

std::vector<std::string> DiffConsistency(const nlohmann::json& baseline, const nlohmann::json& now) {
  std::vector<std::string> diffs;
  static const nlohmann::json kNone = nlohmann::json::array();
  const nlohmann::json& now_sessions = now.contains("sessions") ? now["sessions"] : kNone;
  const nlohmann::json& base_sessions = baseline.contains("sessions") ? baseline["sessions"] : kNone;
  std::map<std::string, const nlohmann::json*> current;
  for (const auto& s : now_sessions) current[s.value("session", "")] = &s;
  for (const auto& b : base_sessions) {
    std::string name = b.value("session", "");
    auto it = current.find(name);
    if (it == current.end()) {
      diffs.push_back(name + ": session in the baseline was not run");
      continue;
    }
    const nlohmann::json& bt = b["turns"];
    const nlohmann::json& nt = (*it->second)["turns"];
    if (bt.size() != nt.size()) {
      diffs.push_back(name + ": " + std::to_string(bt.size()) + " turns in the baseline, " +
                      std::to_string(nt.size()) + " now");
    }
    for (size_t i = 0; i < std::min(bt.size(), nt.size()); ++i) {
      const nlohmann::json& x = bt[i];
      const nlohmann::json& y = nt[i];
      std::string where = name + " turn " + std::to_string(x.value("turn", 0)) + " (line " +
                          std::to_string(x.value("line", 0)) + " \"" +
                          x.value("utterance", "") + "\")";
      if (x.value("utterance", "") != y.value("utterance", "")) {
        diffs.push_back(where + ": the session changed, now \"" + y.value("utterance", "") + "\"");
        continue;
      }
      for (const char* key : {"intent", "proposal", "command"}) {
        nlohmann::json a = x.contains(key) ? x[key] : nlohmann::json();
        nlohmann::json c = y.contains(key) ? y[key] : nlohmann::json();
        if (a == c) continue;
        std::string from = std::string(key) == "intent" ? a.dump() : Call(a);
        std::string to = std::string(key) == "intent" ? c.dump() : Call(c);
        diffs.push_back(where + ": " + key + " " + from + " -> " + to);
      }
    }
    current.erase(it);
  }
  for (const auto& [name, s] : current) {
    diffs.push_back(name + ": session not in the baseline (write a new one with --write-baseline)");
  }
  return diffs;
}

}  // namespace scadas
