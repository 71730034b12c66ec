#include "binfuse/io/ply.h"

#include <opencv2/imgproc.hpp>

#include <spdlog/spdlog.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

#include "binfuse/core/error.h"
#include "binfuse/io/atomic_file.h"

namespace binfuse::io {
namespace fs = std::filesystem;

namespace {

enum class Format { ascii, binary_little_endian, binary_big_endian };
enum class Kind { int8, uint8, int16, uint16, int32, uint32, float32, float64 };

std::optional<Kind> kind_from_name(const std::string& n) {
  if (n == "char" || n == "int8") return Kind::int8;
  if (n == "uchar" || n == "uint8") return Kind::uint8;
  if (n == "short" || n == "int16") return Kind::int16;
  if (n == "ushort" || n == "uint16") return Kind::uint16;
  if (n == "int" || n == "int32") return Kind::int32;
  if (n == "uint" || n == "uint32") return Kind::uint32;
  if (n == "float" || n == "float32") return Kind::float32;
  if (n == "double" || n == "float64") return Kind::float64;
  return std::nullopt;
}

size_t kind_size(Kind k) {
  switch (k) {
    case Kind::int8: case Kind::uint8: return 1;
    case Kind::int16: case Kind::uint16: return 2;
    case Kind::int32: case Kind::uint32: case Kind::float32: return 4;
    case Kind::float64: return 8;
  }
  return 0;
}

bool is_integer_kind(Kind k) { return k != Kind::float32 && k != Kind::float64; }

struct Property {
  std::string name;
  Kind kind = Kind::float32;      // scalar type, or list item type
  bool is_list = false;
  Kind count_kind = Kind::uint8;  // list count type
};

struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> properties;
};

struct Header {
  Format format = Format::ascii;
  std::vector<Element> elements;
  size_t body_offset = 0;
};

std::vector<std::string> split_words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> words;
  std::string w;
  while (in >> w) words.push_back(w);
  return words;
}

Header parse_header(const std::string& bytes, const std::string& where) {
  const std::string fix = "the file is not a valid PLY file; regenerate it";
  require(bytes.size() >= 4 && bytes.compare(0, 3, "ply") == 0 &&
              (bytes[3] == '\n' || bytes[3] == '\r'),
          "not a PLY file (it does not start with 'ply')", where, fix);
  // The header ends at the first line that is exactly "end_header" (a comment may mention it).
  size_t end = std::string::npos;
  size_t body = 0;
  for (size_t start = 0; start < bytes.size() && start < (size_t{1} << 20);) {
    const size_t newline = bytes.find('\n', start);
    if (newline == std::string::npos) break;
    std::string text = bytes.substr(start, newline - start);
    while (!text.empty() && (text.back() == '\r' || text.back() == ' ' || text.back() == '\t'))
      text.pop_back();
    if (text == "end_header") {
      end = start;
      body = newline + 1;
      break;
    }
    start = newline + 1;
  }
  require(end != std::string::npos,
          "PLY header has no 'end_header' line (truncated or garbage header)", where, fix);
  Header h;
  h.body_offset = body;
  std::istringstream lines(bytes.substr(0, end));
  std::string line;
  std::getline(lines, line);  // "ply"
  bool have_format = false;
  int line_number = 1;
  while (std::getline(lines, line)) {
    ++line_number;
    const std::vector<std::string> w = split_words(line);
    const std::string at = where + " (header line " + std::to_string(line_number) + ")";
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "format") {
      require(w.size() == 3, "bad format line", at, "write 'format binary_little_endian 1.0'");
      if (w[1] == "ascii") h.format = Format::ascii;
      else if (w[1] == "binary_little_endian") h.format = Format::binary_little_endian;
      else if (w[1] == "binary_big_endian") h.format = Format::binary_big_endian;
      else throw Error("unknown PLY format '" + w[1] + "'", at, fix);
      require(w[2] == "1.0", "unsupported PLY version '" + w[2] + "'", at, "binfuse reads PLY 1.0");
      have_format = true;
    } else if (w[0] == "element") {
      require(w.size() == 3, "bad element line", at, "write 'element <name> <count>'");
      Element e;
      e.name = w[1];
      const auto [ptr, ec] = std::from_chars(w[2].data(), w[2].data() + w[2].size(), e.count);
      require(ec == std::errc() && ptr == w[2].data() + w[2].size(),
              "element count '" + w[2] + "' is not a non-negative integer", at, fix);
      h.elements.push_back(std::move(e));
    } else if (w[0] == "property") {
      require(!h.elements.empty(), "property before any element", at, fix);
      Property p;
      if (w.size() == 5 && w[1] == "list") {
        const auto count_kind = kind_from_name(w[2]);
        const auto item_kind = kind_from_name(w[3]);
        require(count_kind && item_kind, "unknown list types '" + w[2] + " " + w[3] + "'", at, fix);
        require(is_integer_kind(*count_kind), "list count type must be an integer type", at, fix);
        p.is_list = true;
        p.count_kind = *count_kind;
        p.kind = *item_kind;
        p.name = w[4];
      } else {
        require(w.size() == 3, "bad property line", at, "write 'property <type> <name>'");
        const auto kind = kind_from_name(w[1]);
        require(kind.has_value(), "unknown property type '" + w[1] + "'", at, fix);
        p.kind = *kind;
        p.name = w[2];
      }
      h.elements.back().properties.push_back(std::move(p));
    } else {
      throw Error("unknown header keyword '" + w[0] + "'", at, fix);
    }
  }
  require(have_format, "PLY header has no format line", where, fix);
  return h;
}

// Reads values of the body one by one, with bounds checks (a truncated file is an Error, never a
// read past the buffer). Hot path: checks are `if (...) throw`, not require(), so that no message
// string is built per value.
class BodyReader {
 public:
  BodyReader(const std::string& bytes, size_t offset, Format format, std::string where)
      : bytes_(bytes), pos_(offset), format_(format), where_(std::move(where)) {}

  size_t remaining() const { return bytes_.size() - pos_; }

  double read(Kind kind) { return format_ == Format::ascii ? read_ascii() : read_binary(kind); }

  // List count: must be a non-negative integer.
  uint64_t read_count(Kind kind) {
    const double v = read(kind);
    if (!(v >= 0.0 && v == std::floor(v) && v < 1e9))
      throw Error("list count is not a non-negative integer", where_,
                  "the file is corrupt; regenerate it");
    return static_cast<uint64_t>(v);
  }

 private:
  template <typename T>
  T take() {
    if (remaining() < sizeof(T))
      throw Error("PLY body is truncated (file ends early)", where_,
                  "the file is incomplete; regenerate it");
    unsigned char raw[sizeof(T)];
    std::memcpy(raw, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    const bool file_little = format_ == Format::binary_little_endian;
    if (file_little != (std::endian::native == std::endian::little))
      std::reverse(raw, raw + sizeof(T));
    T value;
    std::memcpy(&value, raw, sizeof(T));
    return value;
  }

  double read_binary(Kind kind) {
    switch (kind) {
      case Kind::int8: return take<int8_t>();
      case Kind::uint8: return take<uint8_t>();
      case Kind::int16: return take<int16_t>();
      case Kind::uint16: return take<uint16_t>();
      case Kind::int32: return take<int32_t>();
      case Kind::uint32: return take<uint32_t>();
      case Kind::float32: return static_cast<double>(take<float>());
      case Kind::float64: return take<double>();
    }
    return 0.0;
  }

  double read_ascii() {
    const char* data = bytes_.data();
    const size_t n = bytes_.size();
    while (pos_ < n && std::isspace(static_cast<unsigned char>(data[pos_]))) ++pos_;
    if (pos_ >= n)
      throw Error("PLY body is truncated (fewer values than the header announces)", where_,
                  "the file is incomplete; regenerate it");
    if (data[pos_] == '+') ++pos_;
    double value = 0.0;
    const auto [ptr, ec] = std::from_chars(data + pos_, data + n, value);
    if (ec != std::errc() && ec != std::errc::result_out_of_range)
      throw Error("PLY body has a non-number '" +
                      std::string(data + pos_, std::min<size_t>(n - pos_, 16)) + "'",
                  where_, "the file is corrupt; regenerate it");
    pos_ = static_cast<size_t>(ptr - data);
    return value;
  }

  const std::string& bytes_;
  size_t pos_;
  Format format_;
  std::string where_;
};

// double -> float without undefined behaviour for values beyond float's range (they become +-inf,
// which Mesh::validate then reports for positions).
float to_float(double v) {
  constexpr double kMax = static_cast<double>(std::numeric_limits<float>::max());
  if (v > kMax) return std::numeric_limits<float>::infinity();
  if (v < -kMax) return -std::numeric_limits<float>::infinity();
  return static_cast<float>(v);
}

struct PlyData {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3f> normals;
  std::map<std::string, std::vector<float>> attributes;
  std::vector<Triangle> triangles;
};

void skip_property(BodyReader& in, const Property& p) {
  if (p.is_list) {
    const uint64_t count = in.read_count(p.count_kind);
    for (uint64_t i = 0; i < count; ++i) in.read(p.kind);
  } else {
    in.read(p.kind);
  }
}

size_t min_bytes_per_element(const Element& e, Format format) {
  size_t bytes = 0;
  for (const Property& p : e.properties)
    bytes += format == Format::ascii ? 1 : kind_size(p.is_list ? p.count_kind : p.kind);
  return bytes;
}

PlyData read_ply(const fs::path& path, bool want_faces) {
  const std::string where = path.string();
  const std::string bytes = read_file_bytes(path, "PLY file");
  const Header header = parse_header(bytes, where);
  BodyReader in(bytes, header.body_offset, header.format, where);
  PlyData data;
  bool have_vertices = false;
  size_t skipped_faces = 0;
  for (const Element& e : header.elements) {
    if (e.properties.empty() || e.count == 0) continue;
    require(e.count <= in.remaining() / std::max<size_t>(1, min_bytes_per_element(e, header.format)),
            "element '" + e.name + "' announces " + std::to_string(e.count) +
                " entries, more than the file can hold (truncated or garbage header)",
            where, "the file is corrupt; regenerate it");
    const auto count = static_cast<size_t>(e.count);
    if (e.name == "vertex") {
      require(!have_vertices, "PLY file has two vertex elements", where, "the file is corrupt");
      have_vertices = true;
      // Roles of the properties: 0..2 position, 3..5 normal, 6 attribute, 7 skipped (list).
      std::vector<int> role(e.properties.size(), 6);
      std::array<int, 6> index{-1, -1, -1, -1, -1, -1};
      const char* names[6] = {"x", "y", "z", "nx", "ny", "nz"};
      for (size_t i = 0; i < e.properties.size(); ++i) {
        const Property& p = e.properties[i];
        if (p.is_list) {
          role[i] = 7;
          continue;
        }
        for (int k = 0; k < 6; ++k)
          if (p.name == names[k]) {
            role[i] = k;
            index[static_cast<size_t>(k)] = static_cast<int>(i);
          }
      }
      require(index[0] >= 0 && index[1] >= 0 && index[2] >= 0,
              "vertex element lacks one of the properties x, y, z", where,
              "a PLY vertex needs x, y and z");
      const bool has_normals = index[3] >= 0 && index[4] >= 0 && index[5] >= 0;
      if (!has_normals)
        for (size_t i = 0; i < role.size(); ++i)
          if (role[i] >= 3 && role[i] <= 5) role[i] = 6;  // partial normals: plain attributes
      std::vector<std::vector<float>*> attribute_of(e.properties.size(), nullptr);
      for (size_t i = 0; i < e.properties.size(); ++i)
        if (role[i] == 6) {
          auto& values = data.attributes[e.properties[i].name];
          values.reserve(count);
          attribute_of[i] = &values;
        }
      data.vertices.reserve(count);
      if (has_normals) data.normals.reserve(count);
      for (size_t v = 0; v < count; ++v) {
        Eigen::Vector3f position = Eigen::Vector3f::Zero();
        Eigen::Vector3f normal = Eigen::Vector3f::Zero();
        for (size_t i = 0; i < e.properties.size(); ++i) {
          const Property& p = e.properties[i];
          if (role[i] == 7) {
            skip_property(in, p);
            continue;
          }
          const float value = to_float(in.read(p.kind));
          if (role[i] < 3) position[role[i]] = value;
          else if (role[i] < 6) normal[role[i] - 3] = value;
          else attribute_of[i]->push_back(value);
        }
        data.vertices.push_back(position);
        if (has_normals) data.normals.push_back(normal);
      }
    } else if (e.name == "face" && want_faces) {
      int list_index = -1;
      for (size_t i = 0; i < e.properties.size(); ++i)
        if (e.properties[i].is_list &&
            (e.properties[i].name == "vertex_indices" || e.properties[i].name == "vertex_index"))
          list_index = static_cast<int>(i);
      if (list_index < 0) spdlog::warn("{}: face element has no vertex_indices list; faces ignored", where);
      require(list_index < 0 || is_integer_kind(e.properties[static_cast<size_t>(list_index)].kind),
              "face vertex_indices must have an integer type", where, "the file is corrupt");
      data.triangles.reserve(count);
      std::vector<uint32_t> polygon;
      for (size_t f = 0; f < count; ++f) {
        for (size_t i = 0; i < e.properties.size(); ++i) {
          const Property& p = e.properties[i];
          if (static_cast<int>(i) != list_index) {
            skip_property(in, p);
            continue;
          }
          const uint64_t n = in.read_count(p.count_kind);
          polygon.clear();
          for (uint64_t k = 0; k < n; ++k) {
            const double index = in.read(p.kind);
            if (!(index >= 0.0 && index <= std::numeric_limits<uint32_t>::max()))
              throw Error("face " + std::to_string(f) + " has a negative or too large vertex index",
                          where, "the file is corrupt; regenerate it");
            polygon.push_back(static_cast<uint32_t>(index));
          }
          if (polygon.size() < 3) {
            ++skipped_faces;
            continue;
          }
          // Fan triangulation (exact for convex polygons, as PLY writers produce).
          for (size_t k = 1; k + 1 < polygon.size(); ++k)
            data.triangles.push_back({polygon[0], polygon[k], polygon[k + 1]});
        }
      }
    } else {
      if (!want_faces && have_vertices) break;  // nothing after the vertices is needed for a cloud
      for (size_t k = 0; k < count; ++k)
        for (const Property& p : e.properties) skip_property(in, p);
    }
  }
  require(have_vertices, "PLY file has no vertex element", where, "the file holds no points");
  if (skipped_faces > 0)
    spdlog::warn("{}: {} faces with fewer than 3 vertices skipped", where, skipped_faces);
  return data;
}

// ---------------------------------------------------------------- writing

void check_attribute_names(const std::map<std::string, std::vector<float>>& attributes,
                           const std::string& where) {
  for (const auto& [name, values] : attributes) {
    const bool plain = !name.empty() && std::all_of(name.begin(), name.end(), [](char ch) {
      return std::isgraph(static_cast<unsigned char>(ch)) != 0;
    });
    require(plain, "attribute name '" + name + "' is not a PLY identifier", where,
            "use a name without spaces or control characters");
    for (const char* reserved : {"x", "y", "z", "nx", "ny", "nz"})
      require(name != reserved, "attribute name '" + name + "' clashes with a vertex coordinate",
              where, "rename the attribute");
  }
}

// `count` 4-byte values from `values` as little-endian bytes at `at`; returns the end.
char* put_le(char* at, const void* values, size_t count) {
  std::memcpy(at, values, 4 * count);
  if constexpr (std::endian::native == std::endian::big)
    for (size_t k = 0; k < count; ++k) std::reverse(at + 4 * k, at + 4 * k + 4);
  return at + 4 * count;
}

void append_ascii(std::string& out, float v) {
  char buffer[32];
  const auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof(buffer), v);  // shortest round trip
  out.append(buffer, ec == std::errc() ? ptr : buffer);
}

void write_ply_data(const fs::path& path, const std::vector<Eigen::Vector3f>& vertices,
                    const std::vector<Eigen::Vector3f>& normals,
                    const std::map<std::string, std::vector<float>>& attributes,
                    const std::vector<Triangle>* triangles, const PlyWriteOptions& options) {
  const std::string where = path.string();
  check_attribute_names(attributes, where);
  const bool with_normals = !normals.empty();
  if (triangles)
    require(vertices.size() <= static_cast<size_t>(std::numeric_limits<int32_t>::max()),
            "too many vertices for 'int' face indices", where, "split the mesh");
  std::string out;
  out += "ply\nformat ";
  out += options.binary ? "binary_little_endian" : "ascii";
  out += " 1.0\ncomment written by binfuse (units: mm)\n";
  out += "element vertex " + std::to_string(vertices.size()) + "\n";
  out += "property float x\nproperty float y\nproperty float z\n";
  if (with_normals) out += "property float nx\nproperty float ny\nproperty float nz\n";
  for (const auto& [name, values] : attributes) out += "property float " + name + "\n";
  const std::vector<Rgb>* colours = options.vertex_colours;
  if (colours) {
    require(colours->size() == vertices.size(),
            "expected one colour per vertex (" + std::to_string(vertices.size()) + "), got " +
                std::to_string(colours->size()),
            where, "build the colours from the mesh's own attributes");
    out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  }
  if (triangles) {
    out += "element face " + std::to_string(triangles->size()) + "\n";
    out += "property list uchar int vertex_indices\n";
  }
  out += "end_header\n";
  std::vector<const std::vector<float>*> columns;
  for (const auto& [name, values] : attributes) columns.push_back(&values);
  const size_t per_vertex = 3 + (with_normals ? 3 : 0) + columns.size();
  if (options.binary) {
    // The rows straight into their place in a buffer of the file's size that is not zeroed first.
    const size_t row = per_vertex * 4 + (colours ? 3 : 0);
    const size_t size = out.size() + vertices.size() * row + (triangles ? triangles->size() * 13 : 0);
    const std::unique_ptr<char[]> buffer(new char[size]);
    char* at = std::copy(out.begin(), out.end(), buffer.get());
    for (size_t v = 0; v < vertices.size(); ++v) {
      at = put_le(at, vertices[v].data(), 3);
      if (with_normals) at = put_le(at, normals[v].data(), 3);
      for (const auto* column : columns) at = put_le(at, &(*column)[v], 1);
      if (colours) std::memcpy(at, (*colours)[v].data(), 3), at += 3;
    }
    if (triangles)
      for (const Triangle& t : *triangles) {
        *at++ = static_cast<char>(3);
        const int32_t indices[3] = {static_cast<int32_t>(t[0]), static_cast<int32_t>(t[1]), static_cast<int32_t>(t[2])};
        at = put_le(at, indices, 3);
      }
    write_bytes_atomically(path, buffer.get(), size);
    return;
  }
  // ASCII.
  out.reserve(out.size() + vertices.size() * per_vertex * 12 + (triangles ? triangles->size() * 24 : 0));
  for (size_t v = 0; v < vertices.size(); ++v) {
    for (int c = 0; c < 3; ++c) {
      if (c > 0) out += ' ';
      append_ascii(out, vertices[v][c]);
    }
    if (with_normals)
      for (int c = 0; c < 3; ++c) {
        out += ' ';
        append_ascii(out, normals[v][c]);
      }
    for (const auto* column : columns) {
      out += ' ';
      append_ascii(out, (*column)[v]);
    }
    if (colours)
      for (uint8_t c : (*colours)[v]) {
        out += ' ';
        out += std::to_string(c);
      }
    out += '\n';
  }
  if (triangles) {
    for (const Triangle& t : *triangles) {
      char buffer[40] = "3";
      char* end = buffer + 1;
      for (uint32_t index : t) {
        *end++ = ' ';
        end = std::to_chars(end, buffer + sizeof(buffer), index).ptr;
      }
      *end++ = '\n';
      out.append(buffer, end);
    }
  }
  write_bytes_atomically(path, out);
}

}  // namespace

Mesh read_ply_mesh(const fs::path& path) {
  PlyData data = read_ply(path, true);
  Mesh mesh;
  mesh.vertices = std::move(data.vertices);
  mesh.normals = std::move(data.normals);
  mesh.vertex_attributes = std::move(data.attributes);
  mesh.triangles = std::move(data.triangles);
  mesh.validate(path.string());
  return mesh;
}

PointCloud read_ply_cloud(const fs::path& path) {
  PlyData data = read_ply(path, false);
  PointCloud cloud;
  cloud.points = std::move(data.vertices);
  cloud.normals = std::move(data.normals);
  cloud.attributes = std::move(data.attributes);
  cloud.validate(path.string());
  return cloud;
}

std::vector<Rgb> turbo_colours(const std::vector<float>& values, float lo, float hi) {
  require(std::isfinite(lo) && std::isfinite(hi) && hi > lo, "the colour range must have lo < hi", "colour range",
          "give e.g. 0,1 for inlier probability or 0,0.5 for sigma in mm");
  cv::Mat_<uint8_t> scaled(1, static_cast<int>(values.size()));
  for (size_t i = 0; i < values.size(); ++i)
    scaled(0, static_cast<int>(i)) =
        cv::saturate_cast<uint8_t>(std::isfinite(values[i]) ? (values[i] - lo) / (hi - lo) * 255.0f : 0.0f);
  cv::Mat colour;
  if (!values.empty()) cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
  std::vector<Rgb> out(values.size());
  for (size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      out[i] = {128, 128, 128};
      continue;
    }
    const cv::Vec3b bgr = colour.at<cv::Vec3b>(0, static_cast<int>(i));
    out[i] = {bgr[2], bgr[1], bgr[0]};
  }
  return out;
}

void write_ply(const fs::path& path, const Mesh& mesh, const PlyWriteOptions& options) {
  mesh.validate(path.string());
  write_ply_data(path, mesh.vertices, mesh.normals, mesh.vertex_attributes, &mesh.triangles, options);
}

void write_ply(const fs::path& path, const PointCloud& cloud, const PlyWriteOptions& options) {
  cloud.validate(path.string());
  write_ply_data(path, cloud.points, cloud.normals, cloud.attributes, nullptr, options);
}

}  // namespace binfuse::io
