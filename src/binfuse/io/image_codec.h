// The image codecs binfuse reads and writes with (PNG through libpng, TIFF through libtiff, BMP
// written here), in place of OpenCV's imgcodecs: that module pulls in GDAL, GDCM, Poppler, HDF5 and
// about 130 other shared libraries, whose loading took 0.1 s of every binfuse process (docs/fusion.md,
// "Start-up"). Pixels come out as OpenCV's cv::imdecode(IMREAD_UNCHANGED) gives them (checked
// against it in tests/io/image_codec_test.cpp): colour as BGR / BGRA, 16-bit samples in host order,
// a BMP whose palette is grey as one channel.
//
// Decoders take the whole file in memory and return an empty `problem`-carrying result instead of
// throwing, so that the caller names the file (an allocation the header asks for and the machine
// cannot give is a std::bad_alloc: io::read_image_file turns it into an error naming the file);
// nothing is printed (libpng's and libtiff's own messages are captured into `problem`).
#pragma once
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace binfuse::io {

struct DecodedImage {
  cv::Mat image;        // empty when the file could not be decoded
  std::string problem;  // why not, in words ("" on success)
};

// PNG: 1, 2, 4, 8 or 16 bits; grey, grey + alpha (as BGRA), RGB (BGR; BGRA with a tRNS chunk),
// RGBA (BGRA), palette (BGR, BGRA with a tRNS chunk); interlaced or not.
// `crcs_checked`: the caller has checked the CRC of every critical chunk (io::read_image_file
// does, before decoding): libpng then does not compute them a second time.
DecodedImage decode_png(const std::string& bytes, bool crcs_checked = false);
// BMP: uncompressed 1, 4, 8 (palette), 16 (5-5-5 or bit fields), 24 and 32 bits per pixel (BGR;
// BGRA with bit fields), bottom-up or top-down; RLE-compressed files are refused (`problem` says
// so), and so is a pixel naming a palette entry the file does not hold (OpenCV reads it as black).
DecodedImage decode_bmp(const std::string& bytes);
// TIFF (classic or BigTIFF, any compression libtiff decodes): the first directory; 8 / 16-bit
// unsigned, 16 / 32-bit signed, 32 / 64-bit float samples, 1, 3 or 4 per pixel, interleaved, in
// strips or tiles; grey (min-is-black) or RGB.
DecodedImage decode_tiff(const std::string& bytes);

// Encoders; an unsupported image is a binfuse::Error naming `where`.
// PNG of an 8 or 16-bit image with 1, 3 (BGR) or 4 (BGRA) channels; fast settings (sub filter,
// zlib level 1, run-length strategy: OpenCV's defaults), lossless.
std::vector<uint8_t> encode_png(const cv::Mat& image, const std::string& where);
// BMP of an 8-bit image with 1 (8 bits per pixel with a grey palette) or 3 channels (24 bits).
std::vector<uint8_t> encode_bmp(const cv::Mat& image, const std::string& where);
// TIFF of an 8 / 16-bit unsigned (LZW, horizontal predictor) or 32-bit float (uncompressed) image
// with 1 or 3 (BGR) channels, as OpenCV writes them.
std::vector<uint8_t> encode_tiff(const cv::Mat& image, const std::string& where);

}  // namespace binfuse::io
