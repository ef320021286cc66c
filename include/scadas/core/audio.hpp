// Audio as the speech path carries it: 16-bit PCM, mono, one sample rate.
//
// The recogniser listens at 16 kHz (kSpeechRate); a WAV at another rate is
// resampled on reading, stereo or 8/24/32-bit or float files are refused with
// a message naming the file and the format expected.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "scadas/core/status.hpp"

namespace scadas {

constexpr int kSpeechRate = 16000;  // Hz: what the recogniser's acoustic model was trained on

struct Pcm {
  int sample_rate = kSpeechRate;
  std::vector<int16_t> samples;
  double seconds() const {
    return sample_rate > 0 ? static_cast<double>(samples.size()) / sample_rate : 0;
  }
};

// The format every audio error names.
// What ParseWav reads: uncompressed PCM, mixed to mono (and ReadWav resamples).
inline constexpr const char* kExpectedWav =
    "a PCM WAV: 8-, 16-, 24- or 32-bit integer or 32/64-bit float samples, any rate, any "
    "channels (mixed to mono, resampled to 16 kHz)";

// Parses a RIFF/WAVE file's bytes; `name` is the file named in errors
// ("NAME: not a WAV file (expected ...)").
Result<Pcm> ParseWav(std::string_view bytes, const std::string& name);
// Reads `path` and parses it, resampled to `rate`.
Result<Pcm> ReadWav(const std::string& path, int rate = kSpeechRate);
// A canonical 44-byte-header WAV of `pcm`.
std::string EncodeWav(const Pcm& pcm);
// Raw 16-bit little-endian mono samples at kSpeechRate (push-to-talk's
// WebSocket stream); a trailing odd byte is dropped.
Pcm PcmFromLe16(std::string_view bytes);
// Band-limited (windowed sinc) resampling; the same audio when already at `rate`.
Pcm Resample(const Pcm& pcm, int rate);

}  // namespace scadas
