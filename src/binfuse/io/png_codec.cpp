// PNG through libpng's classic interface. libpng reports errors by longjmp to the setjmp of the
// function that called it, so every call into libpng sits in a small function whose locals are
// plain values set before its setjmp (no C++ object lives across a longjmp); the images and row
// pointers are owned by the callers.
#include <png.h>
#include <zlib.h>

#include <csetjmp>
#include <cstring>

#include "binfuse/core/error.h"
#include "binfuse/io/image_codec.h"

namespace binfuse::io {
namespace {

// What libpng's error callback leaves for the caller.
struct PngMessage {
  char text[200] = {};
};

void on_error(png_structp png, png_const_charp message) {
  auto* m = static_cast<PngMessage*>(png_get_error_ptr(png));
  std::snprintf(m->text, sizeof m->text, "%s", message);
  png_longjmp(png, 1);
}
void on_warning(png_structp, png_const_charp) {}  // libpng's warnings are not errors: silent

struct MemoryReader {
  const unsigned char* data;
  size_t size, at;
};

void read_from_memory(png_structp png, png_bytep out, png_size_t n) {
  auto* r = static_cast<MemoryReader*>(png_get_io_ptr(png));
  if (n > r->size - r->at) png_error(png, "the file ends inside the image data");
  std::memcpy(out, r->data + r->at, n);
  r->at += n;
}

struct PngLayout {
  png_uint_32 width = 0, height = 0;
  int channels = 0, bit_depth = 0;
};

// libpng's read or write state, destroyed with the caller's scope.
struct ReadHandles {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~ReadHandles() { png_destroy_read_struct(&png, info != nullptr ? &info : nullptr, nullptr); }
};
struct WriteHandles {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~WriteHandles() { png_destroy_write_struct(&png, info != nullptr ? &info : nullptr); }
};

// Reads the header and sets the transforms that give OpenCV's IMREAD_UNCHANGED layout.
bool read_layout(png_structp png, png_infop info, PngLayout* layout) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_info(png, info);
  const int colour = png_get_color_type(png, info);
  const int depth = png_get_bit_depth(png, info);
  if (colour == PNG_COLOR_TYPE_PALETTE) {  // BGR, or BGRA with a tRNS chunk (as OpenCV)
    png_set_palette_to_rgb(png);
    if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  } else if (colour == PNG_COLOR_TYPE_GRAY) {
    if (depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  } else if (colour == PNG_COLOR_TYPE_GRAY_ALPHA) {
    png_set_gray_to_rgb(png);
  } else if (colour == PNG_COLOR_TYPE_RGB && png_get_valid(png, info, PNG_INFO_tRNS)) {
    png_set_tRNS_to_alpha(png);
  }
  if (depth == 16) png_set_swap(png);  // host (little-endian) order, as cv::Mat holds it
  if (colour != PNG_COLOR_TYPE_GRAY) png_set_bgr(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  layout->width = png_get_image_width(png, info);
  layout->height = png_get_image_height(png, info);
  layout->channels = png_get_channels(png, info);
  layout->bit_depth = png_get_bit_depth(png, info);
  return true;
}

bool read_rows(png_structp png, png_infop info, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_image(png, rows);
  png_read_end(png, info);
  return true;
}

struct MemoryWriter {
  std::vector<uint8_t>* out;
};

void write_to_memory(png_structp png, png_bytep data, png_size_t n) {
  auto* w = static_cast<MemoryWriter*>(png_get_io_ptr(png));
  bool failed = false;
  try {  // nothing may unwind through libpng: a failed allocation is a libpng error
    w->out->insert(w->out->end(), data, data + n);
  } catch (const std::bad_alloc&) {
    failed = true;
  }
  if (failed) png_error(png, "out of memory while writing the PNG");
}
void flush_memory(png_structp) {}

bool write_rows(png_structp png, png_infop info, png_uint_32 width, png_uint_32 height, int bit_depth, int colour,
                bool bgr, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_IHDR(png, info, width, height, bit_depth, colour, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_set_compression_level(png, Z_BEST_SPEED);
  png_set_compression_strategy(png, Z_RLE);
  png_write_info(png, info);
  if (bit_depth == 16) png_set_swap(png);
  if (bgr) png_set_bgr(png);
  png_write_image(png, rows);
  png_write_end(png, info);
  return true;
}

}  // namespace

DecodedImage decode_png(const std::string& bytes, bool crcs_checked) {
  PngMessage message;
  ReadHandles h;
  h.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &message, on_error, on_warning);
  if (h.png != nullptr) h.info = png_create_info_struct(h.png);
  if (h.info == nullptr) return {{}, "libpng could not start (out of memory)"};
  MemoryReader reader{reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), 0};
  png_set_read_fn(h.png, &reader, read_from_memory);
  if (crcs_checked) png_set_crc_action(h.png, PNG_CRC_QUIET_USE, PNG_CRC_DEFAULT);
  PngLayout layout;
  if (!read_layout(h.png, h.info, &layout)) return {{}, message.text};
  // OpenCV's limit (CV_IO_MAX_IMAGE_PIXELS): a header asking for more is refused, not allocated.
  if (static_cast<uint64_t>(layout.width) * layout.height > (uint64_t{1} << 30))
    return {{}, "its image size " + std::to_string(layout.width) + "x" + std::to_string(layout.height) +
                    " is larger than 2^30 pixels"};
  const int depth = layout.bit_depth == 16 ? CV_16U : CV_8U;
  DecodedImage out;
  out.image.create(static_cast<int>(layout.height), static_cast<int>(layout.width), CV_MAKETYPE(depth, layout.channels));
  std::vector<png_bytep> rows(layout.height);
  for (png_uint_32 r = 0; r < layout.height; ++r) rows[r] = out.image.ptr<png_byte>(static_cast<int>(r));
  if (!read_rows(h.png, h.info, rows.data())) return {{}, message.text};
  return out;
}

std::vector<uint8_t> encode_png(const cv::Mat& image, const std::string& where) {
  const int channels = image.channels();
  require(!image.empty() && (image.depth() == CV_8U || image.depth() == CV_16U) &&
              (channels == 1 || channels == 3 || channels == 4),
          "a PNG holds an 8 or 16-bit image of 1, 3 or 4 channels, not " + std::to_string(channels) +
              " channel(s) of OpenCV depth " + std::to_string(image.depth()),
          where, "convert the image to 8 or 16 bits, or write it as TIFF");
  std::vector<uint8_t> bytes;
  PngMessage message;
  WriteHandles h;
  h.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &message, on_error, on_warning);
  if (h.png != nullptr) h.info = png_create_info_struct(h.png);
  require(h.info != nullptr, "libpng could not start (out of memory)", where, "free memory and run again");
  MemoryWriter writer{&bytes};
  png_set_write_fn(h.png, &writer, write_to_memory, flush_memory);
  std::vector<png_bytep> rows(static_cast<size_t>(image.rows));
  for (int r = 0; r < image.rows; ++r) rows[static_cast<size_t>(r)] = const_cast<png_bytep>(image.ptr<png_byte>(r));
  const int colour = channels == 1 ? PNG_COLOR_TYPE_GRAY : channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_RGBA;
  const bool ok = write_rows(h.png, h.info, static_cast<png_uint_32>(image.cols), static_cast<png_uint_32>(image.rows),
                             image.depth() == CV_16U ? 16 : 8, colour, channels > 1, rows.data());
  require(ok, std::string("PNG encoding failed: ") + message.text, where, "report this as a bug");
  return bytes;
}

}  // namespace binfuse::io
