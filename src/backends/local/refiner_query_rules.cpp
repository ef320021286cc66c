// Grammar rules for questions: what the driver chose before, why the last
// recommendation, what a setting is, what the road is like (see
// refiner_rules.hpp).
#include <optional>
#include <string>

#include "refiner_rules.hpp"
#include "scadas/core/road_conditions.hpp"
#include "scadas/core/scene.hpp"

namespace scadas::grammar {
namespace {

// The weather a question names ("what did I choose in fog"), by the
// road-conditions table's words for it (its word, synonyms and what a driver
// says of it). The last rows first: the slippery ones before clear's "dry".
std::optional<Weather> WeatherNamed(const Text& t) {
  const std::vector<WeatherRow>& table = WeatherTable();
  for (auto row = table.rbegin(); row != table.rend(); ++row) {
    std::vector<std::string_view> words = row->synonyms;
    words.push_back(row->word);
    words.insert(words.end(), row->heard.begin(), row->heard.end());
    for (std::string_view w : words) {
      if (t.Has(std::string(w).c_str())) return row->weather;
    }
  }
  return std::nullopt;
}

// "have I been here before", "do you recognise this road": the driver asks
// whether memory knows this place.
bool BeenHereBefore(const Text& t) {
  return t.HasAny({"been here",         "been on this",    "been this way", "i have been",
                   "we have been",      "driven this",     "driven here",   "come through here",
                   "came through here", "passed through",  "remember this", "recognise this",
                   "recognize this",    "do we know this", "was i here",    "were we here",
                   "drive this way",    "drove this way",  "past choices",  "my past",
                   "what did i do here"});
}

// "is lane keeping on", "what is my following distance set to", "is the
// cruise at 70": a question about a setting is answered, never read as a
// change to it (the words "set" and "on" in it are not commands).
bool IsQuestion(const Text& t) {
  if (t.StartsWithAny({"can you", "could you", "would you", "will you"})) {
    return t.StartsWithAny(
        {"can you tell", "could you tell", "would you tell", "can you check", "could you check"});
  }
  if (t.StartsWithAny({"how about", "what about"})) return false;
  return t.StartsWithAny({"what", "which", "how", "is", "are", "am i", "do i", "do we", "do you",
                          "does", "did you", "was", "tell me", "remind me", "check"});
}

}  // namespace

bool Audit(const Text& t, Rule* r) {
  bool past =
      t.HasAny({"last time", "before", "previously", "usually", "normally", "typically", "history",
                "in the past", "did i", "have i", "my preference", "my preferences", "i chose",
                "i picked", "i usually", "earlier", "what have i"});
  bool choice = t.HasAny({"pick",    "picked",    "choose", "chose",   "chosen",     "set",
                          "select",  "selected",  "use",    "used",    "accept",     "accepted",
                          "go with", "went with", "prefer", "history", "preference", "preferences",
                          "drive",   "drove",     "decide", "decided", "pick here",  "speed"});
  if (BeenHereBefore(t)) {
    past = choice = true;
  }
  if (!past || !choice) return false;
  if (BeenHereBefore(t) ||
      t.HasAny({"do i usually", "do i normally", "do i typically", "did i", "have i", "what is my",
                "show", "tell me", "what", "how", "remind", "history", "my preference"}) ||
      t.StartsWith("what")) {
    r->intent = Intent::kAuditHistory;
    r->slots.here = t.HasAny(
        {"here", "this place", "this spot", "this road", "this stretch", "this way", "somewhere"});
    r->slots.weather = WeatherNamed(t);
    r->refined = std::string("What did I choose") + (r->slots.here ? " here" : "") +
                 (r->slots.weather ? " in " + std::string(ToString(*r->slots.weather)) : "") +
                 " before?";
    return true;
  }
  return false;
}

bool Explain(const Text& t, Rule* r) {
  if (t.StartsWithAny({"why", "explain", "how come", "what makes you"}) ||
      t.HasAny({"how did you come up", "how did you get", "how did you decide",
                "what is that based on", "what is it based on", "why that", "why is that",
                "reasoning", "the reason", "explain", "makes you say", "come from"})) {
    r->intent = Intent::kExplain;
    r->refined = "Explain the last recommendation.";
    return true;
  }
  return false;
}

bool SettingQuestion(const Text& t, Rule* r) {
  if (!IsQuestion(t)) return false;
  // "is 60 safe here", "should I slow down": advice, not a reading.
  if (t.HasAny({"safe", "should", "ok", "okay", "fine", "alright", "too fast", "too slow",
                "recommend", "suggest", "good", "best", "better", "sensible", "advice",
                "makes sense", "can i", "could i"})) {
    return false;
  }
  struct Topic {
    bool asked;
    const char* topic;
    const char* refined;
  };
  const Topic topics[] = {
      {AboutLaneKeeping(t), "lane_keeping", "Is lane keeping on?"},
      {t.HasAny({"following distance", "distance setting", "gap", "following", "how far back",
                 "set to follow"}),
       "gap", "What is the following distance setting?"},
      {t.HasAny({"limit"}), "limit", "What is the speed limit here?"},
      {t.HasAny({"set speed", "cruise", "speed set", "set the speed", "you set the speed",
                 "speed have you set", "am i set", "set to", "set at"}),
       "set_speed", "What is my set speed?"},
      {t.HasAny({"my speed", "how fast am i", "speed am i", "current speed", "how fast are we"}),
       "speed", "How fast am I going?"},
  };
  for (const Topic& topic : topics) {
    if (!topic.asked) continue;
    r->intent = Intent::kQueryStatus;
    r->slots.topic = topic.topic;
    r->refined = topic.refined;
    return true;
  }
  return false;
}

bool QueryStatus(const Text& t, Rule* r) {
  struct Topic {
    std::initializer_list<const char*> words;
    const char* topic;
    const char* refined;
  };
  static const Topic kTopics[] = {
      {{"set speed", "cruise speed", "cruise set", "cruise control set", "acc set", "set to",
        "target speed", "cruise at", "cruise control at"},
       "set_speed",
       "What is my set speed?"},
      {{"speed limit", "limit here", "posted limit", "limit on this road", "the limit"},
       "limit",
       "What is the speed limit here?"},
      {{"how fast am i", "my speed", "current speed", "how fast are we", "what speed am i",
        "what speed are we", "going right now", "doing right now", "my current speed",
        "speedometer"},
       "speed",
       "How fast am I going?"},
      {{"settings", "status", "what is on", "everything set", "adas", "cruise control on", "acc on",
        "is cruise"},
       "all",
       "What are my current driver-assistance settings?"},
  };
  bool question =
      t.StartsWithAny({"what", "how", "is", "are", "tell", "show", "give", "check", "can you tell",
                       "could you tell", "do you know", "which", "remind"}) ||
      t.HasAny({"what is", "how fast am", "tell me"});
  if (!question) return false;
  for (const auto& topic : kTopics) {
    for (const char* w : topic.words) {
      if (t.Has(w)) {
        r->intent = Intent::kQueryStatus;
        r->slots.topic = topic.topic;
        r->refined = topic.refined;
        return true;
      }
    }
  }
  return false;
}

bool QueryScene(const Text& t, Rule* r) {
  struct Topic {
    std::initializer_list<const char*> words;
    const char* topic;
    const char* refined;
  };
  static const Topic kTopics[] = {
      {{"visibility", "how far can", "see far", "how far ahead can"},
       "visibility",
       "How far can I see?"},
      {{"weather", "raining", "rain", "foggy", "fog", "wet", "sunny", "misty", "snowing"},
       "weather",
       "What is the weather like?"},
      {{"traffic", "cars ahead", "vehicles ahead", "busy", "congested", "congestion",
        "cars in front", "cars", "in front", "how many cars"},
       "traffic",
       "How is the traffic?"},
      {{"pedestrian", "pedestrians", "people", "anyone", "walkers", "crossing", "walking"},
       "pedestrians",
       "Are there pedestrians?"},
      {{"what do you see",
        "what can you see",
        "what you see",
        "describe",
        "scene",
        "road ahead",
        "road conditions",
        "conditions",
        "what is ahead",
        "anything ahead",
        "look like",
        "what is it like",
        "what kind of road",
        "the road",
        "surroundings",
        "around us",
        "what is out there",
        "going on",
        "happening",
        "ahead"},
       "scene",
       "Describe the current scene."},
  };
  bool question = t.StartsWithAny({"what", "how", "is", "are", "tell", "describe", "any",
                                   "anything", "can you", "could you", "do you", "give", "look",
                                   "check", "whats", "there", "which"}) ||
                  t.HasAny({"what is", "is there", "are there", "tell me", "describe"});
  if (!question) return false;
  for (const auto& topic : kTopics) {
    for (const char* w : topic.words) {
      if (t.Has(w)) {
        r->intent = Intent::kQueryScene;
        r->slots.topic = topic.topic;
        r->refined = topic.refined;
        return true;
      }
    }
  }
  return false;
}

}  // namespace scadas::grammar
