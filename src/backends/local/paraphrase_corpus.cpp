#include "scadas/backends/local/paraphrase_corpus.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "scadas/core/adas_functions.hpp"

namespace scadas {
namespace embedded {
std::string_view ParaphraseCorpus();
}

uint32_t Fnv1a32(std::string_view s) {
  uint32_t h = 2166136261u;
  for (unsigned char c : s) {
    h ^= c;
    h *= 16777619u;
  }
  return h;
}

bool IsHeldOut(std::string_view utterance) { return Fnv1a32(utterance) % 5 == 0; }

namespace {

std::vector<std::string_view> SplitTabs(std::string_view line) {
  std::vector<std::string_view> out;
  size_t start = 0;
  for (size_t p = line.find('\t'); p != std::string_view::npos; p = line.find('\t', start)) {
    out.push_back(line.substr(start, p - start));
    start = p + 1;
  }
  out.push_back(line.substr(start));
  return out;
}

Status ParseSlots(const nlohmann::json& j, Slots* s) {
  if (!j.is_object()) return Status::InvalidArgument("slots must be a JSON object");
  for (const auto& [key, v] : j.items()) {
    if ((key == "speed" || key == "delta") && v.is_number()) {
      (key == "speed" ? s->speed : s->delta) = v.get<double>();
    } else if ((key == "gap" || key == "gap_delta") && v.is_number_integer()) {
      (key == "gap" ? s->gap : s->gap_delta) = v.get<int>();
    } else if (key == "enabled" && v.is_boolean()) {
      s->enabled = v.get<bool>();
    } else if (s->function && v.is_string()) {  // a choice of a table function
      s->choices[key] = v.get<std::string>();
    } else {
      return Status::InvalidArgument("unexpected slot '" + key + "': " + v.dump());
    }
  }
  return Status::Ok();
}

}  // namespace

Result<std::vector<Paraphrase>> ParseParaphrases(std::string_view tsv) {
  std::vector<Paraphrase> rows;
  int line_no = 0;
  size_t start = 0;
  while (start < tsv.size()) {
    size_t end = tsv.find('\n', start);
    if (end == std::string_view::npos) end = tsv.size();
    std::string_view line = tsv.substr(start, end - start);
    start = end + 1;
    ++line_no;
    if (line.empty() || line.front() == '#') continue;
    const std::string where = "paraphrases line " + std::to_string(line_no) + ": ";
    auto cols = SplitTabs(line);
    if (cols.size() != 5)
      return Status::InvalidArgument(where + "expected 5 tab-separated columns");
    Paraphrase p;
    p.utterance = std::string(cols[0]);
    if (cols[1] != "-") p.pending = std::string(cols[1]);
    // A function of the table asked for by name: its name is the intent.
    if (const AdasFunctionSpec* f = FindAdasFunction(cols[2]);
        f != nullptr && f->intent == Intent::kCallFunction) {
      p.intent = Intent::kCallFunction;
      p.slots.function = f->name;
    } else if (!ParseIntent(cols[2], &p.intent)) {
      return Status::InvalidArgument(where + "unknown intent '" + std::string(cols[2]) + "'");
    }
    auto slots = nlohmann::json::parse(cols[3], nullptr, /*allow_exceptions=*/false);
    if (slots.is_discarded()) return Status::InvalidArgument(where + "slots are not JSON");
    if (Status s = ParseSlots(slots, &p.slots); !s.ok())
      return Status::InvalidArgument(where + s.message());
    if (cols[4] != "train" && cols[4] != "heldout" && cols[4] != "fresh") {
      return Status::InvalidArgument(where + "split must be train, heldout or fresh");
    }
    // "fresh": hand-written outside the generator, measured only.
    p.heldout = cols[4] != "train";
    if (cols[4] != "fresh" && p.heldout != IsHeldOut(p.utterance)) {
      return Status::InvalidArgument(where + "split disagrees with the hash of the utterance");
    }
    rows.push_back(std::move(p));
  }
  return rows;
}

const std::vector<Paraphrase>& EmbeddedParaphrases() {
  // The embedded text is the committed file, checked by refiner_corpus_test;
  // a parse failure here is a build defect, so it yields an empty corpus.
  static const std::vector<Paraphrase> k = [] {
    auto r = ParseParaphrases(embedded::ParaphraseCorpus());
    return r.ok() ? std::move(*r) : std::vector<Paraphrase>{};
  }();
  return k;
}

bool IsActuating(Intent i) {
  switch (i) {
    case Intent::kSetSpeed:
    case Intent::kAdjustSpeed:
    case Intent::kSetFollowingDistance:
    case Intent::kSetLaneKeeping:
    case Intent::kCallFunction:
    case Intent::kConfirm:
    case Intent::kModify:
      return true;
    default:
      return false;
  }
}

bool Matches(const Paraphrase& gold, const Metadata& got) {
  if (gold.intent != got.intent) return false;
  const Slots& g = gold.slots;
  const Slots& s = got.slots;
  auto near = [](const std::optional<double>& want, const std::optional<double>& have) {
    return !want || (have && std::abs(*want - *have) <= 0.6);
  };
  if (!near(g.speed, s.speed) || !near(g.delta, s.delta)) return false;
  if (g.gap && g.gap != s.gap) return false;
  if (g.gap_delta && g.gap_delta != s.gap_delta) return false;
  if (g.enabled && g.enabled != s.enabled) return false;
  if (g.function && (g.function != s.function || g.choices != s.choices)) return false;
  return true;
}

RefinerScore ScoreRefiner(Refiner& refiner, const std::vector<Paraphrase>& rows, bool keep_misses) {
  RefinerScore score;
  for (const Paraphrase& p : rows) {
    RefinerContext ctx;
    ctx.pending_function = p.pending;
    Metadata got;
    if (auto q = refiner.Refine(p.utterance, ctx); q.ok()) got = q->metadata;
    const bool ok = Matches(p, got);
    const std::string name(ToString(p.intent));
    ++score.rows;
    ++score.per_intent_rows[name];
    if (ok) {
      ++score.correct;
      ++score.per_intent_correct[name];
    }
    const int column = IsActuating(got.intent) ? 0 : got.intent == Intent::kUnknown ? 2 : 1;
    ++score.confusion[IsActuating(p.intent) ? 1 : 0][column];
    if (IsActuating(p.intent) && IsActuating(got.intent) && !ok) ++score.wrong_actuation;
    if (keep_misses && !ok) {
      nlohmann::json j = got;
      score.misses.push_back(p.utterance + (p.pending ? " [" + *p.pending + "]" : "") + " | " +
                             name + " -> " + j["intent"].get<std::string>() + " " +
                             j["slots"].dump());
    }
  }
  return score;
}

}  // namespace scadas
