#include "binfuse/fusion/volume_file.h"

#include <cmath>

#include "binfuse/core/error.h"
#include "binfuse/core/hash.h"
#include "binfuse/io/atomic_file.h"

namespace binfuse::fusion::detail {
namespace {

constexpr char kMagic[8] = {'B', 'I', 'N', 'F', 'U', 'S', 'E', 'V'};
constexpr uint32_t kVersion = 2;
constexpr uint32_t kMaxParameters = 64, kMaxKeyBytes = 64, kMaxValueBytes = 256;

template <typename T>
void put(std::string& out, const T& value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

// Bounds-checked reader over the file's bytes.
class Reader {
 public:
  Reader(const std::string& bytes, size_t end, std::string where) : bytes_(bytes), end_(end), where_(std::move(where)) {}
  template <typename T>
  T get(const char* what) {
    need(sizeof(T), what);
    T value;
    std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  std::string get_string(size_t n, const char* what) {
    need(n, what);
    std::string s = bytes_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  void need(size_t n, const char* what) const {
    require(n <= end_ - pos_, std::string("the file ends inside the ") + what + " (truncated)", where_,
            "the volume is incomplete; fuse the views again");
  }
  size_t position() const { return pos_; }

 private:
  const std::string& bytes_;
  size_t end_;
  std::string where_;
  size_t pos_ = 0;
};

}  // namespace

std::string encode_volume(const VolumeHeader& header, const std::vector<BlockIndex>& blocks,
                          const std::vector<const void*>& block_data, size_t block_bytes) {
  std::string out;
  out.reserve(64 + header.method.size() + blocks.size() * (12 + block_bytes));
  out.append(kMagic, sizeof(kMagic));
  put(out, kVersion);
  put(out, static_cast<uint32_t>(header.method.size()));
  out += header.method;
  put(out, header.voxel_bytes);
  put(out, static_cast<uint32_t>(header.block_size));
  put(out, header.voxel_size_mm);
  put(out, header.truncation_mm);
  require(header.parameters.size() <= kMaxParameters, "too many volume parameters", "volume parameters",
          "record at most 64 settings");
  put(out, static_cast<uint32_t>(header.parameters.size()));
  for (const auto& [key, value] : header.parameters) {
    require(!key.empty() && key.size() <= kMaxKeyBytes && value.size() <= kMaxValueBytes,
            "the volume parameter '" + key + "' has an empty or too long name or value", "volume parameters",
            "use names of at most 64 and values of at most 256 bytes");
    put(out, static_cast<uint32_t>(key.size()));
    out += key;
    put(out, static_cast<uint32_t>(value.size()));
    out += value;
  }
  put(out, static_cast<uint64_t>(blocks.size()));
  for (const BlockIndex& b : blocks) {
    put(out, static_cast<int32_t>(b.x()));
    put(out, static_cast<int32_t>(b.y()));
    put(out, static_cast<int32_t>(b.z()));
  }
  for (const void* data : block_data) out.append(static_cast<const char*>(data), block_bytes);
  put(out, fnv1a(out.data(), out.size()));
  return out;
}

VolumeHeader decode_volume(const std::string& bytes, const std::string& where, std::vector<BlockIndex>& blocks,
                           size_t& payload) {
  require(bytes.size() >= sizeof(kMagic) + sizeof(uint64_t) && std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) == 0,
          "not a binfuse volume file (no BINFUSEV header)", where, "give a file written by binfuse fuse --save-volume");
  const size_t body = bytes.size() - sizeof(uint64_t);
  uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + body, sizeof(stored));
  Reader r(bytes, body, where);
  r.get_string(sizeof(kMagic), "magic");
  const auto version = r.get<uint32_t>("version");
  require(version == 1 || version == kVersion,
          "volume format version " + std::to_string(version) + " is not supported (this binfuse reads 1 and " +
              std::to_string(kVersion) + ")",
          where, "fuse the views again with this binfuse");
  VolumeHeader h;
  const auto method_length = r.get<uint32_t>("method name length");
  require(method_length <= 64, "implausible method name length", where, "the file is damaged; fuse the views again");
  h.method = r.get_string(method_length, "method name");
  h.voxel_bytes = r.get<uint32_t>("voxel size in bytes");
  h.block_size = static_cast<int>(r.get<uint32_t>("block size"));
  h.voxel_size_mm = r.get<double>("voxel size");
  h.truncation_mm = r.get<double>("truncation");
  if (version >= 2) {
    const auto count = r.get<uint32_t>("parameter count");
    require(count <= kMaxParameters, "implausible parameter count", where, "the file is damaged; fuse the views again");
    for (uint32_t i = 0; i < count; ++i) {
      const auto key_length = r.get<uint32_t>("parameter name length");
      require(key_length >= 1 && key_length <= kMaxKeyBytes, "implausible parameter name length", where,
              "the file is damaged; fuse the views again");
      std::string key = r.get_string(key_length, "parameter name");
      const auto value_length = r.get<uint32_t>("parameter value length");
      require(value_length <= kMaxValueBytes, "implausible parameter value length", where,
              "the file is damaged; fuse the views again");
      require(h.parameters.emplace(std::move(key), r.get_string(value_length, "parameter value")).second,
              "a volume parameter is listed twice", where, "the file is damaged; fuse the views again");
    }
  }
  h.num_blocks = r.get<uint64_t>("block count");
  require(h.block_size >= 2 && h.block_size <= kMaxBlockSize && h.voxel_bytes > 0 && h.voxel_bytes <= 256 &&
              std::isfinite(h.voxel_size_mm) && h.voxel_size_mm > 0.0 && std::isfinite(h.truncation_mm),
          "the volume header holds impossible values", where, "the file is damaged; fuse the views again");
  const size_t block_bytes = static_cast<size_t>(h.block_size) * static_cast<size_t>(h.block_size) *
                             static_cast<size_t>(h.block_size) * h.voxel_bytes;
  const size_t left = body - r.position();
  require(h.num_blocks <= left / (12 + block_bytes) && left == h.num_blocks * (12 + block_bytes),
          "the file's length does not match its " + std::to_string(h.num_blocks) + " blocks (truncated or padded)",
          where, "the volume is incomplete; fuse the views again");
  require(fnv1a(bytes.data(), body) == stored, "checksum mismatch: the volume file is corrupted", where,
          "fuse the views again");
  blocks.resize(h.num_blocks);
  for (auto& b : blocks) {
    const auto x = r.get<int32_t>("block index");
    const auto y = r.get<int32_t>("block index");
    const auto z = r.get<int32_t>("block index");
    b = BlockIndex(x, y, z);
  }
  payload = r.position();
  return h;
}

void write_volume_bytes(const std::filesystem::path& path, const std::string& bytes) {
  io::write_bytes_atomically(path, bytes);
}

std::string read_volume_bytes(const std::filesystem::path& path) { return io::read_file_bytes(path, "volume file"); }

}  // namespace binfuse::fusion::detail
