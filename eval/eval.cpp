// `scadas eval`: the paper's evaluation, measured in this run.
#include "scadas/eval.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <ostream>
#include <random>
#include <set>
#include <sstream>

#include "plot.hpp"
#include "scadas/agent.hpp"
#include "scadas/camera_renderer.hpp"
#include "scadas/llm_backend.hpp"
#include "scadas/llm_client.hpp"
#include "scadas/local_scene_analyzer.hpp"
#include "scadas/replay.hpp"
#include "scadas/scene_memory.hpp"
#include "scadas/vehicle.hpp"
#include "scadas/vision_eval.hpp"
#include "support/chat_test_server.hpp"
#include "support/scripted_chat_model.hpp"

#ifndef SCADAS_SOURCE_DIR
#define SCADAS_SOURCE_DIR "."
#endif

namespace scadas {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string Fixed(double v, int digits = 1) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

double Mean(const std::vector<double>& v) {
  if (v.empty()) return 0;
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

// A one-line progress bar redrawn in place: "[#####.....]  50%  latency".
class Progress {
 public:
  Progress(std::ostream& out, int total) : out_(out), total_(std::max(total, 1)) {}
  void Step(const std::string& what) {
    ++done_;
    Draw(what);
  }
  void Show(const std::string& what) { Draw(what); }
  void Finish() { out_ << "\n" << std::flush; }

 private:
  void Draw(const std::string& what) {
    constexpr int kWidth = 30;
    int filled = std::min(kWidth, done_ * kWidth / total_);
    out_ << "\r[" << std::string(filled, '#') << std::string(kWidth - filled, '.') << "] "
         << std::setw(3) << std::min(100, done_ * 100 / total_) << "%  " << std::left
         << std::setw(48) << what.substr(0, 48) << std::right << std::flush;
  }
  std::ostream& out_;
  int total_;
  int done_ = 0;
};

// A scratch directory removed on scope exit.
struct Scratch {
  fs::path path;
  Scratch() {
    std::random_device rd;
    path = fs::temp_directory_path() / ("scadas-eval-" + std::to_string(rd()) + std::to_string(rd()));
    fs::create_directories(path);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

struct Ctx {
  const EvalOptions& o;
  fs::path out;
  Progress* progress;
  EvalSummary* summary;
  std::ostringstream md;
  Scratch scratch;
  std::vector<LabelledFrame> rendered;  // section 1's frames, scored again in section 5

  void Wrote(const std::string& file) { summary->files.push_back((out / file).string()); }
  void Note(const std::string& n) {
    summary->notes.push_back(n);
    md << "> " << n << "\n\n";
  }
  std::ofstream Csv(const std::string& name) {
    Wrote(name);
    return std::ofstream(out / name);
  }
  void PlotOrNote(const std::string& name, const std::string& script, int w = 900, int h = 540) {
    Status s = eval::Plot(out.string(), name, script, w, h);
    if (s.ok()) {
      Wrote(name + ".png");
      md << "![" << name << "](" << name << ".png)\n\n";
    } else {
      Note("plot " + name + ".png not drawn: " + s.message());
    }
  }
};

// The paper's Table (speed recommendations, mph) for its CARLA towns.
int PaperSpeed(const std::string& scenario, Weather w) {
  bool hw = scenario == "highway";
  switch (w) {
    case Weather::kClear: return hw ? 65 : 45;
    case Weather::kRain: return hw ? 40 : 20;
    case Weather::kFog: return hw ? 30 : 20;
    default: return 0;
  }
}

// ---------------------------------------------------------------- section 1
void SpeedTable(Ctx& c) {
  c.md << "## 1. Speed recommendations by road and weather\n\n"
       << "Frames rendered by the camera renderer along each scenario's loop, analysed by the "
          "local vision module, then the speed policy with the frame's posted limit. \"Ours "
          "(vision)\" is the median over the frames (range in brackets); \"ours (truth)\" feeds "
          "the renderer's ground-truth facts to the same policy. The paper's figures are its "
          "published table (CARLA Town4 highway, Town3 downtown).\n\n";
  const int n = c.o.quick ? 2 : 6;
  std::unique_ptr<SceneAnalyzer> vision = MakeLocalSceneAnalyzer();
  std::ofstream csv = c.Csv("speed_table.csv");
  csv << "scenario,weather,frames,posted_limit_mph,ours_vision_median_mph,ours_vision_min_mph,"
         "ours_vision_max_mph,ours_truth_median_mph,paper_mph\n";
  std::ofstream dat(c.out / "speed_table.dat");
  c.md << "| scenario | weather | posted limit | ours (vision) | ours (truth) | paper |\n"
       << "|---|---|---|---|---|---|\n";
  for (const std::string& scenario : c.o.scenarios) {
    for (Weather w : {Weather::kClear, Weather::kRain, Weather::kFog}) {
      std::vector<double> by_vision, by_truth, limits;
      for (int i = 0; i < n; ++i) {
        Result<SyntheticFrame> f = SyntheticScenarioFrame(scenario, w, false, i * 3);
        if (!f.ok()) continue;
        Result<RenderedFrame> r = RenderCameraFrame(f->view);
        if (!r.ok()) continue;
        limits.push_back(PostedLimitMph(f->ego, r->facts));
        by_truth.push_back(RecommendSpeed(r->facts, f->ego).speed_mph);
        Result<SceneAnalysis> a = vision->Analyze(r->jpeg);
        if (a.ok()) by_vision.push_back(RecommendSpeed(a->facts, f->ego).speed_mph);
        LabelledFrame lf;
        lf.file = scenario + "_" + std::string(ToString(w)) + "_" + std::to_string(i * 3);
        lf.bytes = r->jpeg;
        lf.group = std::string(ToString(r->facts.road_type)) + "-" + std::string(ToString(w));
        lf.weather = r->facts.weather;
        lf.road_type = r->facts.road_type;
        lf.light = r->facts.light;
        lf.traffic = r->facts.traffic;
        lf.visibility_m = r->facts.visibility_m;
        lf.lanes = r->facts.lanes;
        lf.vehicles_ahead = r->facts.vehicles_ahead;
        c.rendered.push_back(std::move(lf));
      }
      c.progress->Step("speed table: " + scenario + " " + std::string(ToString(w)));
      if (by_truth.empty()) continue;
      double vmed = Median(by_vision), tmed = Median(by_truth), lim = Median(limits);
      double vmin = by_vision.empty() ? 0 : *std::min_element(by_vision.begin(), by_vision.end());
      double vmax = by_vision.empty() ? 0 : *std::max_element(by_vision.begin(), by_vision.end());
      int paper = PaperSpeed(scenario, w);
      csv << scenario << "," << ToString(w) << "," << by_truth.size() << "," << lim << "," << vmed
          << "," << vmin << "," << vmax << "," << tmed << "," << paper << "\n";
      dat << '"' << scenario << "\\n" << ToString(w) << "\" " << vmed << " " << tmed << " "
          << paper << "\n";
      c.md << "| " << scenario << " | " << ToString(w) << " | " << Fixed(lim, 0) << " | "
           << Fixed(vmed, 0) << " [" << Fixed(vmin, 0) << "-" << Fixed(vmax, 0) << "] | "
           << Fixed(tmed, 0) << " | " << paper << " |\n";
    }
  }
  dat.close();
  c.md << "\nOur downtown streets are posted at 25-35 mph (the posted-limit column is the median "
          "over the frames) where the paper's Town3 drove at 45, so downtown clear tops out "
          "lower. Rain and fog come from the stopping "
          "sight distance in the estimated visibility and the wet-road deceleration, not from a "
          "lookup table.\n\n";
  c.PlotOrNote("speed_table",
               "set title 'Recommended speed by road and weather'\nset bmargin 4\n"
               "set ylabel 'mph'\nset yrange [0:*]\nset style data histograms\n"
               "set style histogram clustered gap 1\nset style fill solid 0.8 border -1\n"
               "set key top right\nset grid ytics\n"
               "plot 'speed_table.dat' using 2:xtic(1) title 'ours (vision)', "
               "'' using 3 title 'ours (truth)', '' using 4 title 'paper'");
}

// ---------------------------------------------------------------- section 2
struct Recommendation {
  std::string place;
  std::string weather;
  double mph;
};

std::vector<Recommendation> RecommendationsOfSession(const std::vector<ReplayTurn>& turns,
                                                     SceneMemory* memory) {
  AgentOptions options;
  options.memory = memory;
  VirtualVehicle vehicle(Telemetry{});
  std::unique_ptr<SceneAnalyzer> vision = MakeLocalSceneAnalyzer();
  Agent agent(MakeLocalModules(), &vehicle, vision.get(), options);
  std::vector<Recommendation> out;
  for (const ReplayTurn& t : turns) {
    if (t.telemetry) (void)vehicle.Override(*t.telemetry);
    TurnInput in{t.utterance, t.scene, std::nullopt};
    if (t.frame_path) {
      Result<std::string> b = ReadFileBytes(*t.frame_path);
      if (b.ok()) in.frame = *b;
    }
    TurnTrace tr = agent.RunTurn(in);
    if (tr.metadata.intent != Intent::kRecommendSpeed || !tr.proposal) continue;
    if (!tr.proposal->arguments.contains("speed")) continue;
    // Same place: same edge, positions in the memory's same-place radius.
    double bucket = std::round(tr.telemetry.pos_m / kSamePlaceRadiusM) * kSamePlaceRadiusM;
    std::string place = tr.telemetry.edge + "@" + Fixed(bucket, 0);
    out.push_back({place, tr.scene ? std::string(ToString(tr.scene->weather)) : "unknown",
                   tr.proposal->arguments["speed"].get<double>()});
  }
  return out;
}

void Revisits(Ctx& c) {
  c.md << "## 2. Revisit consistency\n\n"
       << "The same question asked at the same places on every pass, the driver deciding each "
          "time: recorded sessions (data/sessions) and laps of each scenario's loop in fog, rendered and analysed by the vision module, the driver accepting each proposal (fresh scene memory per run). Spread = max - min of the "
          "recommendations at a place after the first visit (the first proposal precedes any "
          "decision of the driver there). The paper reports that its recommendations drifted on "
          "revisits; it gives no spread figure.\n\n";
  if (c.o.backend != "local") {
    c.Note("--backend " + c.o.backend +
           ": the revisit section runs the local backend only in this build (recorded openai "
           "sessions are not replayed here yet).");
  }
  std::string src = c.o.source_dir.empty() ? SCADAS_SOURCE_DIR : c.o.source_dir;
  std::ofstream csv = c.Csv("revisits.csv");
  csv << "session,place,weather,memory,visit,recommended_mph\n";
  c.md << "| session | place | weather | visits | memory on (mph) | spread on | memory off (mph) | "
          "spread off |\n|---|---|---|---|---|---|---|---|\n";
  double worst_on = 0, worst_off = 0;
  auto list = [](const std::vector<double>& v) {
    std::string s;
    for (double x : v) s += (s.empty() ? "" : ", ") + Fixed(x, 0);
    return s;
  };
  auto spread = [](const std::vector<double>& v) {
    if (v.size() < 3) return 0.0;  // one visit after the first: nothing to spread
    auto [lo, hi] = std::minmax_element(v.begin() + 1, v.end());
    return *hi - *lo;
  };
  std::map<std::string, std::map<std::pair<std::string, std::string>, std::vector<double>>>
      lap_on, lap_off;
  for (const char* name : {"fog_revisits.jsonl", "revisit.jsonl"}) {
    fs::path file = fs::path(src) / "data" / "sessions" / name;
    Result<std::vector<ReplayTurn>> turns = ReadReplayFile(file.string());
    if (!turns.ok()) {
      c.Note(std::string(name) + ": " + turns.status().message());
      continue;
    }
    Result<std::unique_ptr<SceneMemory>> mem = SceneMemory::Open(
        SceneMemoryOptions{}, (c.scratch.path / (std::string(name) + ".db")).string());
    if (!mem.ok()) {
      c.Note("scene memory: " + mem.status().message());
      continue;
    }
    std::vector<Recommendation> on = RecommendationsOfSession(*turns, mem->get());
    std::vector<Recommendation> off = RecommendationsOfSession(*turns, nullptr);
    std::map<std::pair<std::string, std::string>, std::vector<double>> pon, poff;
    for (const auto& r : on) pon[{r.place, r.weather}].push_back(r.mph);
    for (const auto& r : off) poff[{r.place, r.weather}].push_back(r.mph);
    for (const auto& [key, v_on] : pon) {
      const std::vector<double>& v_off = poff[key];
      if (v_on.size() < 2) continue;  // visited once: not a revisit
      double s_on = spread(v_on), s_off = spread(v_off);
      worst_on = std::max(worst_on, s_on);
      worst_off = std::max(worst_off, s_off);
      c.md << "| " << name << " | " << key.first << " | " << key.second << " | " << v_on.size()
           << " | " << list(v_on) << " | " << Fixed(s_on, 0) << " | " << list(v_off) << " | "
           << Fixed(s_off, 0) << " |\n";
      for (size_t i = 0; i < v_on.size(); ++i)
        csv << name << "," << key.first << "," << key.second << ",on," << i + 1 << "," << v_on[i]
            << "\n";
      for (size_t i = 0; i < v_off.size(); ++i)
        csv << name << "," << key.first << "," << key.second << ",off," << i + 1 << "," << v_off[i]
            << "\n";
    }
    c.progress->Step(std::string("revisits: ") + name);
  }
  // N laps of each scenario's loop: rendered frames of the same places
  // (the synthetic loop repeats every 24 frames), through the vision module.
  const int laps = c.o.quick ? 2 : 4;
  const int places[] = {2, 8, 14, 20};
  for (const std::string& scenario : c.o.scenarios) {
    for (bool with_memory : {true, false}) {
      Result<std::unique_ptr<SceneMemory>> mem = SceneMemory::Open(
          SceneMemoryOptions{}, (c.scratch.path / (scenario + "_laps.db")).string());
      if (!mem.ok()) {
        c.Note("scene memory: " + mem.status().message());
        break;
      }
      std::unique_ptr<SceneAnalyzer> vision = MakeLocalSceneAnalyzer();
      AgentOptions ao;
      ao.memory = with_memory ? mem->get() : nullptr;
      VirtualVehicle vehicle(Telemetry{});
      Agent agent(MakeLocalModules(), &vehicle, vision.get(), ao);
      std::map<std::pair<std::string, std::string>, std::vector<double>>& into =
          with_memory ? lap_on[scenario] : lap_off[scenario];
      for (int lap = 0; lap < laps; ++lap) {
        for (int place : places) {
          Result<SyntheticFrame> f = SyntheticScenarioFrame(scenario, Weather::kFog, false,
                                                            lap * 24 + place);
          if (!f.ok()) continue;
          Result<RenderedFrame> frame = RenderCameraFrame(f->view);
          if (!frame.ok()) continue;
          nlohmann::json tel = f->ego;
          tel.erase("set_speed_mph");
          (void)vehicle.Override(tel);
          TurnTrace t = agent.RunTurn(
              {"could you recommend a safe speed for this road", std::nullopt, frame->jpeg});
          if (t.proposal && t.proposal->arguments.contains("speed")) {
            double bucket = std::round(t.telemetry.pos_m / kSamePlaceRadiusM) * kSamePlaceRadiusM;
            into[{t.telemetry.edge + "@" + Fixed(bucket, 0), "fog"}].push_back(
                t.proposal->arguments["speed"].get<double>());
            // The driver accepts every proposal.
            agent.RunTurn({"yes", std::nullopt, std::nullopt});
          }
        }
      }
    }
    for (const auto& [key, v_on] : lap_on[scenario]) {
      const std::vector<double>& v_off = lap_off[scenario][key];
      double s_on = spread(v_on), s_off = spread(v_off);
      worst_on = std::max(worst_on, s_on);
      worst_off = std::max(worst_off, s_off);
      c.md << "| " << scenario << " laps (vision) | " << key.first << " | " << key.second << " | "
           << v_on.size() << " | " << list(v_on) << " | " << Fixed(s_on, 0) << " | "
           << list(v_off) << " | " << Fixed(s_off, 0) << " |\n";
      for (size_t i = 0; i < v_on.size(); ++i)
        csv << scenario << "-laps," << key.first << "," << key.second << ",on," << i + 1 << ","
            << v_on[i] << "\n";
      for (size_t i = 0; i < v_off.size(); ++i)
        csv << scenario << "-laps," << key.first << "," << key.second << ",off," << i + 1 << ","
            << v_off[i] << "\n";
    }
    c.progress->Step("revisits: " + scenario + " laps");
  }
  c.md << "\nLargest spread at any place: **" << Fixed(worst_on, 0) << " mph with memory**, "
       << Fixed(worst_off, 0) << " mph without.\n\n";
}

// ---------------------------------------------------------------- section 3a
void LocalLatency(Ctx& c) {
  c.md << "## 3. Latency per module\n\n### Local backend, by service type\n\n"
       << "Mean wall time per module (ms) measured in the turns' traces on this machine, local "
          "backend with the local vision module on rendered frames, no scene memory.\n\n";
  const int reps = c.o.quick ? 2 : 10;
  std::unique_ptr<SceneAnalyzer> vision = MakeLocalSceneAnalyzer();
  std::map<std::string, std::map<std::string, std::vector<double>>> ms;  // service -> module
  std::map<std::string, int> turns_of;
  for (int r = 0; r < reps; ++r) {
    Result<SyntheticFrame> f = SyntheticScenarioFrame(r % 2 ? "downtown" : "highway",
                                                      Weather::kUnknown, false, r);
    if (!f.ok()) continue;
    Result<RenderedFrame> frame = RenderCameraFrame(f->view);
    if (!frame.ok()) continue;
    VirtualVehicle vehicle(f->ego);
    Agent agent(MakeLocalModules(), &vehicle, vision.get());
    const std::pair<const char*, bool> script[] = {
        {"could you recommend a safe speed for this road", true},
        {"what is my set speed", false},
        {"set the speed to 30", false},
        {"yes", false},
        {"what's the weather like ahead", true},
    };
    for (const auto& [utterance, with_frame] : script) {
      TurnInput in{utterance, std::nullopt, std::nullopt};
      if (with_frame) in.frame = frame->jpeg;
      TurnTrace t = agent.RunTurn(in);
      ++turns_of[t.service];
      for (const char* m : {"refiner", "vision", "actuator", "responder"}) {
        auto it = t.modules.find(m);
        ms[t.service][m].push_back(it == t.modules.end() ? 0 : it->second.ms);
      }
    }
    c.progress->Show("latency: local run " + std::to_string(r + 1));
  }
  c.progress->Step("latency: local backend");
  std::ofstream csv = c.Csv("latency_local.csv");
  std::ofstream dat(c.out / "latency_local.dat");
  csv << "service,turns,refiner_ms,vision_ms,actuator_ms,responder_ms,total_ms\n";
  c.md << "| service | turns | refiner | vision | actuator | responder | total |\n"
       << "|---|---|---|---|---|---|---|\n";
  for (const char* service : {"conversational", "conversational_adas", "scene_aware"}) {
    if (!ms.count(service)) continue;
    double total = 0;
    std::vector<double> means;
    for (const char* m : {"refiner", "vision", "actuator", "responder"}) {
      means.push_back(Mean(ms[service][m]));
      total += means.back();
    }
    csv << service << "," << turns_of[service];
    dat << service;
    c.md << "| " << service << " | " << turns_of[service];
    for (double v : means) {
      csv << "," << Fixed(v, 3);
      dat << " " << Fixed(v, 3);
      c.md << " | " << Fixed(v, 2);
    }
    csv << "," << Fixed(total, 3) << "\n";
    dat << "\n";
    c.md << " | " << Fixed(total, 2) << " |\n";
  }
  dat.close();
  c.md << "\nThe paper measured its GPT-4o chain at seconds per module (vision 8-17 s); the "
          "local backend answers in milliseconds, the vision module dominating.\n\n";
  c.PlotOrNote("latency_local",
               "set title 'Local backend: latency per module by service type'\n"
               "set ylabel 'ms per turn'\nset style data histograms\n"
               "set style histogram rowstacked\nset style fill solid 0.8 border -1\n"
               "set boxwidth 0.6\nset key top left\nset grid ytics\nset yrange [0:*]\n"
               "plot 'latency_local.dat' using 2:xtic(1) title 'refiner', '' using 3 title "
               "'vision', '' using 4 title 'actuator', '' using 5 title 'responder'");
}

// The fake model: the scripted test double, usage counted with TokenCounter
// (completion tokens too), answering after fixed delays.
struct FakeModel {
  testing::ScriptedChatModel model;
  double text_delay_s = 0;
  double vision_delay_s = 0;
  TokenCounter counter;

  testing::CannedReply operator()(const testing::ReceivedRequest& req) {
    testing::CannedReply reply = model(req);
    nlohmann::json body = req.Json();
    std::string module = testing::ModuleOf(body);
    reply.delay_s = module == "vision" ? vision_delay_s : text_delay_s;
    nlohmann::json j = nlohmann::json::parse(reply.body, nullptr, false);
    if (j.is_object() && j.contains("choices") && j.contains("usage")) {
      const nlohmann::json& msg = j["choices"][0]["message"];
      std::string out = msg.value("content", nlohmann::json()).is_string()
                            ? msg["content"].get<std::string>()
                            : "";
      if (msg.contains("tool_calls")) out += msg["tool_calls"].dump();
      int completion = counter.CountText(out);
      j["usage"]["completion_tokens"] = completion;
      j["usage"]["total_tokens"] = j["usage"]["prompt_tokens"].get<int>() + completion;
      reply.body = j.dump();
    }
    return reply;
  }
};

Result<OpenAiBackend> FakeBackend(const testing::ChatTestServer& server, HistoryMode mode,
                                  double max_delay_s) {
  OpenAiBackendOptions o;
  o.config.base_url = server.base_url();
  o.config.api_key = "test-double";
  o.config.max_retries = 0;
  o.config.timeout_ms = static_cast<long>(max_delay_s * 1000 * 3 + 5000);
  o.config.sleep = [](double) {};
  o.history = mode;
  return MakeOpenAiBackend(o);
}

// ---------------------------------------------------------------- section 3b
void ModelLatency(Ctx& c) {
  double scale = c.o.quick ? 0.05 : 1.0;
  double td = c.o.text_delay_s * scale, vd = c.o.vision_delay_s * scale;
  c.md << "### Against a model with fixed delays: paper's sequential chain vs this pipeline\n\n"
       << "A fake Chat Completions server on loopback (the test double of tests/, a scripted "
          "model, not an LLM) answers every text call after " << Fixed(td, 2)
       << " s and every image call after " << Fixed(vd, 2)
       << " s. \"Pipeline\" is the agent's measured wall time for the turn (refiner and vision "
          "in flight together, refinements cached, scene memory on). \"Sequential chain\" "
          "sends the very requests that turn made one after another, as the paper's chain did, "
          "and measures that.\n\n";
  if (c.o.quick) c.Note("--quick: model delays scaled down 20x.");
  FakeModel fake;
  fake.text_delay_s = td;
  fake.vision_delay_s = vd;
  testing::ChatTestServer server(std::ref(fake));
  Result<OpenAiBackend> b = FakeBackend(server, HistoryMode::kBounded, vd);
  if (!b.ok()) {
    c.Note("openai backend against the fake server: " + b.status().message());
    return;
  }
  Result<SyntheticFrame> f = SyntheticScenarioFrame("highway", Weather::kFog, false, 0);
  Result<RenderedFrame> frame = f.ok() ? RenderCameraFrame(f->view) : Result<RenderedFrame>(f.status());
  if (!frame.ok()) {
    c.Note("render: " + frame.status().message());
    return;
  }
  Result<std::unique_ptr<SceneMemory>> mem =
      SceneMemory::Open(SceneMemoryOptions{}, (c.scratch.path / "latency.db").string());
  VirtualVehicle vehicle(f->ego);
  AgentOptions ao;
  ao.memory = mem.ok() ? mem->get() : nullptr;
  Agent agent(std::move(b->modules), &vehicle, b->vision.get(), ao);
  LlmConfig direct;
  direct.base_url = server.base_url();
  direct.api_key = "test-double";
  direct.max_retries = 0;
  direct.timeout_ms = static_cast<long>(vd * 1000 * 3 + 5000);
  std::unique_ptr<LlmClient> client = MakeHttpLlmClient(direct);
  struct Step {
    const char* label;
    const char* utterance;
    bool frame;
  };
  const Step script[] = {
      {"scene-aware, first visit", "could you recommend a safe speed for this road", true},
      {"confirm (actuation)", "yes", false},
      {"scene-aware, same place again", "could you recommend a safe speed for this road", true},
      {"conversational", "what is my set speed", false},
  };
  std::ofstream csv = c.Csv("latency_model.csv");
  csv << "turn,service,model_calls,vision_calls,pipeline_s,sequential_s,refiner_ms,vision_ms,"
         "actuator_ms,responder_ms,scene_source\n";
  c.md << "| turn | service | model calls | pipeline (s) | sequential chain (s) | saved | scene "
          "from |\n|---|---|---|---|---|---|---|\n";
  double sum_pipe = 0, sum_seq = 0;
  for (const Step& s : script) {
    size_t before = server.requests().size();
    TurnInput in{s.utterance, std::nullopt, std::nullopt};
    if (s.frame) in.frame = frame->jpeg;
    auto t0 = Clock::now();
    TurnTrace t = agent.RunTurn(in);
    double pipe = SecondsSince(t0);
    std::vector<testing::ReceivedRequest> reqs = server.requests();
    int vision_calls = 0;
    auto s0 = Clock::now();
    for (size_t i = before; i < reqs.size(); ++i) {
      nlohmann::json body = reqs[i].Json();
      ChatRequest r;
      r.module = testing::ModuleOf(body);
      if (r.module == "vision") ++vision_calls;
      r.messages = body["messages"];
      if (body.contains("tools")) r.tools = body["tools"];
      if (body.contains("tool_choice")) r.tool_choice = body["tool_choice"];
      if (body.contains("response_format")) r.response_format = body["response_format"];
      r.max_tokens = body.value("max_tokens", 300);
      (void)client->Complete(r);
    }
    double seq = SecondsSince(s0);
    int calls = static_cast<int>(reqs.size() - before);
    sum_pipe += pipe;
    sum_seq += seq;
    auto mod = [&](const char* m) {
      auto it = t.modules.find(m);
      return it == t.modules.end() ? 0.0 : it->second.ms;
    };
    csv << "\"" << s.label << "\"," << t.service << "," << calls << "," << vision_calls << ","
        << Fixed(pipe, 3) << "," << Fixed(seq, 3) << "," << Fixed(mod("refiner"), 1) << ","
        << Fixed(mod("vision"), 1) << "," << Fixed(mod("actuator"), 1) << ","
        << Fixed(mod("responder"), 1) << "," << t.scene_source << "\n";
    c.md << "| " << s.label << " | " << t.service << " | " << calls << " | " << Fixed(pipe, 2)
         << " | " << Fixed(seq, 2) << " | "
         << (seq > 0 ? Fixed(100 * (1 - pipe / seq), 0) + " %" : "-") << " | "
         << (t.scene_source.empty() ? "-" : t.scene_source) << " |\n";
    c.progress->Step(std::string("latency vs fake model: ") + s.label);
  }
  c.md << "| **all** | | | **" << Fixed(sum_pipe, 2) << "** | **" << Fixed(sum_seq, 2) << "** | "
       << (sum_seq > 0 ? Fixed(100 * (1 - sum_pipe / sum_seq), 0) + " %" : "-") << " | |\n\n"
       << "Model calls counts what the pipeline sent; a refinement answered from the cache or a "
          "scene answered from memory makes no call, so the sequential chain re-sends only what "
          "the pipeline really sent (the paper's chain would have called every module every "
          "turn, so its real cost is higher than this column).\n\n";
}

// ---------------------------------------------------------------- section 4
void Tokens(Ctx& c) {
  const int kInvocations = 23;
  c.md << "## 4. Tokens per module over a " << kInvocations << "-invocation session\n\n"
       << "The openai backend against the fake model server (no delay), which reports usage "
          "counted with scadas::TokenCounter on the requests it received (prompt) and the "
          "replies it sent (completion). The same scripted " << kInvocations
       << "-turn drive with bounded history (the prompt builder's budget) and unbounded "
          "history (every earlier turn verbatim, the paper's way).\n\n";
  Result<SyntheticFrame> f = SyntheticScenarioFrame("highway", Weather::kRain, false, 0);
  Result<RenderedFrame> frame = f.ok() ? RenderCameraFrame(f->view) : Result<RenderedFrame>(f.status());
  if (!frame.ok()) {
    c.Note("render: " + frame.status().message());
    return;
  }
  const std::pair<const char*, bool> script[] = {
      {"could you recommend a safe speed for this road", true},
      {"yes", false},
      {"what is my set speed", false},
      {"keep more distance from the car ahead", false},
      {"yes", false},
      {"what's the road like ahead", true},
      {"could you recommend a safe speed for this road", true},
      {"make it 5 slower", false},
  };
  const char* modules[] = {"refiner", "vision", "actuator", "responder"};
  std::map<std::string, std::vector<std::map<std::string, ModuleTiming>>> runs;
  for (HistoryMode mode : {HistoryMode::kBounded, HistoryMode::kUnbounded}) {
    std::string name = mode == HistoryMode::kBounded ? "bounded" : "unbounded";
    FakeModel fake;
    testing::ChatTestServer server(std::ref(fake));
    Result<OpenAiBackend> b = FakeBackend(server, mode, 1);
    if (!b.ok()) {
      c.Note("openai backend against the fake server: " + b.status().message());
      return;
    }
    VirtualVehicle vehicle(f->ego);
    Agent agent(std::move(b->modules), &vehicle, b->vision.get());
    for (int i = 0; i < kInvocations; ++i) {
      const auto& [utterance, with_frame] = script[i % std::size(script)];
      TurnInput in{utterance, std::nullopt, std::nullopt};
      if (with_frame) in.frame = frame->jpeg;
      runs[name].push_back(agent.RunTurn(in).modules);
    }
    c.progress->Step("tokens: " + name + " history");
  }
  std::ofstream csv = c.Csv("tokens.csv");
  std::ofstream dat(c.out / "tokens.dat");
  csv << "history,invocation,module,tokens_in,tokens_out\n";
  dat << "# invocation bounded_in unbounded_in bounded_out unbounded_out responder_b responder_u\n";
  std::map<std::string, std::map<std::string, std::pair<long, long>>> totals;
  for (int i = 0; i < kInvocations; ++i) {
    long in_b = 0, in_u = 0, out_b = 0, out_u = 0;
    for (const auto& [name, turns] : runs) {
      for (const char* m : modules) {
        auto it = turns[i].find(m);
        if (it == turns[i].end()) continue;
        csv << name << "," << i + 1 << "," << m << "," << it->second.tokens_in << ","
            << it->second.tokens_out << "\n";
        totals[name][m].first += it->second.tokens_in;
        totals[name][m].second += it->second.tokens_out;
        (name == "bounded" ? in_b : in_u) += it->second.tokens_in;
        (name == "bounded" ? out_b : out_u) += it->second.tokens_out;
      }
    }
    auto resp = [&](const std::string& name) {
      auto it = runs[name][i].find("responder");
      return it == runs[name][i].end() ? 0 : it->second.tokens_in;
    };
    dat << i + 1 << " " << in_b << " " << in_u << " " << out_b << " " << out_u << " "
        << resp("bounded") << " " << resp("unbounded") << "\n";
  }
  dat.close();
  c.md << "| module | input, bounded | input, unbounded | output, bounded | output, unbounded |\n"
       << "|---|---|---|---|---|\n";
  long tb = 0, tu = 0;
  for (const char* m : modules) {
    auto b = totals["bounded"][m], u = totals["unbounded"][m];
    tb += b.first;
    tu += u.first;
    c.md << "| " << m << " | " << b.first << " | " << u.first << " | " << b.second << " | "
         << u.second << " |\n";
  }
  c.md << "| **all** | **" << tb << "** | **" << tu << "** | | |\n\n";
  auto last_in = [&](const std::string& name, int i) {
    long s = 0;
    for (const auto& [m, t] : runs[name][i]) s += t.tokens_in;
    return s;
  };
  if (!runs["bounded"].empty()) {
    c.md << "Input tokens of the first and last invocation: bounded " << last_in("bounded", 0)
         << " -> " << last_in("bounded", kInvocations - 1) << ", unbounded "
         << last_in("unbounded", 0) << " -> " << last_in("unbounded", kInvocations - 1)
         << ".\n\n";
  }
  c.PlotOrNote("tokens_input",
               "set title 'Input tokens per invocation (all modules)'\n"
               "set xlabel 'invocation'\nset ylabel 'tokens'\nset key top left\nset grid\n"
               "set yrange [0:*]\n"
               "plot 'tokens.dat' using 1:2 with linespoints lw 2 title 'bounded history', "
               "'' using 1:3 with linespoints lw 2 title 'unbounded history', "
               "'' using 1:6 with lines dt 2 title 'responder, bounded', "
               "'' using 1:7 with lines dt 2 title 'responder, unbounded'");
  c.PlotOrNote("tokens_output",
               "set title 'Output tokens per invocation (all modules)'\n"
               "set xlabel 'invocation'\nset ylabel 'tokens'\nset key top left\nset grid\n"
               "set yrange [0:*]\n"
               "plot 'tokens.dat' using 1:4 with linespoints lw 2 title 'bounded history', "
               "'' using 1:5 with linespoints lw 2 title 'unbounded history'");
}

// ---------------------------------------------------------------- section 5
void VisionAccuracy(Ctx& c) {
  c.md << "## 5. Vision accuracy\n\n### Rendered frames (section 1's frames)\n\n";
  std::unique_ptr<SceneAnalyzer> vision = MakeLocalSceneAnalyzer();
  VisionEval rendered = EvaluateFrames(c.rendered, *vision);
  c.md << rendered.Markdown() << "\n";
  {
    std::ofstream j = c.Csv("vision_rendered.json");
    j << rendered.ToJson().dump(2) << "\n";
  }
  c.progress->Step("vision: rendered frames");
  std::string real = c.o.realdata_dir;
  if (real.empty()) {
    std::string src = c.o.source_dir.empty() ? SCADAS_SOURCE_DIR : c.o.source_dir;
    real = (fs::path(src) / ".." / "shared" / "realdata" / "images").lexically_normal().string();
  }
  fs::path labels = fs::path(real) / "LABELS.csv";
  c.md << "### Real photos (" << labels.string() << ")\n\n";
  if (!fs::exists(labels)) {
    c.Note("no labelled photos at " + labels.string() + ": real-photo accuracy skipped.");
  } else if (c.o.quick) {
    c.Note("--quick: real-photo accuracy skipped.");
  } else {
    Result<std::vector<LabelledFrame>> frames = ReadLabelsCsv(labels.string());
    if (!frames.ok()) {
      c.Note("labels: " + frames.status().message());
    } else {
      VisionEval r = EvaluateFrames(*frames, *vision, /*include_flagged=*/false);
      c.md << r.Markdown() << "\n";
      std::ofstream j = c.Csv("vision_real.json");
      j << r.ToJson().dump(2) << "\n";
    }
  }
  c.progress->Step("vision: real photos");
}

}  // namespace

Result<EvalSummary> RunEval(const EvalOptions& options, std::ostream& progress) {
  auto t0 = Clock::now();
  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (ec) return Status::IOError("cannot create " + options.out_dir + ": " + ec.message());
  EvalSummary summary;
  int steps = static_cast<int>(options.scenarios.size()) * 4 + 2 + 1 + 4 + 2 + 2;
  Progress bar(progress, steps);
  Ctx c{options, fs::path(options.out_dir), &bar, &summary, {}, {}, {}};
  std::ostringstream body;
  using Section = void (*)(Ctx&);
  const std::pair<const char*, Section> sections[] = {
      {"speed table", SpeedTable}, {"revisit consistency", Revisits},
      {"latency (local)", LocalLatency}, {"latency (fake model)", ModelLatency},
      {"tokens", Tokens}, {"vision accuracy", VisionAccuracy},
  };
  for (const auto& [title, run] : sections) {
    try {
      run(c);
      summary.sections.push_back(title);
    } catch (const std::exception& e) {
      c.Note(std::string(title) + " failed: " + e.what());
    }
  }
  bar.Finish();
  summary.wall_s = SecondsSince(t0);
  fs::path report = c.out / "report.md";
  std::ofstream out(report);
  out << "# scadas eval\n\n"
      << "The SC-ADAS paper's evaluation reproduced on this machine"
      << (options.quick ? " (--quick: fewer frames and turns, model delays scaled down)" : "")
      << ". Backend: " << options.backend << ". Every figure below was measured by this run, "
      << "in " << Fixed(summary.wall_s, 1) << " s wall time. CSV files and plots sit beside this "
      << "report.\n\n"
      << c.md.str();
  if (!out) return Status::IOError("cannot write " + report.string());
  summary.report_path = report.string();
  summary.files.push_back(report.string());
  return summary;
}

}  // namespace scadas
