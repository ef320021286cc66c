#include <espeak-ng/speak_lib.h>

#include <mutex>

#include "scadas/speech/speech_synthesizer.hpp"

namespace scadas {
namespace {

// espeak-ng keeps one engine in global state: one lock for every caller.
std::mutex& EngineMutex() {
  static std::mutex m;
  return m;
}

int Collect(short* wav, int n, espeak_EVENT* events) {
  if (wav != nullptr && n > 0 && events != nullptr && events->user_data != nullptr) {
    auto* out = static_cast<std::vector<int16_t>*>(events->user_data);
    out->insert(out->end(), wav, wav + n);
  }
  return 0;  // go on
}

class EspeakSynthesizer : public SpeechSynthesizer {
 public:
  explicit EspeakSynthesizer(int rate) : rate_(rate) {}

  Result<Pcm> Synthesize(const std::string& text, const Voice& voice) override {
    std::lock_guard<std::mutex> lock(EngineMutex());
    if (espeak_SetVoiceByName(voice.name.c_str()) != EE_OK)
      return Status::InvalidArgument("espeak-ng has no voice '" + voice.name + "'");
    espeak_SetParameter(espeakRATE, voice.words_per_minute, 0);
    espeak_SetParameter(espeakPITCH, voice.pitch, 0);
    Pcm pcm;
    pcm.sample_rate = rate_;
    espeak_ERROR e = espeak_Synth(text.c_str(), text.size() + 1, 0, POS_CHARACTER, 0,
                                  espeakCHARS_UTF8, nullptr, &pcm.samples);
    if (e != EE_OK) return Status::Internal("espeak-ng could not synthesise the text");
    espeak_Synchronize();
    return pcm;
  }

 private:
  int rate_;
};

}  // namespace

Result<std::unique_ptr<SpeechSynthesizer>> MakeEspeakSynthesizer() {
  std::lock_guard<std::mutex> lock(EngineMutex());
  static int rate = [] {
    int r = espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, nullptr, espeakINITIALIZE_DONT_EXIT);
    if (r > 0) espeak_SetSynthCallback(Collect);
    return r;
  }();
  if (rate <= 0)
    return Status::Unavailable("espeak-ng could not start (is espeak-ng-data installed?)");
  return std::unique_ptr<SpeechSynthesizer>(new EspeakSynthesizer(rate));
}

}  // namespace scadas
