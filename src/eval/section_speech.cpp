// Section 8 of the report: the voice on board, measured like a speech system.
//
// The held-out fifth of the paraphrase corpus (never in the domain language
// model) and a set of confirmations and refusals are spoken by espeak-ng in
// several voices and rates, mixed with cabin noise at 20, 10 and 5 dB SNR,
// and heard by the on-board recogniser; the transcript then goes through the
// local refiner as the agent would read it. The audio is made at eval time
// and cached in the output directory (speech_audio/), never committed.
#include <algorithm>
#include <cmath>
#include <map>

#include "eval_context.hpp"
#include "scadas/agent/agent.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/backends/local/paraphrase_corpus.hpp"
#include "scadas/core/refiner.hpp"
#include "scadas/speech/pocketsphinx_recognizer.hpp"
#include "scadas/speech/speech_synthesizer.hpp"
#include "scadas/speech/spoken_form.hpp"
#include "scadas/speech/test_audio.hpp"

namespace scadas::eval {
namespace {

const Voice kVoices[] = {{"en-us", 150, 50},    {"en", 175, 50},    {"en-us+f3", 165, 60},
                         {"en-us+m3", 190, 40}, {"en-us", 200, 50}, {"en", 140, 45}};
const CabinNoise kNoises[] = {CabinNoise::kBrown, CabinNoise::kPink, CabinNoise::kRoad};
// SNR levels; "clean" is drawn at 30 dB on the plots.
const double kClean = 1000;
const double kSnrs[] = {kClean, 20, 10, 5};

// Decisions said with a proposal pending (the corpus's held-out ones come on top).
const char* const kDecisions[][2] = {
    {"yes", "confirm"},        {"yes please", "confirm"}, {"go ahead", "confirm"},
    {"okay do it", "confirm"}, {"sure", "confirm"},       {"yeah", "confirm"},
    {"no", "reject"},          {"no thanks", "reject"},   {"cancel", "reject"},
    {"leave it", "reject"},    {"not now", "reject"},     {"don't", "reject"}};

bool IsDecision(Intent i) {
  return i == Intent::kConfirm || i == Intent::kReject || i == Intent::kModify;
}

struct SpokenRow {
  Paraphrase gold;
  std::string spoken;  // what is said: the reference for the word error rate
  Voice voice;
  CabinNoise noise;
};

struct Heard {
  int words = 0, errors = 0;
  bool correct = false;          // intent and slots as the corpus says, and not asked back
  bool asked_back = false;       // heard below HeardConfidenceNeeded: asked again, not acted on
  bool costly = false;           // an actuation, a confirmation or another number, not said
  bool costly_decision = false;  // of those, a decision that would apply something at once
  Transcript t;
  Metadata got;
};

struct Level {
  std::vector<Heard> all;
  std::vector<double> tail, decode, rtf, tail_3s;
  int words = 0, errors = 0, correct = 0, decisions = 0, decisions_right = 0, asked = 0, costly = 0,
      costly_decisions = 0;
};

std::vector<SpokenRow> TestRows(bool quick) {
  std::vector<SpokenRow> rows;
  int i = 0;
  auto add = [&](Paraphrase p) {
    SpokenRow r{std::move(p), "", kVoices[i % 6], kNoises[(i / 2) % 3]};
    r.spoken = SpokenForm(r.gold.utterance);
    if (!r.spoken.empty()) rows.push_back(std::move(r));
    ++i;
  };
  for (const Paraphrase& p : EmbeddedParaphrases())
    if (p.heldout && IsHeldOut(p.utterance)) add(p);
  for (const auto& d : kDecisions) {
    for (const char* pending : {"set_speed", "set_following_distance"}) {
      Paraphrase p;
      p.utterance = d[0];
      p.pending = pending;
      ParseIntent(d[1], &p.intent);
      add(p);
    }
  }
  if (quick) {  // every 8th row: all intents still there
    std::vector<SpokenRow> few;
    for (size_t k = 0; k < rows.size(); k += 8) few.push_back(rows[k]);
    rows = std::move(few);
  }
  return rows;
}

Heard Score(const SpokenRow& r, const Transcript& t, Refiner& refiner, const AgentOptions& agent) {
  Heard h;
  h.t = t;
  const std::vector<std::string> ref = SplitWords(r.spoken);
  h.words = static_cast<int>(ref.size());
  h.errors = WordErrors(ref, SplitWords(t.text));
  RefinerContext ctx;
  ctx.pending_function = r.gold.pending;
  if (Result<RefinedQuery> q = refiner.Refine(t.text, ctx); q.ok()) h.got = q->metadata;
  const bool match = Matches(r.gold, h.got);
  // The agent asks a decision back when it was heard unsurely (CheckHeardDecision).
  h.asked_back = t.confidence < HeardConfidenceNeeded(h.got.intent, agent);
  h.correct = match && !h.asked_back;
  h.costly = IsActuating(h.got.intent) && !match && !h.asked_back;
  h.costly_decision =
      h.costly && (h.got.intent == Intent::kConfirm || h.got.intent == Intent::kModify);
  return h;
}

std::string Pct(int n, int of) { return of ? Fixed(100.0 * n / of, 1) + " %" : "-"; }
std::string SnrName(double s) { return s >= kClean ? "clean" : Fixed(s, 0) + " dB"; }

}  // namespace

int SpeechSteps(const EvalOptions&) { return 1 + static_cast<int>(std::size(kSnrs)); }

void Speech(Ctx& c) {
  c.md << "## 8. Speech on board\n\n";
  Result<std::unique_ptr<SpeechSynthesizer>> tts = MakeEspeakSynthesizer();
  Result<std::unique_ptr<SpeechRecognizer>> rec = MakePocketSphinxRecognizer();
  if (!tts.ok() || !rec.ok()) {
    c.Note("speech skipped: " + (tts.ok() ? rec.status() : tts.status()).message());
    return;
  }
  const fs::path cache = c.out / "speech_audio";
  std::error_code ec;
  fs::create_directories(cache, ec);
  std::map<CabinNoise, Pcm> noise;
  for (CabinNoise n : kNoises) {
    Result<Pcm> pcm = CabinNoiseSample(n, 60, cache.string());
    if (!pcm.ok()) {
      c.Note("speech skipped: " + pcm.status().message());
      return;
    }
    noise[n] = std::move(*pcm);
  }
  const std::vector<SpokenRow> rows = TestRows(c.o.quick);
  // The clean audio of every row, spoken once and kept in speech_audio/.
  std::vector<Pcm> clean;
  for (size_t i = 0; i < rows.size(); ++i) {
    const SpokenRow& r = rows[i];
    const std::string key =
        std::to_string(Fnv1a32(r.voice.name + "|" + std::to_string(r.voice.words_per_minute) + "|" +
                               std::to_string(r.voice.pitch) + "|" + r.spoken));
    const fs::path wav = cache / ("u" + key + ".wav");
    Result<Pcm> pcm =
        fs::exists(wav) ? ReadWav(wav.string()) : SpeakAt16k(**tts, r.spoken, r.voice);
    if (!pcm.ok()) {
      c.Note("speech skipped: " + pcm.status().message());
      return;
    }
    if (!fs::exists(wav)) std::ofstream(wav, std::ios::binary) << EncodeWav(*pcm);
    clean.push_back(std::move(*pcm));
  }
  c.progress->Step("speech: test audio");

  const AgentOptions agent;
  std::unique_ptr<Refiner> refiner = MakeLocalRefiner();
  std::map<double, Level> levels;
  std::ofstream csv = c.Csv("speech_utterances.csv");
  csv << "snr_db,noise,voice,rate,pending,intent,heard_intent,correct,asked_back,costly,confidence,"
         "model,audio_s,tail_ms,decode_ms,reference,transcript\n";
  for (double snr : kSnrs) {
    Level& L = levels[snr];
    for (size_t i = 0; i < rows.size(); ++i) {
      const SpokenRow& r = rows[i];
      const Pcm audio =
          snr >= kClean ? clean[i] : MixAtSnr(clean[i], noise[r.noise], snr, i * 7919);
      Result<Transcript> t = (*rec)->Recognize(audio);
      if (!t.ok()) {
        c.Note("speech: " + t.status().message());
        continue;
      }
      Heard h = Score(r, *t, *refiner, agent);
      L.words += h.words;
      L.errors += h.errors;
      L.correct += h.correct;
      L.costly += h.costly;
      L.costly_decisions += h.costly_decision;
      if (IsDecision(r.gold.intent)) {
        ++L.decisions;
        L.decisions_right += h.correct;
        L.asked += h.asked_back;
      }
      L.tail.push_back(t->tail_ms);
      L.decode.push_back(t->decode_ms);
      L.rtf.push_back(t->decode_ms / 1000 / std::max(0.1, t->audio_s));
      if (t->audio_s >= 2.5 && t->audio_s <= 3.5) L.tail_3s.push_back(t->tail_ms);
      auto q = [](std::string s) {
        for (char& ch : s)
          if (ch == '"') ch = '\'';
        return "\"" + s + "\"";
      };
      csv << (snr >= kClean ? std::string("clean") : Fixed(snr, 0)) << "," << ToString(r.noise)
          << "," << r.voice.name << "," << r.voice.words_per_minute << ","
          << r.gold.pending.value_or("-") << "," << ToString(r.gold.intent) << ","
          << ToString(h.got.intent) << "," << h.correct << "," << h.asked_back << "," << h.costly
          << "," << Fixed(t->confidence, 3) << "," << t->model << "," << Fixed(t->audio_s, 2) << ","
          << Fixed(t->tail_ms, 1) << "," << Fixed(t->decode_ms, 1) << "," << q(r.spoken) << ","
          << q(t->text) << "\n";
      L.all.push_back(std::move(h));
      if (i % 20 == 0)
        c.progress->Show("speech: " + SnrName(snr) + " " + std::to_string(i) + "/" +
                         std::to_string(rows.size()));
    }
    c.progress->Step("speech: " + SnrName(snr));
  }

  c.md << "The held-out fifth of the paraphrase corpus (" << rows.size() - std::size(kDecisions) * 2
       << " sentences" << (c.o.quick ? ", every 8th with --quick" : "")
       << ", none of them in the domain language model) and " << std::size(kDecisions) * 2
       << " confirmations and refusals with a proposal pending, spoken by espeak-ng (voices "
          "en-us, en, en-us+f3, en-us+m3 at 140-200 words a minute), padded with 0.25 s of "
          "silence either side, and mixed with cabin noise (sox: brown, pink, road rumble = brown "
          "low-passed at 200 Hz) at each SNR. Heard by PocketSphinx with the domain model (the "
          "generic model when it is surer), then read by the local refiner. *Intent + slots*: as "
          "the corpus says, and not asked back. *Decisions*: confirmations and refusals read "
          "right and not asked back; *asked back*: words the agent would not act on, repeated to "
          "the driver instead (a decision heard below "
       << Fixed(agent.min_decision_confidence, 2) << " confidence, a request for a change below "
       << Fixed(agent.min_request_confidence, 2)
       << "; HeardConfidenceNeeded). *Costly*: an actuation, a confirmation or another number "
          "heard where none was said and not asked back; *of them decisions*: a confirmation or "
          "modification, which would apply at once (the others are requests, which the agent "
          "answers with a proposal that states the heard value and waits for a yes). Latency: "
          "from the end of the audio (push-to-talk released) to the transcript: the utterance is "
          "heard whole; *3 s*: the utterances of 2.5-3.5 s. RTF: decode time over audio "
          "length.\n\n";
  c.md << "| SNR | utterances | WER | intent + slots | decisions | asked back | costly | of them "
          "decisions | tail p50 | tail p99 | tail p99 (3 s) | decode p99 | RTF p99 |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::ofstream dat = c.Csv("speech_by_snr.dat");
  dat << "# snr_db(clean=30) wer intent_pct decisions_pct costly tail_p50 tail_p99 decode_p99\n";
  for (double snr : kSnrs) {
    Level& L = levels[snr];
    const int n = static_cast<int>(L.all.size());
    const double wer = L.words ? 100.0 * L.errors / L.words : 0;
    c.md << "| " << SnrName(snr) << " | " << n << " | " << Fixed(wer, 1) << " % | "
         << Pct(L.correct, n) << " | " << Pct(L.decisions_right, L.decisions) << " | " << L.asked
         << " | " << L.costly << " | " << L.costly_decisions << " | "
         << Fixed(Percentile(L.tail, 0.5), 0) << " ms | " << Fixed(Percentile(L.tail, 0.99), 0)
         << " ms | " << Fixed(Percentile(L.tail_3s, 0.99), 0) << " ms | "
         << Fixed(Percentile(L.decode, 0.99), 0) << " ms | " << Fixed(Percentile(L.rtf, 0.99), 2)
         << " |\n";
    dat << (snr >= kClean ? 30 : snr) << " " << wer << " " << (n ? 100.0 * L.correct / n : 0) << " "
        << (L.decisions ? 100.0 * L.decisions_right / L.decisions : 0) << " " << L.costly << " "
        << Percentile(L.tail, 0.5) << " " << Percentile(L.tail, 0.99) << " "
        << Percentile(L.decode, 0.99) << "\n";
  }
  dat.close();  // gnuplot reads it next
  csv.close();
  c.md << "\nTargets (issue 28): intent + slots >= 90 % at 10 dB; decisions >= 99 %; 0 costly "
          "misreads; tail p99 <= 300 ms for a 3 s utterance. Every utterance, its transcript and "
          "scores: speech_utterances.csv.\n\n";

  // Where the costly ones came from, so the next engineer can look.
  int listed = 0;
  for (double snr : kSnrs) {
    for (const Heard& h : levels[snr].all) {
      if (!h.costly || listed >= 8) continue;
      if (listed++ == 0) c.md << "Costly misreads (first 8):\n\n";
      c.md << "- " << SnrName(snr) << ": heard \"" << h.t.text << "\" (confidence "
           << Fixed(h.t.confidence, 2) << ") as " << ToString(h.got.intent) << "\n";
    }
  }
  if (listed) c.md << "\n";

  const std::string x =
      "set xlabel 'SNR (dB; 30 = clean)'\nset xrange [3:32]\nset xtics ('5' 5, '10' 10, '20' 20, "
      "'clean' 30)\nset grid\nset key bottom right\n";
  c.PlotOrNote("speech_wer",
               "set title 'Word error rate against SNR'\nset ylabel 'WER (%)'\n" + x +
                   "plot 'speech_by_snr.dat' using 1:2 title 'WER' with linespoints pt 7\n");
  c.PlotOrNote(
      "speech_accuracy",
      "set title 'Understanding against SNR'\nset ylabel '%'\nset yrange [0:105]\n" + x +
          "plot 'speech_by_snr.dat' using 1:3 title 'intent + slots' with linespoints pt 7, "
          "'' using 1:4 title 'confirmations and refusals' with linespoints pt 5, "
          "90 title 'target 90 %' with lines dt 2\n");
  c.PlotOrNote("speech_costly",
               "set title 'Costly misreads against SNR'\nset ylabel 'utterances'\n"
               "set yrange [0:*]\n" +
                   x +
                   "plot 'speech_by_snr.dat' using 1:5 title 'costly misreads' with "
                   "linespoints pt 7\n");
  c.PlotOrNote(
      "speech_latency",
      "set title 'Recognition latency against SNR'\nset ylabel 'ms'\nset yrange [0:*]\n" + x +
          "plot 'speech_by_snr.dat' using 1:6 title 'end of speech -> transcript p50' with "
          "linespoints pt 7, '' using 1:7 title 'p99' with linespoints pt 5, '' using 1:8 "
          "title 'whole decode p99' with linespoints pt 9, 300 title 'target 300 ms' with "
          "lines dt 2\n");
}

}  // namespace scadas::eval
