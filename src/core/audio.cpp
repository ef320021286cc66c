#include "scadas/core/audio.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "scadas/core/file_bytes.hpp"

namespace scadas {
namespace {

uint32_t U32(std::string_view b, size_t at) {
  return static_cast<uint32_t>(static_cast<unsigned char>(b[at])) |
         static_cast<uint32_t>(static_cast<unsigned char>(b[at + 1])) << 8 |
         static_cast<uint32_t>(static_cast<unsigned char>(b[at + 2])) << 16 |
         static_cast<uint32_t>(static_cast<unsigned char>(b[at + 3])) << 24;
}
uint16_t U16(std::string_view b, size_t at) {
  return static_cast<uint16_t>(static_cast<unsigned char>(b[at]) |
                               static_cast<unsigned char>(b[at + 1]) << 8);
}
// One sample at `at`, as a fraction of full scale (-1..1).
double SampleAt(std::string_view b, size_t at, int bits, bool floating) {
  if (floating && bits == 32) {
    const uint32_t u = U32(b, at);
    float f;
    std::memcpy(&f, &u, sizeof f);
    return std::isfinite(f) ? std::clamp(static_cast<double>(f), -1.0, 1.0) : 0;
  }
  if (floating) {
    const uint64_t u = static_cast<uint64_t>(U32(b, at)) | static_cast<uint64_t>(U32(b, at + 4))
                                                               << 32;
    double d;
    std::memcpy(&d, &u, sizeof d);
    return std::isfinite(d) ? std::clamp(d, -1.0, 1.0) : 0;
  }
  switch (bits) {
    case 8:  // unsigned, centred on 128
      return (static_cast<unsigned char>(b[at]) - 128) / 128.0;
    case 16:
      return static_cast<int16_t>(U16(b, at)) / 32768.0;
    case 24: {
      int32_t v =
          static_cast<int32_t>(static_cast<uint32_t>(U16(b, at)) |
                               static_cast<uint32_t>(static_cast<unsigned char>(b[at + 2])) << 16);
      if (v & 0x800000) v -= 0x1000000;
      return v / 8388608.0;
    }
    default:
      return static_cast<int32_t>(U32(b, at)) / 2147483648.0;
  }
}
void Put32(std::string* s, uint32_t v) {
  for (int i = 0; i < 4; ++i) s->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void Put16(std::string* s, uint16_t v) {
  s->push_back(static_cast<char>(v & 0xff));
  s->push_back(static_cast<char>(v >> 8));
}

}  // namespace

Result<Pcm> ParseWav(std::string_view b, const std::string& name) {
  auto bad = [&](const std::string& why) {
    return Status::InvalidArgument(name + ": " + why + " (expected " + kExpectedWav + ")");
  };
  if (b.size() < 12 || b.substr(0, 4) != "RIFF" || b.substr(8, 4) != "WAVE")
    return bad("not a WAV file");
  bool have_fmt = false;
  uint16_t format = 0, channels = 0, bits = 0;
  uint32_t rate = 0;
  size_t at = 12;
  while (at + 8 <= b.size()) {
    std::string_view id = b.substr(at, 4);
    size_t len = U32(b, at + 4);
    size_t body = at + 8;
    // A streamed WAV (a browser's, sox to a pipe) may say 0 or too much for
    // its last chunk: the data then runs to the end of the file.
    if (len > b.size() - body) len = b.size() - body;
    if (id == "fmt ") {
      if (len < 16) return bad("its format chunk is too short");
      format = U16(b, body);
      channels = U16(b, body + 2);
      rate = U32(b, body + 4);
      bits = U16(b, body + 14);
      // WAVE_FORMAT_EXTENSIBLE names the real format in its sub-format GUID.
      if (format == 0xFFFE && len >= 26) format = U16(b, body + 24);
      if (format != 1 && format != 3)
        return bad("it is compressed (format " + std::to_string(format) + ")");
      have_fmt = true;
    } else if (id == "data") {
      if (!have_fmt) return bad("its data comes before its format");
      const bool integer = format == 1 && (bits == 8 || bits == 16 || bits == 24 || bits == 32);
      const bool floating = format == 3 && (bits == 32 || bits == 64);
      if (!integer && !floating) {
        return bad("it has " + std::to_string(bits) + "-bit " +
                   (format == 3 ? "floating-point " : "") + "samples");
      }
      if (channels < 1 || channels > 8)
        return bad("it has " + std::to_string(channels) + " channels");
      if (rate < 4000 || rate > 192000)
        return bad("its rate " + std::to_string(rate) + " Hz is not audio");
      const size_t width = bits / 8, frame = width * channels;
      Pcm pcm;
      pcm.sample_rate = static_cast<int>(rate);
      pcm.samples.resize(len / frame);
      // Every channel mixed into one (a phone's or a recorder's stereo).
      for (size_t i = 0; i < pcm.samples.size(); ++i) {
        double sum = 0;
        for (size_t c = 0; c < channels; ++c) {
          sum += SampleAt(b, body + i * frame + c * width, bits, floating);
        }
        const double v = sum / channels * 32768.0;
        pcm.samples[i] = static_cast<int16_t>(std::clamp(std::lround(v), -32768L, 32767L));
      }
      if (pcm.samples.empty()) return bad("it has no samples");
      return pcm;
    }
    at = body + len + (len & 1);  // chunks are padded to an even length
  }
  return bad(have_fmt ? "it has no data chunk" : "it has no format chunk");
}

Result<Pcm> ReadWav(const std::string& path, int rate) {
  Result<std::string> bytes = ReadFileBytes(path);
  if (!bytes.ok()) return bytes.status();
  Result<Pcm> pcm = ParseWav(*bytes, path);
  if (!pcm.ok()) return pcm;
  return Resample(*pcm, rate);
}

Pcm PcmFromLe16(std::string_view bytes) {
  Pcm pcm;
  pcm.samples.resize(bytes.size() / 2);
  for (size_t i = 0; i < pcm.samples.size(); ++i) {
    pcm.samples[i] = static_cast<int16_t>(U16(bytes, 2 * i));
  }
  return pcm;
}

std::string EncodeWav(const Pcm& pcm) {
  std::string s = "RIFF";
  const uint32_t data = static_cast<uint32_t>(pcm.samples.size() * 2);
  Put32(&s, 36 + data);
  s += "WAVEfmt ";
  Put32(&s, 16);
  Put16(&s, 1);  // PCM
  Put16(&s, 1);  // mono
  Put32(&s, static_cast<uint32_t>(pcm.sample_rate));
  Put32(&s, static_cast<uint32_t>(pcm.sample_rate * 2));
  Put16(&s, 2);
  Put16(&s, 16);
  s += "data";
  Put32(&s, data);
  for (int16_t v : pcm.samples) Put16(&s, static_cast<uint16_t>(v));
  return s;
}

Pcm Resample(const Pcm& in, int rate) {
  if (in.sample_rate == rate || in.samples.empty()) return in;
  Pcm out;
  out.sample_rate = rate;
  const double ratio = static_cast<double>(rate) / in.sample_rate;
  const size_t n = static_cast<size_t>(std::floor(in.samples.size() * ratio));
  out.samples.resize(n);
  // Low-pass at the lower of the two Nyquist rates, a Hann-windowed sinc of
  // 16 zero crossings each side: no aliasing from 44.1/48 kHz down to 16 kHz.
  const double cutoff = std::min(1.0, ratio);
  const int half = static_cast<int>(std::ceil(16 / cutoff));
  const double kPi = 3.14159265358979323846;
  for (size_t i = 0; i < n; ++i) {
    const double centre = i / ratio;
    const long first = static_cast<long>(std::floor(centre)) - half + 1;
    double acc = 0, norm = 0;
    for (long j = first; j < first + 2 * half; ++j) {
      if (j < 0 || j >= static_cast<long>(in.samples.size())) continue;
      const double x = (j - centre) * cutoff;
      const double sinc = x == 0 ? 1 : std::sin(kPi * x) / (kPi * x);
      const double w = 0.5 + 0.5 * std::cos(kPi * (j - centre) / half);
      acc += in.samples[j] * sinc * w;
      norm += sinc * w;
    }
    const double v = norm != 0 ? acc / norm : 0;
    out.samples[i] = static_cast<int16_t>(std::clamp(std::lround(v), -32768L, 32767L));
  }
  return out;
}

}  // namespace scadas
