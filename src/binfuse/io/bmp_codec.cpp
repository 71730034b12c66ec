// BMP (Windows bitmap), read and written here: a 14-byte file header, a DIB header (12-byte core,
// or 40 bytes and longer), an optional palette, then rows of pixels padded to 4 bytes, bottom-up
// unless the height is negative. The layout follows Microsoft's BITMAPINFOHEADER documentation.
#include <cstring>

#include "binfuse/core/error.h"
#include "binfuse/io/image_codec.h"

namespace binfuse::io {
namespace {

uint32_t get(const std::string& b, size_t at, int bytes) {
  uint32_t v = 0;
  for (int k = bytes - 1; k >= 0; --k) v = v << 8 | static_cast<unsigned char>(b[at + static_cast<size_t>(k)]);
  return v;
}

void put(std::vector<uint8_t>& out, uint32_t v, int bytes) {
  for (int k = 0; k < bytes; ++k) out.push_back(static_cast<uint8_t>(v >> (8 * k)));
}

// A bit-field mask's shift and width: value = ((pixel & mask) >> shift) moved to the top of 8 bits
// (5 bits 11111 -> 248, as OpenCV reads 16-bit BMPs).
struct Field {
  uint32_t mask = 0;
  int shift = 0, bits = 0;
  explicit Field(uint32_t m) : mask(m) {
    if (m == 0) return;
    while (((m >> shift) & 1u) == 0) ++shift;
    while (shift + bits < 32 && ((m >> (shift + bits)) & 1u) != 0) ++bits;
  }
  uint8_t operator()(uint32_t pixel) const {
    if (bits == 0) return 0;
    const uint32_t v = (pixel & mask) >> shift;
    return static_cast<uint8_t>(bits >= 8 ? v >> (bits - 8) : v << (8 - bits));
  }
};

}  // namespace

DecodedImage decode_bmp(const std::string& b) {
  if (b.size() < 26 || b[0] != 'B' || b[1] != 'M') return {{}, "it is not a BMP file"};
  const uint32_t offset = get(b, 10, 4), header = get(b, 14, 4);
  if (header < 12 || header > b.size() - 14) return {{}, "its DIB header does not fit the file"};
  const bool core = header == 12;
  if (!core && header < 40) return {{}, "its DIB header of " + std::to_string(header) + " bytes is not one this reader knows"};
  const auto as_signed = [](uint32_t v) { return static_cast<int64_t>(static_cast<int32_t>(v)); };
  const int64_t width = core ? static_cast<int64_t>(get(b, 18, 2)) : as_signed(get(b, 18, 4));
  const int64_t signed_height = core ? static_cast<int64_t>(get(b, 20, 2)) : as_signed(get(b, 22, 4));
  const uint32_t bits = core ? get(b, 24, 2) : get(b, 28, 2);
  const uint32_t compression = core ? 0 : get(b, 30, 4);
  const bool top_down = signed_height < 0;
  const int64_t height = top_down ? -signed_height : signed_height;
  if (width <= 0 || height <= 0 || width > (1 << 20) || height > (1 << 20))
    return {{}, "its image size " + std::to_string(width) + "x" + std::to_string(signed_height) + " is invalid"};
  if (compression == 1 || compression == 2)
    return {{}, "it is run-length compressed (RLE" + std::string(compression == 1 ? "8" : "4") +
                    "), which binfuse does not read"};
  if (compression != 0 && compression != 3 && compression != 6)
    return {{}, "its compression " + std::to_string(compression) + " (JPEG or PNG inside a BMP) is not read"};
  if (bits != 1 && bits != 4 && bits != 8 && bits != 16 && bits != 24 && bits != 32)
    return {{}, "it has " + std::to_string(bits) + " bits per pixel"};
  const uint64_t stride = (static_cast<uint64_t>(width) * bits + 31) / 32 * 4;
  if (offset > b.size() || stride * static_cast<uint64_t>(height) > b.size() - offset)
    return {{}, "its pixels run past the end of the file"};

  // Palette (bits <= 8): 4 bytes per entry (3 in a core header), blue first.
  std::vector<cv::Vec3b> palette;
  bool grey = true;
  if (bits <= 8) {
    const size_t entry = core ? 3 : 4, at = 14 + header;
    const uint32_t used = core ? 0 : get(b, 46, 4);
    const uint32_t entries = used == 0 || used > (1u << bits) ? 1u << bits : used;
    if (at + entries * entry > offset) return {{}, "its palette of " + std::to_string(entries) + " colours overlaps the pixels"};
    for (uint32_t k = 0; k < entries; ++k) {
      const size_t e = at + k * entry;
      palette.emplace_back(static_cast<uint8_t>(b[e]), static_cast<uint8_t>(b[e + 1]), static_cast<uint8_t>(b[e + 2]));
      grey = grey && palette.back()[0] == palette.back()[1] && palette.back()[1] == palette.back()[2];
    }
  }
  // Bit fields (16 and 32 bits): in the header from 40 bytes on, else after a 40-byte header.
  uint32_t masks[4] = {0, 0, 0, 0};
  if (bits == 16 || bits == 32) {
    if (compression == 0) {
      if (bits == 16) masks[0] = 0x7c00, masks[1] = 0x03e0, masks[2] = 0x001f;
      else masks[0] = 0xff0000, masks[1] = 0xff00, masks[2] = 0xff;
    } else {
      const size_t at = 14 + 40;
      const int count = compression == 6 || header >= 56 ? 4 : 3;
      if (at + 4 * static_cast<size_t>(count) > b.size()) return {{}, "its bit-field masks lie outside the file"};
      for (int k = 0; k < count; ++k) masks[k] = get(b, at + 4 * static_cast<size_t>(k), 4);
    }
  }
  const Field red(masks[0]), green(masks[1]), blue(masks[2]), alpha(masks[3]);
  // 32 bits with bit fields: four channels, as OpenCV (the fourth byte as stored without an alpha mask).
  const int channels = bits <= 8 ? (grey ? 1 : 3) : (bits == 32 && compression != 0 ? 4 : 3);
  DecodedImage out;
  out.image.create(static_cast<int>(height), static_cast<int>(width), CV_8UC(channels));
  for (int64_t r = 0; r < height; ++r) {
    const auto* row = reinterpret_cast<const unsigned char*>(b.data() + offset + static_cast<uint64_t>(r) * stride);
    uint8_t* px = out.image.ptr<uint8_t>(static_cast<int>(top_down ? r : height - 1 - r));
    for (int64_t c = 0; c < width; ++c) {
      if (bits <= 8) {
        const uint64_t bit = static_cast<uint64_t>(c) * bits;
        const uint32_t index = (row[bit / 8] >> (8 - bits - bit % 8)) & ((1u << bits) - 1u);
        if (index >= palette.size()) return {{}, "a pixel names palette colour " + std::to_string(index) + " of " + std::to_string(palette.size())};
        const cv::Vec3b& p = palette[index];
        if (channels == 1) *px++ = p[0];
        else px[0] = p[0], px[1] = p[1], px[2] = p[2], px += 3;
      } else if (bits == 24) {
        std::memcpy(px, row + 3 * c, 3);
        px += 3;
      } else {
        const unsigned char* p = row + (bits / 8) * c;
        const uint32_t v = bits == 16 ? static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8
                                      : static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8 |
                                            static_cast<uint32_t>(p[2]) << 16 | static_cast<uint32_t>(p[3]) << 24;
        px[0] = blue(v), px[1] = green(v), px[2] = red(v);
        if (channels == 4) px[3] = masks[3] != 0 ? alpha(v) : static_cast<uint8_t>(v >> 24);
        px += channels;
      }
    }
  }
  return out;
}

std::vector<uint8_t> encode_bmp(const cv::Mat& image, const std::string& where) {
  const int channels = image.channels();
  require(!image.empty() && image.depth() == CV_8U && (channels == 1 || channels == 3),
          "a BMP is written from an 8-bit image of 1 or 3 channels, not " + std::to_string(channels) +
              " channel(s) of OpenCV depth " + std::to_string(image.depth()),
          where, "convert the image to 8-bit grey or BGR, or write it as PNG");
  const uint32_t stride = (static_cast<uint32_t>(image.cols) * static_cast<uint32_t>(channels) + 3u) & ~3u;
  const uint32_t palette = channels == 1 ? 1024 : 0, header = 14 + 40 + palette;
  std::vector<uint8_t> out;
  out.reserve(header + stride * static_cast<uint32_t>(image.rows));
  out.push_back('B'), out.push_back('M');
  put(out, header + stride * static_cast<uint32_t>(image.rows), 4);  // file size
  put(out, 0, 4);                                                     // reserved
  put(out, header, 4);                                                // pixel offset
  put(out, 40, 4);                                                    // BITMAPINFOHEADER
  put(out, static_cast<uint32_t>(image.cols), 4);
  put(out, static_cast<uint32_t>(image.rows), 4);  // positive: bottom-up
  put(out, 1, 2);                                  // planes
  put(out, static_cast<uint32_t>(8 * channels), 2);
  for (int k = 0; k < 5; ++k) put(out, 0, 4);  // BI_RGB, image size, resolution x / y, colours used
  put(out, 0, 4);                              // important colours
  for (uint32_t k = 0; palette != 0 && k < 256; ++k) out.insert(out.end(), {uint8_t(k), uint8_t(k), uint8_t(k), 0});
  const size_t bytes = static_cast<size_t>(image.cols) * static_cast<size_t>(channels);
  for (int r = image.rows - 1; r >= 0; --r) {
    const uint8_t* row = image.ptr<uint8_t>(r);
    out.insert(out.end(), row, row + bytes);
    out.insert(out.end(), stride - bytes, 0);
  }
  return out;
}

}  // namespace binfuse::io
