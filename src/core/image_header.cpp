#include "scadas/core/image_header.hpp"

#include <cstdint>

namespace scadas {
namespace {

unsigned Byte(const std::string& b, size_t i) { return static_cast<unsigned char>(b[i]); }
unsigned Be16(const std::string& b, size_t i) { return Byte(b, i) << 8 | Byte(b, i + 1); }
uint32_t Be32(const std::string& b, size_t i) { return Be16(b, i) << 16 | Be16(b, i + 2); }
int32_t Le32(const std::string& b, size_t i) {
  return static_cast<int32_t>(Byte(b, i) | Byte(b, i + 1) << 8 | Byte(b, i + 2) << 16 |
                              Byte(b, i + 3) << 24);
}

bool IsSof(unsigned m) { return m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC; }

void SniffJpeg(const std::string& b, ImageHeader* h) {
  size_t pos = 2;
  while (pos + 4 <= b.size()) {
    if (Byte(b, pos) != 0xFF) return;  // lost sync: let the decoder judge
    unsigned m = Byte(b, pos + 1);
    if (m == 0xFF) {  // fill byte
      ++pos;
      continue;
    }
    if (m == 0xD8 || m == 0x01 || (m >= 0xD0 && m <= 0xD7)) {
      pos += 2;
      continue;
    }
    unsigned len = Be16(b, pos + 2);
    if (IsSof(m)) {
      if (pos + 9 <= b.size()) {
        h->height = static_cast<int>(Be16(b, pos + 5));
        h->width = static_cast<int>(Be16(b, pos + 7));
      }
      return;
    }
    if (m == 0xDA || len < 2) return;  // scan data before any frame header
    pos += 2 + len;
  }
}

bool HasJpegEnd(const std::string& b) {
  // Some writers pad after EOI; look at the last few bytes.
  size_t from = b.size() > 64 ? b.size() - 64 : 2;
  for (size_t i = b.size() - 1; i > from; --i) {
    if (Byte(b, i - 1) == 0xFF && Byte(b, i) == 0xD9) return true;
  }
  return false;
}

}  // namespace

ImageHeader SniffImageHeader(const std::string& b) {
  ImageHeader h;
  if (b.size() >= 3 && Byte(b, 0) == 0xFF && Byte(b, 1) == 0xD8 && Byte(b, 2) == 0xFF) {
    h.format = ImageFormat::kJpeg;
    SniffJpeg(b, &h);
    h.truncated = !HasJpegEnd(b);
  } else if (b.size() >= 8 && b.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0) {
    h.format = ImageFormat::kPng;
    if (b.size() >= 24) {
      uint32_t w = Be32(b, 16), ht = Be32(b, 20);
      if (w < (1u << 30) && ht < (1u << 30)) {
        h.width = static_cast<int>(w);
        h.height = static_cast<int>(ht);
      }
    }
  } else if (b.size() >= 2 && b[0] == 'B' && b[1] == 'M') {
    h.format = ImageFormat::kBmp;
    if (b.size() >= 26) {
      int32_t w = Le32(b, 18), ht = Le32(b, 22);
      if (w > 0 && w < (1 << 30) && ht > -(1 << 30) && ht < (1 << 30) && ht != 0) {
        h.width = w;
        h.height = ht < 0 ? -ht : ht;
      }
    }
  }
  return h;
}

Status CheckImagePixels(const ImageHeader& h) {
  if (h.width > 0 && h.height > 0 && static_cast<double>(h.width) * h.height > kMaxImagePixels) {
    return Status::InvalidArgument("image is " + std::to_string(h.width) + "x" +
                                   std::to_string(h.height) +
                                   " pixels; at most 200 Mpx are accepted");
  }
  return Status::Ok();
}

}  // namespace scadas
