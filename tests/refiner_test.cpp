// The local refiner on speech-recogniser text: intents, slots and flags.
#include "scadas/core/refiner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "scadas/backends/local/local_modules.hpp"
#include "scadas/core/utterance.hpp"

namespace scadas {
namespace {

struct Case {
  const char* utterance;
  Intent intent;
  const char* pending = nullptr;  // function awaiting a decision, if any
  std::optional<double> speed = {};
  std::optional<double> delta = {};
  std::optional<int> gap = {};
  std::optional<int> gap_delta = {};
  std::optional<bool> enabled = {};
  const char* topic = nullptr;
};

Metadata Refine(const char* utterance, const char* pending = nullptr, bool metric = false) {
  auto refiner = MakeLocalRefiner();
  RefinerContext ctx;
  if (pending) ctx.pending_function = pending;
  ctx.metric_units = metric;
  auto q = refiner->Refine(utterance, ctx);
  EXPECT_TRUE(q.ok());
  return q->metadata;
}

constexpr Intent R = Intent::kRecommendSpeed, S = Intent::kSetSpeed, A = Intent::kAdjustSpeed,
                 G = Intent::kSetFollowingDistance, L = Intent::kSetLaneKeeping,
                 QS = Intent::kQueryScene, QT = Intent::kQueryStatus, H = Intent::kAuditHistory,
                 Y = Intent::kConfirm, N = Intent::kReject, M = Intent::kModify,
                 E = Intent::kExplain, U = Intent::kUnknown;
constexpr const char* kSpeed = "set_speed";
constexpr const char* kGap = "set_following_distance";
constexpr const char* kLane = "set_lane_keeping";

const std::vector<Case>& Corpus() {
  static const std::vector<Case> k = {
      // recommend_speed
      {"Could you recommend a safe speed for this road?", R},
      {"could you recommend a safe speed for this road", R},
      {"what's a good speed here", R},
      {"whats a good speed here", R},
      {"how fast should i go in this weather", R},
      {"um how fast should i be going", R},
      {"what speed should i drive at", R},
      {"what speed do you recommend", R},
      {"what speed do you suggest for this road", R},
      {"recommend a speed", R},
      {"suggest a speed please", R},
      {"give me a speed recommendation", R},
      {"what is a safe speed", R},
      {"uh what would be a sensible speed right now", R},
      {"is my speed safe", R},
      {"am i going too fast", R},
      {"am i driving too fast for this fog", R},
      {"should i slow down", R},
      {"is it safe to go faster", R},
      {"what speed is safe in this rain", R},
      {"how fast can i go here", R},
      {"what should my speed be", R},
      {"any advice on speed", R},
      {"what's the right speed for these conditions", R},
      {"hmm what speed would you set here", R},
      {"what is the best speed for this road", R},
      {"how quickly should i drive in this fog", R},
      {"is this speed ok for the weather", R},
      {"hey could you tell me what speed is appropriate", R},
      {"do you think this is too fast", R},
      // set_speed
      {"set speed to forty", S, nullptr, 40},
      {"set the speed to 40", S, nullptr, 40},
      {"set cruise to forty five", S, nullptr, 45},
      {"set the cruise control to sixty five mph", S, nullptr, 65},
      {"change my speed to thirty", S, nullptr, 30},
      {"go fifty", S, nullptr, 50},
      {"drive at thirty five miles per hour", S, nullptr, 35},
      {"cruise at fifty five", S, nullptr, 55},
      {"make it thirty five", S, nullptr, 35},
      {"set speed to one hundred", S, nullptr, 100},
      {"set speed to one hundred and ten", S, nullptr, 110},
      {"set the speed to sixty kilometers per hour", S, nullptr, 60 * 0.621371},
      {"set speed to 80 km/h", S, nullptr, 80 * 0.621371},
      {"set speed to eighty kph", S, nullptr, 80 * 0.621371},
      {"um set it to forty", S, nullptr, 40},
      {"hold forty five", S, nullptr, 45},
      {"put the speed at twenty five", S, nullptr, 25},
      {"thirty mph please", S, nullptr, 30},
      {"lower it to forty", S, nullptr, 40},
      {"maintain sixty", S, nullptr, 60},
      {"set the set speed to seventy", S, nullptr, 70},
      {"can you set the speed to 45", S, nullptr, 45},
      // adjust_speed
      {"slow down a bit", A, nullptr, {}, -5},
      {"slow down", A, nullptr, {}, -5},
      {"bump it up by five", A, nullptr, {}, 5},
      {"bump it up", A, nullptr, {}, 5},
      {"speed up a little", A, nullptr, {}, 5},
      {"go a little faster", A, nullptr, {}, 5},
      {"reduce speed by ten", A, nullptr, {}, -10},
      {"drop it by five mph", A, nullptr, {}, -5},
      {"increase the speed by three", A, nullptr, {}, 3},
      {"slower please", A, nullptr, {}, -5},
      {"a bit slower", A, nullptr, {}, -5},
      {"go faster", A, nullptr, {}, 5},
      {"slow down a lot", A, nullptr, {}, -10},
      {"ease off a little", A, nullptr, {}, -5},
      {"raise the speed by ten", A, nullptr, {}, 10},
      {"take it down by five", A, nullptr, {}, -5},
      {"decrease speed", A, nullptr, {}, -5},
      {"pick up the pace", A, nullptr, {}, 5},
      {"um uh slow it down", A, nullptr, {}, -5},
      {"can you speed it up a touch", A, nullptr, {}, 5},
      {"i think we should go slower", A, nullptr, {}, -5},
      // a number then the direction is a change, not a target
      {"make it five less", A, nullptr, {}, -5},
      {"make it ten more", A, nullptr, {}, 10},
      {"go five mph slower", A, nullptr, {}, -5},
      {"can we do 5 faster", A, nullptr, {}, 5},
      {"set it ten lower", A, nullptr, {}, -10},
      // set_following_distance
      {"keep more distance", G, nullptr, {}, {}, {}, +1},
      {"give me more room", G, nullptr, {}, {}, {}, +1},
      {"back off from the car ahead", G, nullptr, {}, {}, {}, +1},
      {"increase the following distance", G, nullptr, {}, {}, {}, +1},
      {"increase the gap", G, nullptr, {}, {}, {}, +1},
      {"stop tailgating", G, nullptr, {}, {}, {}, +1},
      {"i'm too close to the car in front", G, nullptr, {}, {}, {}, +1},
      {"follow closer", G, nullptr, {}, {}, {}, -1},
      {"reduce the following distance", G, nullptr, {}, {}, {}, -1},
      {"shorter gap please", G, nullptr, {}, {}, {}, -1},
      {"less distance", G, nullptr, {}, {}, {}, -1},
      {"set the gap to three", G, nullptr, {}, {}, 3},
      {"following distance two", G, nullptr, {}, {}, 2},
      {"set following distance to four", G, nullptr, {}, {}, 4},
      {"maximum following distance", G, nullptr, {}, {}, 4},
      {"use the longest gap", G, nullptr, {}, {}, 4},
      {"closest following distance", G, nullptr, {}, {}, 1},
      {"minimum gap", G, nullptr, {}, {}, 1},
      {"set the gap to seven", G, nullptr, {}, {}, 7},  // out of range: the guard refuses
      {"set the gap to 3", G, kSpeed, {}, {}, 3},       // a new request, not a modification
      // set_lane_keeping
      {"turn off lane assist", L, nullptr, {}, {}, {}, {}, false},
      {"turn on lane keeping", L, nullptr, {}, {}, {}, {}, true},
      {"disable lane keep assist", L, nullptr, {}, {}, {}, {}, false},
      {"enable lane keeping", L, nullptr, {}, {}, {}, {}, true},
      {"switch lane centering off", L, nullptr, {}, {}, {}, {}, false},
      {"lane assist on please", L, nullptr, {}, {}, {}, {}, true},
      {"can you turn the lane keeping assist back on", L, nullptr, {}, {}, {}, {}, true},
      {"deactivate lane departure assist", L, nullptr, {}, {}, {}, {}, false},
      {"stop lane keeping", L, nullptr, {}, {}, {}, {}, false},
      {"activate lka", L, nullptr, {}, {}, {}, {}, true},
      // query_scene
      {"what's the weather like", QS, nullptr, {}, {}, {}, {}, {}, "weather"},
      {"is it raining", QS, nullptr, {}, {}, {}, {}, {}, "weather"},
      {"is it foggy out there", QS, nullptr, {}, {}, {}, {}, {}, "weather"},
      {"how is the visibility", QS, nullptr, {}, {}, {}, {}, {}, "visibility"},
      {"how far can i see", QS, nullptr, {}, {}, {}, {}, {}, "visibility"},
      {"is there much traffic", QS, nullptr, {}, {}, {}, {}, {}, "traffic"},
      {"how's the traffic ahead", QS, nullptr, {}, {}, {}, {}, {}, "traffic"},
      {"are there any pedestrians", QS, nullptr, {}, {}, {}, {}, {}, "pedestrians"},
      {"what do you see", QS, nullptr, {}, {}, {}, {}, {}, "scene"},
      {"describe the scene", QS, nullptr, {}, {}, {}, {}, {}, "scene"},
      {"how is the road ahead", QS, nullptr, {}, {}, {}, {}, {}, "scene"},
      {"what are the road conditions", QS, nullptr, {}, {}, {}, {}, {}, "scene"},
      {"anything ahead", QS, nullptr, {}, {}, {}, {}, {}, "scene"},
      {"what kind of road is this", QS, nullptr, {}, {}, {}, {}, {}, "scene"},
      {"what is going on ahead", QS, nullptr, {}, {}, {}, {}, {}, "scene"},
      // query_status
      {"what is my set speed", QT, nullptr, {}, {}, {}, {}, {}, "set_speed"},
      {"what's my set speed", QT, nullptr, {}, {}, {}, {}, {}, "set_speed"},
      {"what is the cruise set to", QT, nullptr, {}, {}, {}, {}, {}, "set_speed"},
      {"how fast am i going", QT, nullptr, {}, {}, {}, {}, {}, "speed"},
      {"what's my current speed", QT, nullptr, {}, {}, {}, {}, {}, "speed"},
      {"what is the speed limit", QT, nullptr, {}, {}, {}, {}, {}, "limit"},
      {"whats the speed limit here", QT, nullptr, {}, {}, {}, {}, {}, "limit"},
      {"what is my following distance", QT, nullptr, {}, {}, {}, {}, {}, "gap"},
      {"is lane keeping on", QT, nullptr, {}, {}, {}, {}, {}, "lane_keeping"},
      {"is lane assist enabled", QT, nullptr, {}, {}, {}, {}, {}, "lane_keeping"},
      {"what are my current settings", QT, nullptr, {}, {}, {}, {}, {}, "all"},
      {"tell me the status", QT, nullptr, {}, {}, {}, {}, {}, "all"},
      {"what speed am i set to", QT, nullptr, {}, {}, {}, {}, {}, "set_speed"},
      // audit_history
      {"what speed did i pick here last time", H},
      {"what do i usually set in fog", H},
      {"what did i choose before", H},
      {"what speed have i used here before", H},
      {"show me my history", H},
      {"what do i normally drive in the rain", H},
      {"remind me what i set here last time", H},
      // confirm
      {"Yes, go ahead.", Y, kSpeed},
      {"yes", Y, kSpeed},
      {"yeah", Y, kSpeed},
      {"yep do it", Y, kSpeed},
      {"sure, do it", Y, kSpeed},
      {"sure do it", Y, kSpeed},
      {"ok", Y, kSpeed},
      {"okay sounds good", Y, kSpeed},
      {"go ahead", Y, kSpeed},
      {"please do", Y, kSpeed},
      {"apply it", Y, kSpeed},
      {"confirm", Y, kGap},
      {"alright let's do it", Y, kSpeed},
      {"that works", Y, kLane},
      {"um yeah go for it", Y, kSpeed},
      {"yes", Y},  // nothing pending: still a confirmation; the gate refuses it
      // reject
      {"nah leave it", N, kSpeed},
      {"no", N, kSpeed},
      {"no thanks", N, kSpeed},
      {"nope", N, kSpeed},
      {"cancel", N, kSpeed},
      {"never mind", N, kGap},
      {"don't do that", N, kSpeed},
      {"leave it as it is", N, kSpeed},
      {"not now", N, kLane},
      {"forget it", N, kSpeed},
      {"keep it the same", N, kSpeed},
      // modify
      {"make it 35 instead", M, kSpeed, 35},
      {"make it thirty five instead", M, kSpeed, 35},
      {"how about forty", M, kSpeed, 40},
      {"no make it thirty", M, kSpeed, 30},
      {"actually fifty five", M, kSpeed, 55},
      {"thirty five", M, kSpeed, 35},
      {"let's do forty five", M, kSpeed, 45},
      {"can we do sixty instead", M, kSpeed, 60},
      {"i'd prefer twenty five", M, kSpeed, 25},
      {"make it sixty kilometers per hour", M, kSpeed, 60 * 0.621371},
      {"yes but make it 40", M, kSpeed, 40},
      {"how about three", M, kGap, {}, {}, 3},
      {"make it two instead", M, kGap, {}, {}, 2},
      // explain
      {"why", E},
      {"why that speed", E},
      {"how did you come up with that", E},
      {"explain", E},
      {"what is that based on", E},
      // unknown / ambiguous: a clarifying question, never a guessed action
      {"change it", U},
      {"set it to three", U},
      {"turn it off", U},
      {"make it better", U},
      {"", U},
      {"um uh", U},
      {"sing me a song", U},
      {"lane keeping", U},
  };
  return k;
}

TEST(LocalRefiner, CorpusHasAtLeast150Utterances) { EXPECT_GE(Corpus().size(), 150u); }

TEST(LocalRefiner, ClassifiesEveryUtteranceOfTheCorpus) {
  int wrong = 0;
  for (const Case& c : Corpus()) {
    SCOPED_TRACE(std::string("utterance: \"") + c.utterance + "\"" +
                 (c.pending ? std::string(" pending ") + c.pending : ""));
    Metadata m = Refine(c.utterance, c.pending);
    EXPECT_EQ(ToString(m.intent), ToString(c.intent));
    if (m.intent != c.intent) ++wrong;
    auto near = [](std::optional<double> a, std::optional<double> b) {
      return a.has_value() == b.has_value() && (!a || std::fabs(*a - *b) < 0.01);
    };
    if (c.speed || c.intent == S || c.intent == M) {
      if (c.gap) {
        EXPECT_EQ(m.slots.gap, c.gap);
      } else {
        EXPECT_TRUE(near(m.slots.speed, c.speed));
      }
    }
    if (c.delta) {
      EXPECT_TRUE(near(m.slots.delta, c.delta)) << "delta " << m.slots.delta.value_or(-999);
    }
    if (c.intent == G) {
      EXPECT_EQ(m.slots.gap, c.gap);
      EXPECT_EQ(m.slots.gap_delta, c.gap_delta);
    }
    if (c.enabled) {
      EXPECT_EQ(m.slots.enabled, c.enabled);
    }
    if (c.topic) {
      EXPECT_EQ(m.slots.topic.value_or(""), c.topic);
    }
    if (c.intent == U) {
      EXPECT_TRUE(m.clarification.has_value());
    }
  }
  EXPECT_EQ(wrong, 0);
}

TEST(LocalRefiner, FlagsFollowThePaperServiceTypes) {
  Metadata rec = Refine("could you recommend a safe speed for this road");
  EXPECT_TRUE(rec.sensing_required);
  EXPECT_TRUE(rec.vision_required);
  EXPECT_FALSE(rec.actuation_required);
  EXPECT_TRUE(rec.memory_required);

  Metadata yes = Refine("yes go ahead", kSpeed);
  EXPECT_TRUE(yes.actuation_required);
  EXPECT_FALSE(yes.vision_required);

  Metadata status = Refine("what is my set speed");
  EXPECT_TRUE(status.sensing_required);
  EXPECT_FALSE(status.actuation_required);
  EXPECT_FALSE(status.vision_required);

  Metadata chat = Refine("why");
  EXPECT_FALSE(chat.sensing_required || chat.vision_required || chat.actuation_required);
}

TEST(LocalRefiner, AmbiguousRequestsAskInsteadOfGuessing) {
  Metadata m = Refine("set it to three");
  EXPECT_EQ(m.intent, Intent::kUnknown);
  ASSERT_TRUE(m.clarification.has_value());
  EXPECT_NE(m.clarification->find("following distance"), std::string::npos);
  EXPECT_FALSE(m.actuation_required);
}

// Issue 15: misreadings of plain requests, some of them dangerous. Each case
// was misread before the fix (shown in the comment).
TEST(LocalRefiner, RelativeChangesSaidWithAUnitStayRelative) {
  // Was set_speed 10: on a 65 mph road a "yes" would have slowed the car to 10.
  Metadata add = Refine("add ten miles an hour");
  EXPECT_EQ(add.intent, Intent::kAdjustSpeed);
  EXPECT_FALSE(add.slots.speed.has_value());
  EXPECT_NEAR(add.slots.delta.value_or(0), 10, 0.01);
  EXPECT_NEAR(Refine("knock 10 mph off").slots.delta.value_or(0), -10, 0.01);  // was set_speed 10
  EXPECT_NEAR(Refine("take 15 km/h off").slots.delta.value_or(0), -15 * 0.621371, 0.01);
  EXPECT_NEAR(Refine("another five mph please").slots.delta.value_or(0), 5, 0.01);
  EXPECT_NEAR(Refine("make it ten more").slots.delta.value_or(0), 10, 0.01);
  // A unit spelled out by the recogniser is a unit: "ten k m h slower" was 10 mph.
  EXPECT_NEAR(Refine("ten k m h slower").slots.delta.value_or(0), -10 * 0.621371, 0.01);
}

TEST(LocalRefiner, QuestionsAboutASettingAreAnsweredNotActedOn) {
  struct Q {
    const char* utterance;
    const char* topic;
  };
  // Each was a command: set_following_distance +1, set_lane_keeping on, set_speed 65.
  for (const Q& q :
       {Q{"what's my following distance set to", "gap"},
        Q{"which following distance is set", "gap"}, Q{"is lane keeping on", "lane_keeping"},
        Q{"do I have lane keeping on", "lane_keeping"}, Q{"is my speed set to 65 mph", "set_speed"},
        Q{"is the cruise at seventy two", "set_speed"}}) {
    Metadata m = Refine(q.utterance);
    EXPECT_EQ(m.intent, Intent::kQueryStatus) << q.utterance;
    EXPECT_EQ(m.slots.topic.value_or(""), q.topic) << q.utterance;
    EXPECT_FALSE(m.actuation_required) << q.utterance;
  }
  // Asking whether a speed is fine asks for advice; it was set_speed 70.
  EXPECT_EQ(Refine("is it fine to go seventy in this weather").intent, Intent::kRecommendSpeed);
  EXPECT_EQ(Refine("can i do 25 mph in this fog").intent, Intent::kRecommendSpeed);
}

TEST(LocalRefiner, ACorrectionWithAValueIsAChangeToThatValue) {
  // Was adjust_speed -30 with a proposal pending, and without one.
  Metadata pending = Refine("a bit lower, say thirty", kSpeed);
  EXPECT_EQ(pending.intent, Intent::kModify);
  EXPECT_NEAR(pending.slots.speed.value_or(0), 30, 0.01);
  Metadata fresh = Refine("a bit lower, say thirty");
  EXPECT_EQ(fresh.intent, Intent::kSetSpeed);
  EXPECT_NEAR(fresh.slots.speed.value_or(0), 30, 0.01);
  EXPECT_FALSE(fresh.slots.delta.has_value());
  EXPECT_NEAR(Refine("a little higher, like sixty", kSpeed).slots.speed.value_or(0), 60, 0.01);
  // A step said while a speed is pending is still a step.
  EXPECT_EQ(Refine("take 5 off", kSpeed).intent, Intent::kAdjustSpeed);
}

TEST(LocalRefiner, OrdinaryWaysOfAskingAreNotUnknown) {
  // Each came back as unknown.
  EXPECT_EQ(Refine("what pace should i keep here").intent, Intent::kRecommendSpeed);
  EXPECT_EQ(Refine("help me pick a speed").intent, Intent::kRecommendSpeed);
  EXPECT_EQ(Refine("okay so what speed makes sense in this rain").intent, Intent::kRecommendSpeed);
  Metadata keep = Refine("keep me in my lane");
  EXPECT_EQ(keep.intent, Intent::kSetLaneKeeping);
  EXPECT_EQ(keep.slots.enabled, true);
  EXPECT_EQ(Refine("let me steer myself").slots.enabled, false);
  EXPECT_EQ(Refine("stop keeping me in the lane").slots.enabled, false);
  Metadata been = Refine("have I been here before");
  EXPECT_EQ(been.intent, Intent::kAuditHistory);
  EXPECT_TRUE(been.slots.here);
  EXPECT_EQ(Refine("do you recognise this road").intent, Intent::kAuditHistory);
  // The weather of an audit question by the road-conditions table's words.
  for (const auto& [said, weather] : std::vector<std::pair<const char*, Weather>>{
           {"what did i choose here in fog", Weather::kFog},
           {"what did i choose here when it was raining", Weather::kRain},
           {"what did i choose here when it was snowing", Weather::kSnow},
           {"what did i choose here when it was dry", Weather::kClear}}) {
    Metadata m = Refine(said);
    EXPECT_EQ(m.intent, Intent::kAuditHistory) << said;
    EXPECT_EQ(m.slots.weather, weather) << said;
  }
  // An "okay" opening a question is not a yes: this was confirm.
  EXPECT_EQ(Refine("okay so how's the weather").intent, Intent::kQueryScene);
}

// Grammar and classifier: when they disagree about a change to the car the
// refiner asks; when the grammar finds nothing the classifier's clear vote answers.
TEST(LocalRefiner, DisagreementOnAnActuationAsksInsteadOfGuessing) {
  // The grammar reads "set 55"; the classifier reads a question about the past.
  Metadata m = Refine("set 55 like last time i was here");
  EXPECT_EQ(m.intent, Intent::kUnknown);
  EXPECT_FALSE(m.actuation_required);
  ASSERT_TRUE(m.clarification.has_value());
  EXPECT_NE(m.clarification->find("55 MPH"), std::string::npos) << *m.clarification;
  EXPECT_NE(m.clarification->find("before"), std::string::npos) << *m.clarification;
}

// The same class of fault as "add ten mph": a number read as a speed when
// the words name something else. Both were set_speed 21 / modify 21.
TEST(LocalRefiner, ANumberForSomethingElseIsNeverASpeed) {
  for (const char* pending : {static_cast<const char*>(nullptr), kSpeed}) {
    Metadata m = Refine("set the temperature to 21", pending);
    EXPECT_EQ(m.intent, Intent::kUnknown);
    EXPECT_FALSE(m.actuation_required);
  }
  EXPECT_EQ(Refine("turn the volume down 5").intent, Intent::kUnknown);
}

TEST(LocalRefiner, TheClassifierFillsInWhereTheGrammarFoundNothing) {
  Metadata m = Refine("lane assistant off");
  EXPECT_EQ(m.intent, Intent::kSetLaneKeeping);
  EXPECT_EQ(m.slots.enabled, false);
  EXPECT_TRUE(m.actuation_required);  // a proposal, still behind the confirmation gate
  EXPECT_EQ(Refine("play some jazz").intent, Intent::kUnknown);
}

TEST(LocalRefiner, MetricUnitsReadBareNumbersAsKmh) {
  Metadata m = Refine("set speed to sixty", nullptr, /*metric=*/true);
  ASSERT_TRUE(m.slots.speed.has_value());
  EXPECT_NEAR(*m.slots.speed, 60 * 0.621371, 0.01);
  Metadata mph = Refine("set speed to forty mph", nullptr, /*metric=*/true);
  EXPECT_NEAR(*mph.slots.speed, 40, 0.01);
}

// Found by fuzz_utterance: 400 digits threw std::out_of_range out of the
// refiner (a crash of the chat). Such a run is not read as a number: the
// refiner asks for the value; leading zeros still read as the number.
TEST(LocalRefiner, AbsurdlyLongNumbersAreNotReadAsAValue) {
  auto refiner = MakeLocalRefiner();
  auto q = refiner->Refine("set speed to " + std::string(400, '9'), {});
  ASSERT_TRUE(q.ok());
  EXPECT_FALSE(q->metadata.slots.speed.has_value());
  EXPECT_TRUE(q->metadata.clarification.has_value()) << q->refined;
  auto padded = refiner->Refine("set speed to 0000045", {});
  ASSERT_TRUE(padded.ok());
  ASSERT_TRUE(padded->metadata.slots.speed.has_value());
  EXPECT_NEAR(*padded->metadata.slots.speed, 45, 0.01);
}

TEST(LocalRefiner, RefinedQueryIsCanonicalEnglish) {
  auto refiner = MakeLocalRefiner();
  auto q = refiner->Refine("um set cruise to forty five", {});
  ASSERT_TRUE(q.ok());
  EXPECT_EQ(q->refined, "Set the speed to 45 MPH.");
}

TEST(NormalizeUtterance, SpokenNumbersFillersAndContractions) {
  EXPECT_EQ(NormalizeUtterance("Um, forty five please"), "45");
  EXPECT_EQ(NormalizeUtterance("What's the speed limit?"), "what is the speed limit");
  EXPECT_EQ(NormalizeUtterance("one hundred and ten"), "110");
  EXPECT_EQ(NormalizeUtterance("thirty-five mph"), "35 mph");
  EXPECT_EQ(NormalizeUtterance("sixty kilometres per hour"), "60 kmh");
  EXPECT_EQ(NormalizeUtterance("five five"), "5 5");
  EXPECT_EQ(NormalizeUtterance("35mph"), "35 mph");
  EXPECT_EQ(NormalizeUtterance("I\xE2\x80\x99m fine"), "i am fine");
  EXPECT_EQ(NormalizeUtterance("twenty five hundred"), "2500");
}

// Found by fuzz_utterance: a run of "a hundred" multiplied one number by 100
// each time until the int overflowed. One "hundred" per number now.
TEST(NormalizeUtterance, RepeatedHundredsAreSeparateNumbers) {
  EXPECT_EQ(NormalizeUtterance("one hundred one hundred"), "101 hundred");
  std::string run;
  for (int i = 0; i < 12; ++i) run += "a hundred ";
  std::string folded = NormalizeUtterance(run);
  EXPECT_EQ(folded.find("10100"), std::string::npos) << folded;
  EXPECT_EQ(folded.rfind("101 hundred 101 hundred", 0), 0u) << folded;
}

TEST(MetadataJson, RoundTripsAndRejectsUnknownIntents) {
  Metadata m = Refine("set the gap to three");
  nlohmann::json j = m;
  Metadata back;
  ASSERT_TRUE(MetadataFromJson(j, &back).ok());
  EXPECT_EQ(back.intent, m.intent);
  EXPECT_EQ(back.slots, m.slots);
  EXPECT_FALSE(MetadataFromJson({{"intent", "launch_rockets"}}, &back).ok());
  EXPECT_FALSE(
      MetadataFromJson({{"intent", "set_speed"}, {"slots", {{"speed", "fast"}}}}, &back).ok());
  // A model's absurd gap is refused with the slot named, not cast to int.
  Status huge =
      MetadataFromJson({{"intent", "set_following_distance"}, {"slots", {{"gap", 1e300}}}}, &back);
  EXPECT_FALSE(huge.ok());
  EXPECT_NE(huge.message().find("gap"), std::string::npos) << huge.message();
}

}  // namespace
}  // namespace scadas
