// The consistency regression: recorded sessions re-run and diffed turn by turn.
#include <algorithm>
#include <filesystem>
#include <map>

#include "eval_context.hpp"
#include "scadas/core/replay.hpp"
#include "scadas/eval/eval.hpp"
#include "session_runner.hpp"

namespace scadas {
namespace fs = std::filesystem;

namespace {

nlohmann::json TurnJson(const ReplayTurn& t, const TurnTrace& trace, bool with_model_notes) {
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
  if (with_model_notes) {
    nlohmann::json notes = eval::ModelNotes(trace);
    if (!notes.empty()) j["fallbacks"] = std::move(notes);
  }
  return j;
}

Result<nlohmann::json> RunOneSession(const ConsistencyOptions& o, const std::string& file,
                                     const std::string& name, bool memory_on,
                                     const fs::path& scratch) {
  Result<std::vector<ReplayTurn>> turns = ReadReplayFile(file);
  if (!turns.ok()) return turns.status();
  std::unique_ptr<SceneMemory> memory;
  if (memory_on) {
    Result<std::unique_ptr<SceneMemory>> m =
        eval::FreshSessionMemory(scratch, fs::path(file).filename().string());
    if (!m.ok()) return m.status();
    memory = std::move(*m);
  }
  const bool openai = o.backend == "openai";
  ReasoningBackend backend;
  if (openai) {
    OpenAiBackendOptions bo;
    bo.policy = o.policy;
    bo.replay_dir = eval::RecordingDirFor(o.recordings_dir, file, memory_on).string();
    Result<ReasoningBackend> b = eval::OpenAiSessionBackend(bo);
    if (!b.ok()) {
      if (b.status().code() != Status::Code::kNotFound) return b.status();
      return Status::NotFound(name + ": no recording for it (" + b.status().message() +
                              "); make one with `scadas eval record`");
    }
    backend = std::move(*b);
  } else {
    backend = eval::LocalSessionBackend(o.policy);
  }
  Result<std::vector<TurnTrace>> traces =
      eval::RunSession(file, *turns, std::move(backend), memory.get());
  if (!traces.ok()) return traces.status();
  nlohmann::json out_turns = nlohmann::json::array();
  for (size_t i = 0; i < traces->size(); ++i) {
    out_turns.push_back(TurnJson((*turns)[i], (*traces)[i], openai));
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

std::string DefaultRecordingsDir(const std::string& source_dir) {
  return (fs::path(source_dir) / "data" / "eval" / "recorded").string();
}

Result<nlohmann::json> RunConsistencySessions(const ConsistencyOptions& options) {
  if (options.backend != "local" && options.backend != "openai") {
    return Status::InvalidArgument("unknown backend '" + options.backend + "'");
  }
  eval::ScratchDir scratch;
  nlohmann::json sessions = nlohmann::json::array();
  for (const std::string& file : options.sessions) {
    std::string name = file;
    if (!options.base_dir.empty()) {
      std::error_code ec;
      fs::path rel = fs::relative(file, options.base_dir, ec);
      if (!ec && !rel.empty()) name = rel.generic_string();
    }
    for (bool memory_on : {true, false}) {
      if (!memory_on && !options.without_memory_too) continue;
      std::string label = memory_on ? name : name + " --no-memory";
      Result<nlohmann::json> s = RunOneSession(options, file, label, memory_on, scratch.path);
      if (!s.ok()) return s.status();
      sessions.push_back(std::move(*s));
    }
  }
  return nlohmann::json{
      {"version", 1}, {"backend", options.backend}, {"sessions", std::move(sessions)}};
}

std::vector<std::string> DiffConsistency(const nlohmann::json& baseline,
                                         const nlohmann::json& now) {
  std::vector<std::string> diffs;
  static const nlohmann::json kNone = nlohmann::json::array();
  const nlohmann::json& now_sessions = now.contains("sessions") ? now["sessions"] : kNone;
  const nlohmann::json& base_sessions =
      baseline.contains("sessions") ? baseline["sessions"] : kNone;
  // A baseline written before it named its backend was the local one.
  std::string base_backend = baseline.value("backend", "local");
  std::string now_backend = now.value("backend", "local");
  if (base_backend != now_backend) {
    diffs.push_back("the baseline was written with --backend " + base_backend +
                    ", this run is --backend " + now_backend);
  }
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
    int first_fallback_turn = 0;
    std::string later_fallbacks;  // turn numbers
    for (size_t i = 0; i < std::min(bt.size(), nt.size()); ++i) {
      const nlohmann::json& x = bt[i];
      const nlohmann::json& y = nt[i];
      std::string where = name + " turn " + std::to_string(x.value("turn", 0)) + " (line " +
                          std::to_string(x.value("line", 0)) + " \"" + x.value("utterance", "") +
                          "\")";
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
      // A model answer that is now missing or refused (the baseline's own
      // fallbacks, if any, are expected and not repeated). Only the first
      // such turn is spelled out: every later prompt carries the history that
      // changed there, so later turns miss the recording too.
      nlohmann::json was = x.value("fallbacks", nlohmann::json::array());
      bool new_fallback = false;
      for (const auto& n : y.value("fallbacks", nlohmann::json::array())) {
        if (std::find(was.begin(), was.end(), n) != was.end()) continue;
        new_fallback = true;
        if (first_fallback_turn == 0) {
          diffs.push_back(where + ": fell back, " + n.get<std::string>());
        }
      }
      if (new_fallback) {
        if (first_fallback_turn == 0) {
          first_fallback_turn = x.value("turn", 0);
        } else if (first_fallback_turn != x.value("turn", 0)) {
          later_fallbacks +=
              (later_fallbacks.empty() ? "" : ", ") + std::to_string(x.value("turn", 0));
        }
      }
    }
    if (!later_fallbacks.empty()) {
      diffs.push_back(name + ": later turns fell back too (" + later_fallbacks +
                      "): their prompts carry the history that changed at turn " +
                      std::to_string(first_fallback_turn));
    }
    current.erase(it);
  }
  for (const auto& [name, s] : current) {
    diffs.push_back(name + ": session not in the baseline (write a new one with --write-baseline)");
  }
  return diffs;
}

}  // namespace scadas
