#include "scadas/speech/pocketsphinx_recognizer.hpp"

#include <pocketsphinx.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <vector>

#include "scadas/core/utterance.hpp"

namespace scadas {
namespace {

using SteadyClock = std::chrono::steady_clock;

double MsSince(SteadyClock::time_point t0) {
  return std::chrono::duration<double, std::milli>(SteadyClock::now() - t0).count();
}

std::string Env(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : fallback;
}

// One PocketSphinx decoder over one language model and dictionary.
class Decoder {
 public:
  static Result<std::unique_ptr<Decoder>> Open(const std::string& hmm, const std::string& lm,
                                               const std::string& dict) {
    for (const std::string& p : {hmm, lm, dict}) {
      if (!std::filesystem::exists(p))
        return Status::NotFound("speech model file " + p +
                                " is missing (install pocketsphinx-en-us, "
                                "or rebuild scadas for the domain model)");
    }
    cmd_ln_t* config = cmd_ln_init(nullptr, ps_args(), TRUE, "-hmm", hmm.c_str(), "-lm", lm.c_str(),
                                   "-dict", dict.c_str(), "-cmn", "batch", "-fwdflat", "no",
                                   "-logfn", "/dev/null", nullptr);
    if (config == nullptr) return Status::Internal("pocketsphinx refused its configuration");
    ps_decoder_t* ps = ps_init(config);
    cmd_ln_free_r(config);
    if (ps == nullptr) return Status::Internal("pocketsphinx could not load " + lm);
    return std::unique_ptr<Decoder>(new Decoder(ps));
  }
  ~Decoder() { ps_free(ps_); }
  Decoder(const Decoder&) = delete;
  Decoder& operator=(const Decoder&) = delete;

  // The whole utterance at once (push-to-talk: the driver has let go), with
  // the cepstral mean taken over it (-cmn batch): what is heard depends on
  // this audio only, not on what was heard before, and a first utterance is
  // heard as well as any.
  Result<Transcript> Decode(const Pcm& audio) {
    Transcript t;
    t.audio_s = audio.seconds();
    const auto t0 = SteadyClock::now();
    const std::vector<int16_t> samples = WithNoiseFloor(audio.samples);
    if (ps_start_utt(ps_) < 0) return Status::Internal("pocketsphinx could not start an utterance");
    if (ps_process_raw(ps_, samples.data(), samples.size(), FALSE, TRUE) < 0)
      return Status::Internal("pocketsphinx failed on the audio");
    ps_end_utt(ps_);
    int32 score = 0;
    const char* hyp = ps_get_hyp(ps_, &score);
    t.text = hyp ? hyp : "";
    t.confidence = t.text.empty() ? 0 : WordConfidence();
    t.decode_ms = MsSince(t0);
    t.tail_ms = t.decode_ms;  // all of it after the end of speech
    return t;
  }

 private:
  explicit Decoder(ps_decoder_t* ps) : ps_(ps) {}

  // A microphone's noise floor: Gaussian noise of 100 LSB (-50 dBFS) added to
  // every sample. Digital silence (a synthesised voice, a muted line) starves
  // the acoustic model's features: clean audio was heard worse than audio at
  // 20 dB SNR before it (docs/speech.md, "Tuning"). Seeded by the audio's
  // length, so the same recording is always heard the same.
  // A quiet recording (a far microphone, a low input gain) is first brought
  // up to a speaking level, at most 16x, so the floor stays below it.
  static std::vector<int16_t> WithNoiseFloor(const std::vector<int16_t>& in) {
    std::vector<int> level(in.size());
    for (size_t i = 0; i < in.size(); ++i) level[i] = std::abs(static_cast<int>(in[i]));
    double gain = 1;
    if (!level.empty()) {
      auto loud = level.begin() + static_cast<long>(level.size() * 999 / 1000);
      std::nth_element(level.begin(), loud, level.end());
      if (*loud > 0 && *loud < kSpeakingPeak) gain = std::min(16.0, kSpeakingPeak / *loud);
    }
    std::mt19937 rng(static_cast<uint32_t>(in.size()));
    std::normal_distribution<double> floor(0, 100);
    std::vector<int16_t> out(in.size());
    for (size_t i = 0; i < in.size(); ++i) {
      const long v = std::lround(in[i] * gain + floor(rng));
      out[i] = static_cast<int16_t>(std::clamp(v, -32768L, 32767L));
    }
    return out;
  }
  // The 99.9th percentile of |sample| a recording is brought up to (-12 dBFS).
  static constexpr double kSpeakingPeak = 8000;

  // The lowest posterior of a word in the best path (silences, noises and
  // the fillers the refiner drops aside): the sentence is as sure as its
  // least sure word that counts.
  double WordConfidence() {
    logmath_t* lmath = ps_get_logmath(ps_);
    double lowest = 1;
    bool any = false;
    for (ps_seg_t* s = ps_seg_iter(ps_); s != nullptr; s = ps_seg_next(s)) {
      const std::string w = ps_seg_word(s);
      if (w.empty() || w.front() == '<' || w.front() == '[' || IsFillerWord(w)) continue;
      int32 ascr = 0, lscr = 0, lback = 0;
      const double p = logmath_exp(lmath, ps_seg_prob(s, &ascr, &lscr, &lback));
      lowest = std::min(lowest, std::clamp(p, 0.0, 1.0));
      any = true;
    }
    return any ? lowest : 0;
  }

  ps_decoder_t* ps_;
};

class PocketSphinxRecognizer : public SpeechRecognizer {
 public:
  PocketSphinxRecognizer(PocketSphinxOptions o, std::unique_ptr<Decoder> domain)
      : o_(std::move(o)), domain_(std::move(domain)) {}

  Result<Transcript> Recognize(const Pcm& audio) override {
    if (audio.sample_rate != kSpeechRate) {
      return Status::InvalidArgument("audio at " + std::to_string(audio.sample_rate) +
                                     " Hz given to the recogniser (expected " +
                                     std::to_string(kSpeechRate) + ")");
    }
    Result<Transcript> t = domain_->Decode(audio);
    if (!t.ok()) return t;
    t->model = "domain";
    if (t->confidence >= o_.fallback_below) return t;
    if (!generic_) {
      Result<std::unique_ptr<Decoder>> g =
          Decoder::Open(o_.acoustic_model, o_.generic_lm, o_.generic_dict);
      if (!g.ok()) return t;  // no generic model here: the domain's words, unsure as they are
      generic_ = std::move(*g);
    }
    Result<Transcript> g = generic_->Decode(audio);
    // The generic model's words only when it is sure of them: unsure, they
    // are mostly noise heard as English, and the domain's are likelier right.
    if (!g.ok() || g->confidence <= t->confidence || g->confidence < o_.generic_at_least) return t;
    // The driver waited for both decodes.
    g->decode_ms += t->decode_ms;
    g->tail_ms += t->decode_ms;
    g->model = "generic";
    return g;
  }

 private:
  PocketSphinxOptions o_;
  std::unique_ptr<Decoder> domain_;
  std::unique_ptr<Decoder> generic_;
};

}  // namespace

Result<std::unique_ptr<SpeechRecognizer>> MakePocketSphinxRecognizer(
    const PocketSphinxOptions& options) {
  PocketSphinxOptions o = options;
  const std::string models = SCADAS_POCKETSPHINX_MODELDIR "/en-us";
  const std::string built = Env("SCADAS_SPEECH_DIR", SCADAS_SPEECH_BUILT_DIR);
  if (o.acoustic_model.empty()) o.acoustic_model = Env("SCADAS_SPEECH_HMM", models + "/en-us");
  if (o.domain_lm.empty()) o.domain_lm = built + "/domain.lm";
  if (o.domain_dict.empty()) o.domain_dict = built + "/domain.dic";
  if (o.generic_lm.empty()) o.generic_lm = models + "/en-us.lm.bin";
  if (o.generic_dict.empty()) o.generic_dict = models + "/cmudict-en-us.dict";
  Result<std::unique_ptr<Decoder>> domain =
      Decoder::Open(o.acoustic_model, o.domain_lm, o.domain_dict);
  if (!domain.ok()) return domain.status();
  return std::unique_ptr<SpeechRecognizer>(
      new PocketSphinxRecognizer(std::move(o), std::move(*domain)));
}

}  // namespace scadas
