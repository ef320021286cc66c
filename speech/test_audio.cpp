#include "scadas/speech/test_audio.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

namespace scadas {

std::string_view ToString(CabinNoise n) {
  switch (n) {
    case CabinNoise::kBrown:
      return "brown";
    case CabinNoise::kPink:
      return "pink";
    case CabinNoise::kRoad:
      return "road";
  }
  return "?";
}

Result<Pcm> CabinNoiseSample(CabinNoise n, double seconds, const std::string& dir) {
  const std::string path =
      (std::filesystem::path(dir) / ("noise_" + std::string(ToString(n)) + ".wav")).string();
  if (!std::filesystem::exists(path)) {
    std::string effect = n == CabinNoise::kPink ? "pinknoise" : "brownnoise";
    if (n == CabinNoise::kRoad) effect += " lowpass 200";
    // Seeded (-R): the same noise on every machine and every run.
    const std::string cmd = "sox -R -n -r " + std::to_string(kSpeechRate) + " -b 16 -c 1 '" + path +
                            "' synth " + std::to_string(seconds) + " " + effect +
                            " >/dev/null 2>&1";
    if (std::system(cmd.c_str()) != 0 || !std::filesystem::exists(path))
      return Status::Unavailable("sox could not make " + path + " (is sox installed?)");
  }
  return ReadWav(path);
}

Result<Pcm> SpeakAt16k(SpeechSynthesizer& tts, const std::string& text, const Voice& voice,
                       double pad_s) {
  Result<Pcm> said = tts.Synthesize(text, voice);
  if (!said.ok()) return said;
  Pcm pcm = Resample(*said, kSpeechRate);
  const size_t pad = static_cast<size_t>(pad_s * kSpeechRate);
  pcm.samples.insert(pcm.samples.begin(), pad, 0);
  pcm.samples.insert(pcm.samples.end(), pad, 0);
  return pcm;
}

Pcm MixAtSnr(const Pcm& speech, const Pcm& noise, double snr_db, size_t offset) {
  if (noise.samples.empty()) return speech;
  auto power = [](const std::vector<int16_t>& v) {
    double s = 0;
    for (int16_t x : v) s += static_cast<double>(x) * x;
    return v.empty() ? 0 : s / v.size();
  };
  // The speech's power over its voiced samples: padding and pauses would
  // otherwise make a sentence look quieter than it sounds.
  std::vector<int16_t> voiced;
  for (int16_t x : speech.samples)
    if (std::abs(static_cast<int>(x)) > 300) voiced.push_back(x);
  const double ps = power(voiced.empty() ? speech.samples : voiced);
  const double pn = power(noise.samples);
  const double gain = pn > 0 ? std::sqrt(ps / (pn * std::pow(10.0, snr_db / 10))) : 0;
  Pcm out = speech;
  for (size_t i = 0; i < out.samples.size(); ++i) {
    const double n = noise.samples[(offset + i) % noise.samples.size()];
    const double v = out.samples[i] + gain * n;
    out.samples[i] = static_cast<int16_t>(std::clamp(std::lround(v), -32768L, 32767L));
  }
  return out;
}

}  // namespace scadas
