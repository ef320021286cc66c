// Fuzz target: the WAV reader (audio.hpp) on arbitrary bytes, as `scadas
// listen` and replay "audio" lines read a driver's file. It never throws; a
// refusal names the file; what it accepts has samples at an audio rate, and
// resampling it to the recogniser's rate keeps its length.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "scadas/core/audio.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace scadas;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  Result<Pcm> pcm = ParseWav(bytes, "fuzz.wav");
  if (!pcm.ok()) {
    if (pcm.status().message().rfind("fuzz.wav: ", 0) != 0) std::abort();
    return 0;
  }
  if (pcm->samples.empty() || pcm->sample_rate < 4000 || pcm->sample_rate > 192000) std::abort();
  const Pcm at16k = Resample(*pcm, kSpeechRate);
  if (std::abs(at16k.seconds() - pcm->seconds()) > 0.01) std::abort();
  return 0;
}
