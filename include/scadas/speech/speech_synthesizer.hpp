// Speech out on board: a reply's sentences as audio, from espeak-ng
// (libespeak-ng), for a page whose browser has no voice of its own (headless
// Chromium has none; a car's tablet may have none offline).
#pragma once

#include <memory>
#include <string>

#include "scadas/core/audio.hpp"
#include "scadas/core/status.hpp"

namespace scadas {

struct Voice {
  std::string name = "en-us";  // an espeak-ng voice, "+variant" allowed ("en-us+f3")
  int words_per_minute = 170;
  int pitch = 50;  // 0..100
};

class SpeechSynthesizer {
 public:
  virtual ~SpeechSynthesizer() = default;
  // Mono 16-bit PCM at the synthesiser's own rate (espeak-ng: 22050 Hz).
  // Thread-safe (espeak-ng is one engine per process; calls take turns).
  virtual Result<Pcm> Synthesize(const std::string& text, const Voice& voice) = 0;
};

// kUnavailable when espeak-ng cannot start (no espeak-ng-data).
Result<std::unique_ptr<SpeechSynthesizer>> MakeEspeakSynthesizer();

}  // namespace scadas
