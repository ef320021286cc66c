// Test audio: a sentence spoken by espeak-ng, padded like a push-to-talk
// recording, with car-cabin noise mixed in at a chosen signal-to-noise ratio.
// `scadas eval --section speech` and speech_test hear exactly this.
#pragma once

#include <string>
#include <string_view>

#include "scadas/core/audio.hpp"
#include "scadas/core/status.hpp"
#include "scadas/speech/speech_synthesizer.hpp"

namespace scadas {

// Cabin noises, made by sox: brown and pink noise, and road rumble (brown
// noise low-passed at 200 Hz: tyres and engine, most of a cabin's energy).
enum class CabinNoise { kBrown, kPink, kRoad };
std::string_view ToString(CabinNoise n);

// `seconds` of the noise at kSpeechRate, written once as DIR/noise_<name>.wav
// and read from there afterwards. kUnavailable when sox is missing or fails.
Result<Pcm> CabinNoiseSample(CabinNoise n, double seconds, const std::string& dir);

// `text` said by `voice`, at kSpeechRate, with `pad_s` of silence before and
// after (the press and release of push-to-talk).
Result<Pcm> SpeakAt16k(SpeechSynthesizer& tts, const std::string& text, const Voice& voice,
                       double pad_s = 0.25);

// `speech` with `noise` (from sample `offset` on, wrapping) scaled so that the
// speech's power over the noise's is `snr_db`; clipped to 16 bits.
Pcm MixAtSnr(const Pcm& speech, const Pcm& noise, double snr_db, size_t offset);

}  // namespace scadas
