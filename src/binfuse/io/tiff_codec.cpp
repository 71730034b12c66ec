// TIFF through libtiff, on memory (TIFFClientOpenExt with read / write / seek callbacks) and with
// per-file error and warning handlers (libtiff 4.5's TIFFOpenOptions), so that nothing is printed
// and concurrent reads do not share a handler.
#include <tiffio.h>

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <memory>

#include "binfuse/core/error.h"
#include "binfuse/io/image_codec.h"

namespace binfuse::io {
namespace {

struct Memory {
  const unsigned char* data = nullptr;  // reading
  std::vector<uint8_t>* out = nullptr;  // writing
  uint64_t size = 0, at = 0;
  std::string error;                    // the first error libtiff reported
};

tmsize_t read_proc(thandle_t h, void* buffer, tmsize_t n) {
  auto* m = static_cast<Memory*>(h);
  if (n < 0 || m->data == nullptr || m->at > m->size) return 0;
  const uint64_t count = std::min<uint64_t>(static_cast<uint64_t>(n), m->size - m->at);
  std::memcpy(buffer, m->data + m->at, count);
  m->at += count;
  return static_cast<tmsize_t>(count);
}

tmsize_t write_proc(thandle_t h, void* buffer, tmsize_t n) {
  auto* m = static_cast<Memory*>(h);
  if (n < 0 || m->out == nullptr) return 0;
  const uint64_t end = m->at + static_cast<uint64_t>(n);
  try {  // nothing may unwind through libtiff: a failed allocation is a short write
    if (end > m->out->size()) m->out->resize(end);
  } catch (const std::bad_alloc&) {
    return 0;
  }
  std::memcpy(m->out->data() + m->at, buffer, static_cast<size_t>(n));
  m->at = end;
  m->size = std::max(m->size, end);
  return n;
}

toff_t seek_proc(thandle_t h, toff_t offset, int whence) {
  auto* m = static_cast<Memory*>(h);
  const uint64_t base = whence == SEEK_CUR ? m->at : whence == SEEK_END ? m->size : 0;
  m->at = base + offset;
  return m->at;
}

int close_proc(thandle_t) { return 0; }
toff_t size_proc(thandle_t h) { return static_cast<Memory*>(h)->size; }
int map_proc(thandle_t, void**, toff_t*) { return 0; }  // no mapping: libtiff reads through read_proc
void unmap_proc(thandle_t, void*, toff_t) {}

int on_error(TIFF*, void* user, const char* module, const char* format, va_list args) {
  auto* m = static_cast<Memory*>(user);
  if (m->error.empty()) {
    char text[240];
    std::vsnprintf(text, sizeof text, format, args);
    m->error = std::string(module != nullptr ? module : "libtiff") + ": " + text;
  }
  return 1;  // handled: libtiff's global handler (stderr) is not called
}
int on_warning(TIFF*, void*, const char*, const char*, va_list) { return 1; }  // silent

// Opens `m` with handlers that store the first error in m.error; nullptr when libtiff refuses.
TIFF* open(Memory& m, const char* mode) {
  const std::unique_ptr<TIFFOpenOptions, void (*)(TIFFOpenOptions*)> options(TIFFOpenOptionsAlloc(), TIFFOpenOptionsFree);
  if (!options) return nullptr;
  TIFFOpenOptionsSetErrorHandlerExtR(options.get(), on_error, &m);
  TIFFOpenOptionsSetWarningHandlerExtR(options.get(), on_warning, &m);
  // A header cannot make libtiff allocate more than OpenCV's image limit in one piece.
  TIFFOpenOptionsSetMaxSingleMemAlloc(options.get(), tmsize_t{1} << 32);
  return TIFFClientOpenExt("memory", mode, &m, read_proc, write_proc, seek_proc, close_proc, size_proc, map_proc,
                           unmap_proc, options.get());
}

using TiffHandle = std::unique_ptr<TIFF, void (*)(TIFF*)>;

int cv_depth(uint16_t bits, uint16_t format) {
  if (format == SAMPLEFORMAT_UINT && bits == 8) return CV_8U;
  if (format == SAMPLEFORMAT_UINT && bits == 16) return CV_16U;
  if (format == SAMPLEFORMAT_INT && bits == 8) return CV_8S;
  if (format == SAMPLEFORMAT_INT && bits == 16) return CV_16S;
  if (format == SAMPLEFORMAT_INT && bits == 32) return CV_32S;
  if (format == SAMPLEFORMAT_IEEEFP && bits == 32) return CV_32F;
  if (format == SAMPLEFORMAT_IEEEFP && bits == 64) return CV_64F;
  return -1;
}

// RGB(A) as libtiff stores it -> BGR(A) as cv::Mat holds it, in place.
void swap_red_blue(cv::Mat& image) {
  if (image.channels() < 3) return;
  const size_t sample = image.elemSize1(), pixel = image.elemSize();
  for (int r = 0; r < image.rows; ++r) {
    uint8_t* p = image.ptr<uint8_t>(r);
    for (int c = 0; c < image.cols; ++c, p += pixel)
      for (size_t k = 0; k < sample; ++k) std::swap(p[k], p[2 * sample + k]);
  }
}

}  // namespace

DecodedImage decode_tiff(const std::string& bytes) {
  Memory m;
  m.data = reinterpret_cast<const unsigned char*>(bytes.data());
  m.size = bytes.size();
  const TiffHandle tif(open(m, "rm"), TIFFClose);
  if (!tif) return {{}, m.error.empty() ? "libtiff cannot open it" : m.error};
  uint32_t width = 0, height = 0;
  uint16_t samples = 1, bits = 1, format = SAMPLEFORMAT_UINT, planar = PLANARCONFIG_CONTIG, photometric = 0;
  TIFFGetField(tif.get(), TIFFTAG_IMAGEWIDTH, &width);
  TIFFGetField(tif.get(), TIFFTAG_IMAGELENGTH, &height);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_SAMPLESPERPIXEL, &samples);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_BITSPERSAMPLE, &bits);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_SAMPLEFORMAT, &format);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_PLANARCONFIG, &planar);
  if (!TIFFGetField(tif.get(), TIFFTAG_PHOTOMETRIC, &photometric))
    photometric = samples >= 3 ? PHOTOMETRIC_RGB : PHOTOMETRIC_MINISBLACK;
  if (width == 0 || height == 0 || static_cast<uint64_t>(width) * height > (uint64_t{1} << 30))
    return {{}, "its image size " + std::to_string(width) + "x" + std::to_string(height) + " is invalid"};
  const int depth = cv_depth(bits, format);
  if (depth < 0)
    return {{}, "its samples (" + std::to_string(bits) + " bits, sample format " + std::to_string(format) +
                    ") are not 8 / 16 / 32-bit integers or 32 / 64-bit floats"};
  if (samples != 1 && samples != 3 && samples != 4)
    return {{}, "it has " + std::to_string(samples) + " samples per pixel (1, 3 or 4 are read)"};
  if (samples > 1 && planar != PLANARCONFIG_CONTIG)
    return {{}, "its colour planes are stored separately (planar configuration 2), which binfuse does not read"};
  const bool grey = photometric == PHOTOMETRIC_MINISBLACK, rgb = photometric == PHOTOMETRIC_RGB;
  if (!(samples == 1 ? grey : rgb))
    return {{}, "its photometric interpretation " + std::to_string(photometric) + " with " + std::to_string(samples) +
                    " sample(s) is not grey or RGB"};
  DecodedImage out;
  out.image.create(static_cast<int>(height), static_cast<int>(width), CV_MAKETYPE(depth, samples));
  const size_t pixel = out.image.elemSize();
  if (TIFFIsTiled(tif.get())) {
    uint32_t tile_w = 0, tile_h = 0;
    TIFFGetField(tif.get(), TIFFTAG_TILEWIDTH, &tile_w);
    TIFFGetField(tif.get(), TIFFTAG_TILELENGTH, &tile_h);
    const tmsize_t tile_bytes = TIFFTileSize(tif.get());
    // Tiles are multiples of 16 pixels: one larger than the image rounded up to 16 is refused
    // before its buffer is allocated (a small file must not ask for gigabytes).
    const auto up16 = [](uint32_t n) { return std::max<uint32_t>(16, (n + 15) / 16 * 16); };
    if (tile_w == 0 || tile_h == 0 || tile_w > up16(width) || tile_h > up16(height) || tile_bytes <= 0 ||
        static_cast<uint64_t>(tile_bytes) < uint64_t{tile_w} * tile_h * pixel)
      return {{}, m.error.empty() ? "its tile size " + std::to_string(tile_w) + "x" + std::to_string(tile_h) +
                                        " is invalid for a " + std::to_string(width) + "x" + std::to_string(height) + " image"
                                  : m.error};
    std::vector<uint8_t> tile(static_cast<size_t>(tile_bytes));
    for (uint32_t y = 0; y < height; y += tile_h)
      for (uint32_t x = 0; x < width; x += tile_w) {
        if (TIFFReadTile(tif.get(), tile.data(), x, y, 0, 0) < 0)
          return {{}, m.error.empty() ? "a tile cannot be decoded" : m.error};
        const uint32_t w = std::min(tile_w, width - x);
        for (uint32_t r = 0; r < tile_h && y + r < height; ++r)
          std::memcpy(out.image.ptr<uint8_t>(static_cast<int>(y + r)) + size_t{x} * pixel,
                      tile.data() + size_t{r} * tile_w * pixel, size_t{w} * pixel);
      }
  } else {
    const tmsize_t line = TIFFScanlineSize(tif.get());
    if (line <= 0 || static_cast<uint64_t>(line) < width * pixel)
      return {{}, m.error.empty() ? "its row size is invalid" : m.error};
    std::vector<uint8_t> row(static_cast<size_t>(line));
    for (uint32_t r = 0; r < height; ++r) {
      if (TIFFReadScanline(tif.get(), row.data(), r, 0) < 0)
        return {{}, m.error.empty() ? "row " + std::to_string(r) + " cannot be decoded" : m.error};
      std::memcpy(out.image.ptr<uint8_t>(static_cast<int>(r)), row.data(), width * pixel);
    }
  }
  swap_red_blue(out.image);
  return out;
}

std::vector<uint8_t> encode_tiff(const cv::Mat& image, const std::string& where) {
  const int channels = image.channels(), depth = image.depth();
  require(!image.empty() && (depth == CV_8U || depth == CV_16U || depth == CV_32F) && (channels == 1 || channels == 3),
          "a TIFF is written from an 8 / 16-bit or float image of 1 or 3 channels, not " + std::to_string(channels) +
              " channel(s) of OpenCV depth " + std::to_string(depth),
          where, "convert the image first");
  std::vector<uint8_t> bytes;
  Memory m;
  m.out = &bytes;
  {
    const TiffHandle tif(open(m, "w"), TIFFClose);
    require(tif != nullptr, "libtiff cannot start a file: " + m.error, where, "report this as a bug");
    TIFFSetField(tif.get(), TIFFTAG_IMAGEWIDTH, static_cast<uint32_t>(image.cols));
    TIFFSetField(tif.get(), TIFFTAG_IMAGELENGTH, static_cast<uint32_t>(image.rows));
    TIFFSetField(tif.get(), TIFFTAG_SAMPLESPERPIXEL, static_cast<uint16_t>(channels));
    TIFFSetField(tif.get(), TIFFTAG_BITSPERSAMPLE, static_cast<uint16_t>(8 * image.elemSize1()));
    TIFFSetField(tif.get(), TIFFTAG_SAMPLEFORMAT, depth == CV_32F ? SAMPLEFORMAT_IEEEFP : SAMPLEFORMAT_UINT);
    TIFFSetField(tif.get(), TIFFTAG_PHOTOMETRIC, channels == 1 ? PHOTOMETRIC_MINISBLACK : PHOTOMETRIC_RGB);
    TIFFSetField(tif.get(), TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
    // As OpenCV writes them: floats uncompressed, integers LZW with the horizontal predictor.
    TIFFSetField(tif.get(), TIFFTAG_COMPRESSION, depth == CV_32F ? COMPRESSION_NONE : COMPRESSION_LZW);
    if (depth != CV_32F) TIFFSetField(tif.get(), TIFFTAG_PREDICTOR, PREDICTOR_HORIZONTAL);
    TIFFSetField(tif.get(), TIFFTAG_ROWSPERSTRIP, TIFFDefaultStripSize(tif.get(), 0));
    cv::Mat row(1, image.cols, image.type());
    for (int r = 0; r < image.rows; ++r) {
      image.row(r).copyTo(row);
      swap_red_blue(row);  // BGR -> RGB
      require(TIFFWriteScanline(tif.get(), row.data, static_cast<uint32_t>(r), 0) >= 0,
              "TIFF encoding failed at row " + std::to_string(r) + ": " + m.error, where, "report this as a bug");
    }
    require(TIFFWriteDirectory(tif.get()) != 0, "TIFF encoding failed: " + m.error, where, "report this as a bug");
  }  // TIFFClose flushes
  require(m.error.empty(), "TIFF encoding failed: " + m.error, where, "report this as a bug");
  bytes.resize(m.size);
  return bytes;
}

}  // namespace binfuse::io
