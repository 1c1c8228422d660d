// Reads the size of an image from its file header (PNG, JPEG, BMP, TIFF) without decoding it.
#pragma once

#include <string>

namespace aw {

struct ImageHeader {
  std::string format;  // "png", "jpeg", "bmp", "tiff"
  int width_px = 0;
  int height_px = 0;
  int bit_depth = 8;  // bits per sample
  int channels = 0;   // 1 gray, 3 colour, 4 with alpha (0 when the header does not say)
};

// False with `why` set ("not a PNG file", "truncated header", ...) when the header is unreadable.
bool ReadImageHeader(const std::string& path, ImageHeader* out, std::string* why);

}  // namespace aw
