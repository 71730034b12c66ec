#include "binfuse/io/ply.h"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <opencv2/core.hpp>

#include "binfuse/core/error.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/io/cad_import.h"
#include "test_support.h"

namespace binfuse::io {
namespace {

namespace fs = std::filesystem;

void expect_error_naming(const std::function<void()>& f, const std::string& file) {
  try {
    f();
    ADD_FAILURE() << "no error for " << file;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
  }
}

// Packs values into bytes by shifts, independently of the reader's memcpy-based decoding.
class Bytes {
 public:
  explicit Bytes(bool big_endian) : big_(big_endian) {}
  void u(uint64_t v, int n) {
    for (int i = 0; i < n; ++i) {
      const int shift = 8 * (big_ ? n - 1 - i : i);
      data_ += static_cast<char>((v >> shift) & 0xff);
    }
  }
  void f32(float v) {
    uint32_t bits;
    std::memcpy(&bits, &v, 4);
    u(bits, 4);
  }
  void f64(double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, 8);
    u(bits, 8);
  }
  const std::string& str() const { return data_; }

 private:
  bool big_;
  std::string data_;
};

TEST(Ply, ReadsHandWrittenAscii) {
  test::TempDir tmp;
  std::ofstream(tmp / "quad.ply") << "ply\r\nformat ascii 1.0\r\ncomment hand-written, not end_header\n"
                                     "element vertex 4\nproperty float x\nproperty float y\n"
                                     "property float z\nproperty uchar red\nproperty float sigma\n"
                                     "element face 2\nproperty list uchar int vertex_indices\n"
                                     "end_header\n"
                                     "0 0 0 255 0.5\n1 0 0 0 0.25\n1 1 0 10 1e-3\n0 1 0 20 2\n"
                                     "4 0 1 2 3\n2 0 1\n";
  const Mesh m = read_ply_mesh(tmp / "quad.ply");
  ASSERT_EQ(m.num_vertices(), 4u);
  EXPECT_EQ(m.vertices[2], Eigen::Vector3f(1, 1, 0));
  ASSERT_EQ(m.num_triangles(), 2u);  // quad -> fan of two; the 2-vertex face is skipped
  EXPECT_EQ(m.triangles[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(m.triangles[1], (Triangle{0, 2, 3}));
  EXPECT_NEAR(m.surface_area(), 1.0, 1e-12);
  EXPECT_TRUE(m.normals.empty());
  ASSERT_EQ(m.vertex_attributes.size(), 2u);
  EXPECT_EQ(m.vertex_attributes.at("red"), (std::vector<float>{255, 0, 10, 20}));
  EXPECT_EQ(m.vertex_attributes.at("sigma"), (std::vector<float>{0.5f, 0.25f, 1e-3f, 2.0f}));
  const PointCloud c = read_ply_cloud(tmp / "quad.ply");
  EXPECT_EQ(c.size(), 4u);
  EXPECT_EQ(c.attributes.at("sigma")[3], 2.0f);
}

// A binary file with double and short properties, a vertex list property, an unknown element,
// an int-counted face list with uint indices and an extra face property.
std::string binary_file(bool big) {
  std::string header = std::string("ply\nformat ") +
                       (big ? "binary_big_endian" : "binary_little_endian") +
                       " 1.0\nelement vertex 3\nproperty double x\nproperty float y\nproperty float z\n"
                       "property float nx\nproperty float ny\nproperty float nz\n"
                       "property short label\nproperty list uchar float extra\n"
                       "element material 2\nproperty uchar r\n"
                       "element face 1\nproperty uchar flags\nproperty list int uint vertex_index\n"
                       "end_header\n";
  Bytes b(big);
  const double xs[3] = {1.5, -2.25, 1e5};
  for (int v = 0; v < 3; ++v) {
    b.f64(xs[v]);
    b.f32(static_cast<float>(v) * 0.5f);
    b.f32(-3.0f);
    b.f32(0);
    b.f32(0);
    b.f32(1);
    b.u(static_cast<uint16_t>(static_cast<int16_t>(-7 + v)), 2);
    b.u(static_cast<uint64_t>(v), 1);  // v list entries
    for (int k = 0; k < v; ++k) b.f32(9.0f);
  }
  b.u(11, 1);
  b.u(12, 1);  // material element
  b.u(0xAB, 1);  // face flags
  b.u(3, 4);
  b.u(2, 4);
  b.u(1, 4);
  b.u(0, 4);
  return header + b.str();
}

TEST(Ply, ReadsHandWrittenBinaryBothEndiannesses) {
  test::TempDir tmp;
  for (bool big : {false, true}) {
    const fs::path path = tmp / (big ? "be.ply" : "le.ply");
    write_bytes_atomically(path, binary_file(big));
    const Mesh m = read_ply_mesh(path);
    ASSERT_EQ(m.num_vertices(), 3u) << path;
    EXPECT_EQ(m.vertices[0], Eigen::Vector3f(1.5f, 0.0f, -3.0f));
    EXPECT_EQ(m.vertices[1], Eigen::Vector3f(-2.25f, 0.5f, -3.0f));
    EXPECT_EQ(m.vertices[2], Eigen::Vector3f(1e5f, 1.0f, -3.0f));
    ASSERT_EQ(m.normals.size(), 3u);
    EXPECT_EQ(m.normals[1], Eigen::Vector3f(0, 0, 1));
    ASSERT_EQ(m.vertex_attributes.size(), 1u);  // the list property is not an attribute
    EXPECT_EQ(m.vertex_attributes.at("label"), (std::vector<float>{-7, -6, -5}));
    ASSERT_EQ(m.num_triangles(), 1u);
    EXPECT_EQ(m.triangles[0], (Triangle{2, 1, 0}));
  }
}

Mesh sample_mesh() {
  Mesh m;
  cv::RNG rng(3);
  for (int i = 0; i < 50; ++i) {
    m.vertices.emplace_back(rng.uniform(-100.f, 100.f), rng.uniform(-100.f, 100.f),
                            rng.uniform(300.f, 500.f));
    m.normals.push_back(Eigen::Vector3f(rng.uniform(-1.f, 1.f), rng.uniform(-1.f, 1.f), 1.f).normalized());
    m.vertex_attributes["sigma"].push_back(rng.uniform(0.01f, 3.f));
    m.vertex_attributes["inlier_probability"].push_back(rng.uniform(0.f, 1.f));
  }
  m.vertex_attributes["sigma"][7] = 1e-30f;  // denormal-ish extremes survive too
  m.vertex_attributes["inlier_probability"][8] = 0.1f;
  for (uint32_t i = 0; i + 2 < 50; ++i) m.triangles.push_back({i, i + 1, i + 2});
  return m;
}

TEST(Ply, MeshRoundTripIsBitExactInBinaryAndAscii) {
  test::TempDir tmp;
  const Mesh m = sample_mesh();
  for (bool binary : {true, false}) {
    const fs::path path = tmp / (binary ? "bin.ply" : "ascii.ply");
    write_ply(path, m, PlyWriteOptions{binary});
    const std::string head = read_file_bytes(path, "ply").substr(0, 40);
    EXPECT_NE(head.find(binary ? "binary_little_endian" : "ascii"), std::string::npos);
    const Mesh r = read_ply_mesh(path);
    EXPECT_EQ(r.vertices, m.vertices) << path;
    EXPECT_EQ(r.normals, m.normals) << path;
    EXPECT_EQ(r.triangles, m.triangles) << path;
    EXPECT_EQ(r.vertex_attributes, m.vertex_attributes) << path;
  }
}

TEST(Ply, VertexColoursFollowTheTurboMapAndRoundTrip) {
  // Turbo's ends: dark blue-violet at lo (48, 18, 59) and dark red at hi (122, 4, 3); NaN is grey.
  const std::vector<Rgb> c = turbo_colours({0.0f, 1.0f, 2.0f, -5.0f, std::nanf("")}, 0.0f, 1.0f);
  ASSERT_EQ(c.size(), 5u);
  EXPECT_LT(c[0][0], 80);
  EXPECT_GT(c[0][2], c[0][0]);  // blue end
  EXPECT_GT(c[1][0], 100);
  EXPECT_LT(c[1][2], 20);       // red end
  EXPECT_EQ(c[2], c[1]);        // saturates above hi
  EXPECT_EQ(c[3], c[0]);        // and below lo
  EXPECT_EQ(c[4], (Rgb{128, 128, 128}));
  EXPECT_THROW(turbo_colours({0.5f}, 1.0f, 1.0f), Error);

  test::TempDir tmp;
  const Mesh m = sample_mesh();
  const std::vector<Rgb> colours = turbo_colours(m.vertex_attributes.at("inlier_probability"), 0.0f, 1.0f);
  for (bool binary : {true, false}) {
    PlyWriteOptions options{binary};
    options.vertex_colours = &colours;
    write_ply(tmp / "c.ply", m, options);
    const Mesh r = read_ply_mesh(tmp / "c.ply");
    EXPECT_EQ(r.vertices, m.vertices);
    EXPECT_EQ(r.vertex_attributes.at("sigma"), m.vertex_attributes.at("sigma"));
    ASSERT_EQ(r.vertex_attributes.count("red"), 1u);
    for (size_t i = 0; i < colours.size(); ++i) {
      ASSERT_EQ(r.vertex_attributes.at("red")[i], colours[i][0]);
      ASSERT_EQ(r.vertex_attributes.at("green")[i], colours[i][1]);
      ASSERT_EQ(r.vertex_attributes.at("blue")[i], colours[i][2]);
    }
  }
  const std::vector<Rgb> too_few(3);
  PlyWriteOptions bad;
  bad.vertex_colours = &too_few;
  EXPECT_THROW(write_ply(tmp / "bad.ply", m, bad), Error);
  EXPECT_FALSE(fs::exists(tmp / "bad.ply"));
}

TEST(Ply, WrittenFileReadsTheSameInAssimp) {
  // Peer check: assimp's PLY reader on binfuse's binary output.
  test::TempDir tmp;
  const Mesh m = sample_mesh();
  write_ply(tmp / "m.ply", m);
  const Mesh peer = import_cad(tmp / "m.ply");
  EXPECT_EQ(peer.num_vertices(), m.num_vertices());
  EXPECT_EQ(peer.num_triangles(), m.num_triangles());
  EXPECT_NEAR(peer.surface_area(), m.surface_area(), 1e-6 * m.surface_area());
}

TEST(Ply, CloudRoundTrip) {
  test::TempDir tmp;
  PointCloud c;
  c.points = {{1, 2, 3}, {4, 5, 6}};
  c.attributes["sigma"] = {0.1f, 0.2f};
  write_ply(tmp / "c.ply", c);
  const PointCloud r = read_ply_cloud(tmp / "c.ply");
  EXPECT_EQ(r.points, c.points);
  EXPECT_FALSE(r.has_normals());
  EXPECT_EQ(r.attributes, c.attributes);
  const Mesh as_mesh = read_ply_mesh(tmp / "c.ply");
  EXPECT_EQ(as_mesh.num_triangles(), 0u);
}

TEST(Ply, BadAttributeNamesAreErrorsAndLeaveNoFile) {
  test::TempDir tmp;
  Mesh m = sample_mesh();
  m.vertex_attributes["my sigma"] = m.vertex_attributes["sigma"];
  EXPECT_THROW(write_ply(tmp / "m.ply", m), Error);
  m = sample_mesh();
  m.vertex_attributes["nx"] = m.vertex_attributes["sigma"];
  EXPECT_THROW(write_ply(tmp / "m.ply", m), Error);
  m = sample_mesh();
  m.vertex_attributes["sigma"].pop_back();  // wrong length
  EXPECT_THROW(write_ply(tmp / "m.ply", m), Error);
  EXPECT_TRUE(fs::is_empty(tmp.path()));
}

TEST(Ply, CorruptFilesAreErrorsNamingTheFile) {
  test::TempDir tmp;
  const std::string good = binary_file(false);
  const auto check = [&](const std::string& name, const std::string& bytes) {
    write_bytes_atomically(tmp / name, bytes);
    expect_error_naming([&] { read_ply_mesh(tmp / name); }, name);
  };
  check("truncated.ply", good.substr(0, good.size() - 5));
  check("cut_header.ply", good.substr(0, 60));
  check("garbage.ply", "\x7f" "ELF\x02\x01\x01 not a ply file at all");
  check("empty.ply", "");
  check("bad_format.ply", "ply\nformat binary_middle_endian 1.0\nelement vertex 0\nend_header\n");
  check("bad_type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n1\n");
  check("no_xyz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n");
  check("huge_count.ply",
        "ply\nformat binary_little_endian 1.0\nelement vertex 999999999999\nproperty float x\n"
        "property float y\nproperty float z\nend_header\n0123456789ab");
  check("bad_index.ply",
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
  check("negative_index.ply",
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n");
  check("word_in_body.ply",
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
        "property float z\nend_header\n0 zero 0\n");
  check("short_ascii.ply",
        "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
        "property float z\nend_header\n0 0 0\n1 1\n");
  EXPECT_THROW(read_ply_mesh(tmp / "missing.ply"), Error);
}

// Nothing crashes: every truncation and many random byte changes of valid files either read or
// give a binfuse::Error (never another exception, never a crash or a read past the buffer).
TEST(Ply, TruncatedAndMutatedFilesNeverCrash) {
  test::TempDir tmp;
  Mesh m = sample_mesh();
  m.vertices.resize(6);
  m.normals.resize(6);
  for (auto& [name, values] : m.vertex_attributes) values.resize(6);
  m.triangles = {{0, 1, 2}, {3, 4, 5}};
  write_ply(tmp / "ascii.ply", m, PlyWriteOptions{false});
  std::vector<std::string> originals = {binary_file(false), binary_file(true),
                                        read_file_bytes(tmp / "ascii.ply", "ply")};
  write_ply(tmp / "bin.ply", m);
  originals.push_back(read_file_bytes(tmp / "bin.ply", "ply"));
  cv::RNG rng(11);
  size_t errors = 0, reads = 0;
  const auto attempt = [&](const std::string& bytes) {
    write_bytes_atomically(tmp / "fuzz.ply", bytes);
    try {
      read_ply_mesh(tmp / "fuzz.ply");
      read_ply_cloud(tmp / "fuzz.ply");
      ++reads;
    } catch (const Error&) {
      ++errors;
    }
  };
  for (const std::string& original : originals) {
    for (size_t n = 0; n < original.size(); ++n) attempt(original.substr(0, n));
    for (int k = 0; k < 300; ++k) {
      std::string bytes = original;
      for (int flips = rng.uniform(1, 4); flips > 0; --flips)
        bytes[static_cast<size_t>(rng.uniform(0, static_cast<int>(bytes.size())))] =
            static_cast<char>(rng.uniform(0, 256));
      attempt(bytes);
    }
  }
  EXPECT_GT(errors, 1000u);
  EXPECT_GT(reads, 10u);  // some mutations only change values
}

}  // namespace
}  // namespace binfuse::io
