// The agent with a real scene memory: the revisit rule, rejections, changed
// conditions, audit from memory, and the consistency it buys on revisits.
#include <gtest/gtest.h>

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "scadas/agent/agent.hpp"
#include "scadas/agent/fleet_words.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/memory/memory_outbox.hpp"
#include "scadas/memory/scene_memory.hpp"
#include "scadas/sim/virtual_vehicle.hpp"
#include "test_fixtures.hpp"

namespace scadas {
namespace {

namespace fs = std::filesystem;
using testing::SevenDriversChoose30InFogAt;
using testing::TempDir;

SceneFacts Facts(Weather w, double visibility_m, RoadType road = RoadType::kUrban) {
  SceneFacts f;
  f.road_type = road;
  f.weather = w;
  f.visibility_m = visibility_m;
  f.traffic = Traffic::kModerate;
  f.light = Light::kDay;
  return f;
}

// One driver session: an agent on a virtual vehicle, with the memory at `db`
// (opened for this session and closed with it, like one scadas process).
class Session {
 public:
  explicit Session(const std::string& db, bool with_memory = true,
                   const SceneMemoryOptions& memory_options = {}, Units units = Units::kImperial) {
    Telemetry t = testing::DowntownTelemetry();
    t.pos_m = 130;
    vehicle_ = std::make_unique<VirtualVehicle>(t);
    AgentOptions o;
    o.units = units;
    if (with_memory) {
      Result<std::unique_ptr<SceneMemory>> m = SceneMemory::Open(memory_options, db);
      EXPECT_TRUE(m.ok()) << m.status().ToString();
      if (m.ok()) memory_ = std::move(*m);
      o.memory = memory_.get();
    }
    agent_ = std::make_unique<Agent>(MakeLocalModules(), vehicle_.get(), nullptr, o);
  }

  // Puts the car at (edge, pos) with set speed `set_mph` and says `utterance`.
  TurnTrace At(const std::string& edge, double pos, const SceneFacts& facts,
               const std::string& utterance, std::optional<std::string> frame = std::nullopt,
               double set_mph = 45) {
    EXPECT_TRUE(
        vehicle_->Override({{"edge", edge}, {"pos_m", pos}, {"set_speed_mph", set_mph}}).ok());
    return agent_->RunTurn(TurnInput{utterance, facts, std::move(frame)});
  }
  TurnTrace Say(const std::string& utterance) {
    return agent_->RunTurn(TurnInput{utterance, std::nullopt, std::nullopt});
  }

  SceneMemory* memory() { return memory_.get(); }
  VirtualVehicle& vehicle() { return *vehicle_; }

 private:
  std::unique_ptr<SceneMemory> memory_;
  std::unique_ptr<VirtualVehicle> vehicle_;
  std::unique_ptr<Agent> agent_;
};

std::optional<double> ProposedMph(const TurnTrace& t) {
  if (!t.proposal || t.proposal->name != "set_speed") return std::nullopt;
  return t.proposal->arguments["speed"].get<double>();
}

constexpr const char* kAsk = "could you recommend a safe speed for this road";

TEST(AgentMemory, RevisitProposesTheDriversConfirmedValueAndSaysWhyInThisAndTheNextProcess) {
  TempDir dir;
  std::string db = dir.file("memory.db");
  {
    Session s(db);
    TurnTrace first = s.At("e12", 130, Facts(Weather::kRain, 250), kAsk);
    ASSERT_EQ(ProposedMph(first), 30);  // the policy: wet road, a third below 45
    EXPECT_TRUE(first.memory.empty());
    TurnTrace changed = s.Say("make it 25 instead");
    ASSERT_TRUE(changed.command && changed.command->ok);
    s.At("e40", 60, Facts(Weather::kClear, 1000), kAsk, std::nullopt, 35);
    ASSERT_TRUE(s.Say("yes").command);
    TurnTrace back = s.At("e12", 134, Facts(Weather::kRain, 250), kAsk);
    EXPECT_EQ(ProposedMph(back), 25);
    EXPECT_NE(back.response.find("Last time here in rain you chose 25 MPH"), std::string::npos)
        << back.response;
    ASSERT_FALSE(back.memory.empty());
    EXPECT_TRUE(back.memory.front().same_place && back.memory.front().same_conditions);
    EXPECT_EQ(back.memory.front().confirmed_speed_mph, 25);
    ASSERT_TRUE(s.Say("yes").command);
  }
  // A later process on the same file gets the same answer.
  Session next(db);
  TurnTrace back = next.At("e12", 126, Facts(Weather::kRain, 250), kAsk);
  EXPECT_EQ(ProposedMph(back), 25);
  EXPECT_NE(back.response.find("Last time here in rain you chose 25 MPH"), std::string::npos)
      << back.response;
  // And the audit answers from memory.
  TurnTrace here =
      next.At("e12", 128, Facts(Weather::kRain, 250), "what speed did I pick here last time");
  EXPECT_EQ(here.response, "Last time here in rain you chose 25 MPH, just now.");
  TurnTrace usual = next.Say("what do I usually set in rain");
  EXPECT_NE(usual.response.find("You usually choose 25 MPH in rain"), std::string::npos)
      << usual.response;
}

TEST(AgentMemory, DecisionsAndCommandsAreRecordedAgainstTheRecommendation) {
  TempDir dir;
  std::string db = dir.file("memory.db");
  Session s(db);
  TurnTrace first = s.At("e12", 130, Facts(Weather::kRain, 250), kAsk);
  ASSERT_TRUE(first.proposal);
  s.Say("make it 35 instead");
  auto rows = s.memory()->Audit({});
  ASSERT_TRUE(rows.ok());
  ASSERT_EQ(rows->size(), 1u);
  EXPECT_EQ(rows->front().recommended_mph, 30);
  EXPECT_EQ(rows->front().decision, "modified");
  EXPECT_EQ(rows->front().final_mph, 35);
  EXPECT_TRUE(rows->front().executed);
  auto stats = s.memory()->Stats();
  EXPECT_EQ(stats->commands, 1);
}

TEST(AgentMemory, ARejectedRecommendationIsNotOfferedAgainUnchanged) {
  TempDir dir;
  std::string db = dir.file("memory.db");
  Session s(db);
  ASSERT_EQ(ProposedMph(s.At("e12", 130, Facts(Weather::kRain, 250), kAsk)), 30);
  s.Say("no thanks");
  TurnTrace again = s.At("e12", 132, Facts(Weather::kRain, 250), kAsk);
  EXPECT_FALSE(again.proposal);
  EXPECT_NE(again.response.find("Last time here in rain you turned down 30 MPH"), std::string::npos)
      << again.response;
  // Elsewhere the same conditions still get the offer.
  EXPECT_EQ(ProposedMph(s.At("e99", 10, Facts(Weather::kRain, 250), kAsk)), 30);
}

TEST(AgentMemory, OtherConditionsAtAKnownPlaceAreRecomputedAndTheReplySaysWhatChanged) {
  TempDir dir;
  std::string db = dir.file("memory.db");
  Session s(db);
  s.At("e12", 130, Facts(Weather::kRain, 250), kAsk);
  s.Say("make it 35 instead");
  TurnTrace fog = s.At("e12", 131, Facts(Weather::kFog, 40), kAsk);
  ASSERT_TRUE(ProposedMph(fog));
  EXPECT_LT(*ProposedMph(fog), 35);  // the policy's value for fog, not the rain choice
  EXPECT_NE(fog.response.find("Last time here in rain you chose 35 MPH; now it is foggy"),
            std::string::npos)
      << fog.response;
  EXPECT_NE(fog.response.find("so I worked it out again"), std::string::npos);
}

std::string NoisyFrame(int shift, double noise, unsigned seed) {
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(190, 190, 190));
  cv::rectangle(img, {0, 120}, {320, 240}, {120, 125, 120}, cv::FILLED);
  std::vector<cv::Point> road = {
      {140 + shift, 120}, {180 + shift, 120}, {300 + shift, 240}, {20 + shift, 240}};
  cv::fillConvexPoly(img, road, cv::Scalar(100, 100, 100));
  cv::line(img, {160 + shift, 125}, {160 + shift, 240}, {220, 220, 220}, 3);
  cv::Mat n(img.size(), CV_16SC3), tmp;
  cv::theRNG().state = seed;
  cv::randn(n, cv::Scalar::all(0), cv::Scalar::all(noise));
  img.convertTo(tmp, CV_16SC3);
  tmp += n;
  tmp.convertTo(img, CV_8UC3);
  std::vector<uchar> buf;
  cv::imencode(".jpg", img, buf);
  return std::string(buf.begin(), buf.end());
}

// Ten passes through one fog bank on the highway: the frames differ by noise
// and a few pixels, and the visibility estimate wanders as a camera's would.
std::vector<int> TenFogRevisits(const std::string& db, bool with_memory) {
  const double visibility[] = {62, 48, 70, 55, 66, 50, 74, 58, 52, 68};
  Session s(db, with_memory);
  // The first pass: the policy's proposal, which the driver changes to 30.
  s.At("hw", 500, Facts(Weather::kFog, 60, RoadType::kHighway), kAsk, NoisyFrame(0, 6, 1), 55);
  s.Say("make it 30 instead");
  std::vector<int> proposed;
  for (int i = 0; i < 10; ++i) {
    s.At("elsewhere", 10, Facts(Weather::kClear, 1000, RoadType::kHighway), kAsk, std::nullopt, 55);
    s.Say("no");
    TurnTrace t = s.At("hw", 495 + i, Facts(Weather::kFog, visibility[i], RoadType::kHighway), kAsk,
                       NoisyFrame((i % 5) - 2, 6, 10 + i), 55);
    proposed.push_back(static_cast<int>(ProposedMph(t).value_or(-1)));
    s.Say("yes");
  }
  return proposed;
}

TEST(AgentMemory, TenRevisitsOfOnePlaceAndConditionsGiveOneValue) {
  TempDir dir;
  std::vector<int> with = TenFogRevisits(dir.file("with.db"), true);
  std::vector<int> without = TenFogRevisits(dir.file("unused.db"), false);
  auto spread = [](const std::vector<int>& v) {
    return *std::max_element(v.begin(), v.end()) - *std::min_element(v.begin(), v.end());
  };
  std::cout << "[ figures  ] proposals with memory:   " << nlohmann::json(with).dump() << " spread "
            << spread(with) << " mph\n";
  std::cout << "[ figures  ] proposals without memory:" << nlohmann::json(without).dump()
            << " spread " << spread(without) << " mph\n";
  EXPECT_EQ(spread(with), 0);
  // The driver's 30 was above the 25 recommended there: each return offers 25.
  EXPECT_EQ(with.front(), 25);
  EXPECT_GT(spread(without), 0);  // the policy alone follows the wandering estimate
}

// ISO-8601 UTC, `seconds` before now (the memory stamps its rows with it).
std::string IsoSecondsAgo(int seconds) {
  std::time_t t = std::time(nullptr) - seconds;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S.000Z", &tm);
  return buf;
}

// Issue 15 item 3: the driver confirmed 40 mph, drove on 150 m and asked
// "what speed did I pick here last time"; the answer was "I don't have a
// decision of yours stored for this place yet" while the trace showed it.
TEST(AgentMemory, WhatDidIPickHereAnswersFromTheNearestDecisionOnThisRoadWithWhereAndWhen) {
  TempDir dir;
  SceneMemoryOptions a_minute_ago;
  a_minute_ago.fixed_time = IsoSecondsAgo(70);
  Session s(dir.file("memory.db"), true, a_minute_ago);
  ASSERT_EQ(ProposedMph(s.At("e12", 130, Facts(Weather::kRain, 250), kAsk)), 30);
  ASSERT_TRUE(s.Say("make it 40 instead").command);
  TurnTrace on =
      s.At("e12", 280, Facts(Weather::kRain, 250), "what speed did I pick here last time");
  EXPECT_EQ(on.response, "You chose 40 MPH in rain about 150 m back on this road, a minute ago.");
  // The trace shows the decision the answer came from, and where it was.
  auto hit = std::find_if(on.memory.begin(), on.memory.end(),
                          [](const MemoryHit& h) { return h.confirmed_speed_mph == 40; });
  ASSERT_NE(hit, on.memory.end());
  EXPECT_FALSE(hit->same_place);
  EXPECT_EQ(hit->road_offset_m, -150);
  // Back at the very place, it is "here".
  EXPECT_EQ(
      s.At("e12", 140, Facts(Weather::kRain, 250), "what speed did I pick here last time").response,
      "Last time here in rain you chose 40 MPH, a minute ago.");
  // On another road, the newest decision, said as being elsewhere.
  EXPECT_EQ(
      s.At("e99", 10, Facts(Weather::kRain, 250), "what speed did I pick here last time").response,
      "I don't have a decision of yours on this road yet; the most recent was 40 MPH in rain "
      "on another road, a minute ago.");
  // The revisit rule keeps to the exact place: 150 m on, the policy's value.
  EXPECT_EQ(ProposedMph(s.At("e12", 280, Facts(Weather::kRain, 250), kAsk)), 30);
}

TEST(AgentMemory, AMetricDriversUsualChoiceIsSaidAsTheKmhTheyChose) {
  TempDir dir;
  Session s(dir.file("memory.db"), true, {}, Units::kMetric);
  for (const char* edge : {"e1", "e2"}) {
    s.At(edge, 10, Facts(Weather::kRain, 250), kAsk);
    ASSERT_TRUE(s.Say("make it 70 instead").command);  // 43.496 mph
  }
  TurnTrace usual = s.Say("what do I usually set in rain");
  EXPECT_NE(usual.response.find("You usually choose 70 km/h in rain (2 of your 2 decisions)"),
            std::string::npos)
      << usual.response;
}

TEST(AgentMemory, WithoutMemoryNothingIsRecalledAndTurnsStillRun) {
  Session s("", /*with_memory=*/false);
  TurnTrace t = s.At("e12", 130, Facts(Weather::kRain, 250), kAsk);
  EXPECT_EQ(ProposedMph(t), 30);
  EXPECT_TRUE(t.memory.empty());
  // Not "not yet": in this session nothing would ever be stored.
  EXPECT_EQ(s.Say("what speed did I pick here last time").response,
            "Scene memory is off in this session, so I keep no record of your decisions.");
}

}  // namespace
}  // namespace scadas

namespace scadas {
namespace {

SceneMemoryOptions DriverIs(const std::string& driver) {
  SceneMemoryOptions o;
  o.driver = driver;
  return o;
}

// Issue 18's must-show: one car, one memory file, two drivers. Each sets
// their own value at one fog bank; on the way back each is offered their
// own, and asking what they chose answers with their own choice alone.
TEST(AgentMemory, TwoDriversOfOneCarEachGetTheirOwnRevisitAndTheirOwnHistory) {
  TempDir dir;
  const std::string db = dir.file("family-car.db");
  // A highway fog bank thin enough that the policy allows both choices.
  const SceneFacts fog = Facts(Weather::kFog, 400, RoadType::kHighway);
  const nlohmann::json highway = {{"speed_limit_mph", 65}, {"road_type", "highway"}};
  for (auto [driver, mph] : {std::pair{"alice", 30}, std::pair{"bob", 40}}) {
    Session s(db, true, DriverIs(driver));
    ASSERT_TRUE(s.vehicle().Override(highway).ok());
    TurnTrace first = s.At("e12", 130, fog, kAsk);
    ASSERT_GE(ProposedMph(first).value_or(0), 40) << driver << ": " << first.response;
    EXPECT_EQ(first.response.find("Last time"), std::string::npos)
        << driver << " was offered another driver's choice: " << first.response;
    TurnTrace changed = s.Say("make it " + std::to_string(mph) + " instead");
    ASSERT_TRUE(changed.command && changed.command->ok) << driver << ": " << changed.response;
  }
  for (auto [driver, mph] : {std::pair{"alice", 30}, std::pair{"bob", 40}}) {
    Session s(db, true, DriverIs(driver));
    ASSERT_TRUE(s.vehicle().Override(highway).ok());
    TurnTrace back = s.At("e12", 134, fog, kAsk);
    EXPECT_EQ(ProposedMph(back), mph) << driver << ": " << back.response;
    const std::string mine = "Last time here in fog you chose " + std::to_string(mph) + " MPH";
    EXPECT_NE(back.response.find(mine), std::string::npos) << driver << ": " << back.response;
    ASSERT_FALSE(back.memory.empty());
    for (const MemoryHit& h : back.memory) EXPECT_EQ(h.confirmed_speed_mph, mph) << driver;
    s.Say("no");
    TurnTrace asked = s.At("e12", 128, fog, "what speed did I pick here last time");
    EXPECT_NE(asked.response.find(mine), std::string::npos) << driver << ": " << asked.response;
    const std::string other = std::to_string(mph == 30 ? 40 : 30) + " MPH";
    EXPECT_EQ(asked.response.find(other), std::string::npos) << driver << ": " << asked.response;
    TurnTrace usual = s.Say("what do I usually set in fog");
    EXPECT_EQ(usual.response.find(other), std::string::npos) << driver << ": " << usual.response;
  }
}

void StoreFleetKnowledge(const std::string& db, const std::vector<FleetPlaceSummary>& known) {
  Result<std::unique_ptr<MemoryOutbox>> outbox = MemoryOutbox::Open(db);
  ASSERT_TRUE(outbox.ok()) << outbox.status().ToString();
  std::vector<std::string> edges;
  for (const FleetPlaceSummary& f : known) edges.push_back(f.edge);
  ASSERT_TRUE((*outbox)->StoreFleetSummaries(edges, known).ok());
}

// Issue 18's fleet aggregate: at a place new to this driver the reply says
// what the fleet's drivers usually choose; the proposal stays the policy's,
// nothing runs without the driver's yes, and the fleet's value is never kept
// as this driver's choice. Once the driver has chosen here, theirs is said.
TEST(AgentMemory, AtAPlaceNewToTheDriverTheFleetsUsualChoiceIsSaidButNeverTakenAsTheirs) {
  TempDir dir;
  const std::string db = dir.file("car.db");
  const SceneFacts fog = Facts(Weather::kFog, 400, RoadType::kHighway);
  const nlohmann::json highway = {{"speed_limit_mph", 65}, {"road_type", "highway"}};
  const std::string fleet_says = "Drivers here in fog usually choose 30 MPH.";
  { Session opens_the_file(db, true, DriverIs("carol")); }
  StoreFleetKnowledge(db, {SevenDriversChoose30InFogAt("e12", 130)});

  Session s(db, true, DriverIs("carol"));
  ASSERT_TRUE(s.vehicle().Override(highway).ok());
  TurnTrace first = s.At("e12", 130, fog, kAsk);
  // "I recommend 40 MPH: fog wets the road ... Drivers here in fog usually
  // choose 30 MPH. Would you like to apply this setting?"
  EXPECT_NE(first.response.find(fleet_says), std::string::npos) << first.response;
  ASSERT_GE(ProposedMph(first).value_or(0), 40) << "the proposal is the policy's, not the fleet's";
  EXPECT_FALSE(first.command) << "nothing runs without a yes";
  // Elsewhere, and in other conditions here, the fleet knows nothing.
  EXPECT_EQ(s.At("e12", 130, Facts(Weather::kRain, 400, RoadType::kHighway), kAsk)
                .response.find("Drivers here"),
            std::string::npos);
  EXPECT_EQ(s.At("e40", 130, fog, kAsk).response.find("Drivers here"), std::string::npos);
  s.Say("no");
  AuditFilter decided;
  decided.decided_only = true;
  Result<std::vector<AuditEntry>> mine = s.memory()->Audit(decided);
  ASSERT_TRUE(mine.ok());
  for (const AuditEntry& e : *mine) {
    EXPECT_NE(e.final_mph, 30) << "the fleet's 30 was kept as carol's choice";
    EXPECT_NE(e.decision, "accepted");
  }

  // Carol's own choice here, and from then on hers is what she hears.
  s.At("e12", 130, fog, kAsk);
  TurnTrace chose = s.Say("make it 35 instead");
  ASSERT_TRUE(chose.command && chose.command->ok) << chose.response;
  TurnTrace back = s.At("e12", 134, fog, kAsk);
  EXPECT_EQ(ProposedMph(back), 35) << back.response;
  EXPECT_EQ(back.response.find("Drivers here"), std::string::npos) << back.response;
}

TEST(AgentMemory, TheFleetIsNotQuotedBelowKDriversNorAboveThePolicy) {
  TempDir dir;
  const std::string db = dir.file("car.db");
  const SceneFacts fog = Facts(Weather::kFog, 80, RoadType::kHighway);  // the policy: 30 at most
  { Session opens_the_file(db, true, DriverIs("dave")); }
  FleetPlaceSummary few = SevenDriversChoose30InFogAt("e12", 130);
  few.drivers = kFleetMinDrivers - 1;
  FleetPlaceSummary fast = SevenDriversChoose30InFogAt("e40", 130);
  fast.median_mph = 50;
  StoreFleetKnowledge(db, {few, fast});
  Session s(db, true, DriverIs("dave"));
  for (const char* edge : {"e12", "e40"}) {
    TurnTrace t = s.At(edge, 130, fog, kAsk);
    EXPECT_EQ(t.response.find("Drivers here"), std::string::npos) << edge << ": " << t.response;
    ASSERT_TRUE(ProposedMph(t));
    EXPECT_LE(*ProposedMph(t), 30) << edge;
    s.Say("no");
  }
}

}  // namespace
}  // namespace scadas
