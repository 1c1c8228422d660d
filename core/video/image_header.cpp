#include "core/video/image_header.hpp"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <vector>

namespace aw {
namespace {

uint32_t Be32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}
uint16_t Be16(const uint8_t* p) {
  return static_cast<uint16_t>((p[0] << 8) | p[1]);
}
uint32_t Le32(const uint8_t* p) {
  return (uint32_t{p[3]} << 24) | (uint32_t{p[2]} << 16) | (uint32_t{p[1]} << 8) | p[0];
}
uint16_t Le16(const uint8_t* p) {
  return static_cast<uint16_t>((p[1] << 8) | p[0]);
}

bool Png(const std::vector<uint8_t>& b, ImageHeader* h, std::string* why) {
  if (b.size() < 29 || std::memcmp(b.data() + 12, "IHDR", 4) != 0) {
    *why = "truncated PNG header";
    return false;
  }
  h->format = "png";
  h->width_px = static_cast<int>(std::min<uint32_t>(Be32(&b[16]), 1u << 30));
  h->height_px = static_cast<int>(std::min<uint32_t>(Be32(&b[20]), 1u << 30));
  h->bit_depth = b[24];
  const int type = b[25];
  h->channels = type == 0 ? 1 : type == 4 ? 2 : type == 6 ? 4 : 3;
  return true;
}

bool Jpeg(const std::vector<uint8_t>& b, ImageHeader* h, std::string* why) {
  size_t i = 2;
  while (i + 9 < b.size()) {
    if (b[i] != 0xFF) {
      ++i;
      continue;
    }
    const uint8_t m = b[i + 1];
    if (m == 0xFF) {
      ++i;
      continue;
    }
    if (m == 0xD8 || m == 0x01 || (m >= 0xD0 && m <= 0xD7)) {
      i += 2;
      continue;
    }
    const uint16_t len = Be16(&b[i + 2]);
    const bool sof = m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC;
    if (sof) {
      h->format = "jpeg";
      h->bit_depth = b[i + 4];
      h->height_px = Be16(&b[i + 5]);
      h->width_px = Be16(&b[i + 7]);
      h->channels = b[i + 9];
      return true;
    }
    if (m == 0xDA || len < 2) break;
    i += 2 + len;
  }
  *why = "no JPEG frame header found";
  return false;
}

bool Bmp(const std::vector<uint8_t>& b, ImageHeader* h, std::string* why) {
  if (b.size() < 30) {
    *why = "truncated BMP header";
    return false;
  }
  h->format = "bmp";
  const int32_t w = static_cast<int32_t>(Le32(&b[18]));
  const int32_t hh = static_cast<int32_t>(Le32(&b[22]));
  h->width_px = w;
  h->height_px = hh < 0 ? -hh : hh;
  const int bpp = Le16(&b[28]);
  h->channels = bpp <= 8 ? 1 : bpp == 32 ? 4 : 3;
  h->bit_depth = 8;
  return true;
}

bool Tiff(const std::vector<uint8_t>& b, ImageHeader* h, std::string* why) {
  const bool le = b[0] == 'I';
  auto u16 = [&](size_t o) { return le ? Le16(&b[o]) : Be16(&b[o]); };
  auto u32 = [&](size_t o) { return le ? Le32(&b[o]) : Be32(&b[o]); };
  const size_t ifd = u32(4);
  if (ifd + 2 > b.size()) {
    *why = "TIFF directory beyond the part of the file read";
    return false;
  }
  const size_t n = u16(ifd);
  h->format = "tiff";
  h->channels = 1;
  for (size_t e = 0; e < n; ++e) {
    const size_t o = ifd + 2 + 12 * e;
    if (o + 12 > b.size()) break;
    const uint16_t tag = u16(o), type = u16(o + 2);
    const uint32_t count = u32(o + 4);
    const uint32_t value = type == 3 ? u16(o + 8) : u32(o + 8);
    if (tag == 256) h->width_px = static_cast<int>(std::min<uint32_t>(value, 1u << 30));
    if (tag == 257) h->height_px = static_cast<int>(std::min<uint32_t>(value, 1u << 30));
    if (tag == 258) {
      if (count == 1)
        h->bit_depth = static_cast<int>(value);
      else if (count <= 2 && type == 3)
        h->bit_depth = u16(o + 8);
      else if (value + 2 <= b.size())
        h->bit_depth = u16(value);
    }
    if (tag == 277) h->channels = static_cast<int>(value);
  }
  if (h->width_px <= 0 || h->height_px <= 0) {
    *why = "TIFF without image size";
    return false;
  }
  return true;
}

}  // namespace

bool ReadImageHeader(const std::string& path, ImageHeader* out, std::string* why) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *why = "cannot read";
    return false;
  }
  std::vector<uint8_t> b(1 << 18);
  in.read(reinterpret_cast<char*>(b.data()), static_cast<std::streamsize>(b.size()));
  b.resize(static_cast<size_t>(in.gcount()));
  if (b.empty()) {
    *why = "empty file";
    return false;
  }
  *out = ImageHeader{};
  static const uint8_t kPng[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  if (b.size() >= 8 && std::memcmp(b.data(), kPng, 8) == 0) return Png(b, out, why);
  if (b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF) return Jpeg(b, out, why);
  if (b.size() >= 2 && b[0] == 'B' && b[1] == 'M') return Bmp(b, out, why);
  if (b.size() >= 8 && ((b[0] == 'I' && b[1] == 'I' && b[2] == 42 && b[3] == 0) ||
                        (b[0] == 'M' && b[1] == 'M' && b[2] == 0 && b[3] == 42)))
    return Tiff(b, out, why);
  *why = "not a PNG, JPEG, BMP or TIFF image";
  return false;
}

}  // namespace aw
