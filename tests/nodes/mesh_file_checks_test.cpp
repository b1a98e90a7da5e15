// Malformed mesh and image files: every class of broken file OpenMesh's readers (or the image
// decoders) would hang on, over-allocate for or misread is refused with an InvalidInput that
// names the file. Each load must also return: the suite's timeout catches a hang.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "framework/errors.h"
#include "nodes/io/image_io.h"
#include "nodes/io/mesh_io.h"
#include "tests/fixtures/scratch_dir.h"

namespace patina {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::AnyOf;
using ::testing::HasSubstr;

struct TempDir : fixtures::ScratchDir {
  TempDir() : ScratchDir("bad_files") {}
};

//! The message of the InvalidInput loading throws; a load that succeeds, or throws anything
//! else, fails the test.
std::string refusal(const std::string& path, bool repair = false) {
  LoadMeshOptions o;
  o.repair = repair;
  try {
    read_mesh(path, o);
  } catch (const InvalidInput& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << path << ": expected InvalidInput, got another error: " << e.what();
    return e.what();
  }
  ADD_FAILURE() << path << ": loaded, expected InvalidInput";
  return "";
}

template <class T>
void put(std::string& s, T v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof v);
}

const float kCube[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
const int kCubeF[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                           {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};

std::string ply_header(const std::string& format, long long nv = 8, long long nf = 12) {
  return "ply\nformat " + format + " 1.0\ncomment a cube\nelement vertex " + std::to_string(nv) +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " + std::to_string(nf) +
         "\nproperty list uchar int vertex_indices\nend_header\n";
}
std::string cube_ply_ascii() {
  std::string s = ply_header("ascii");
  for (auto& v : kCube) s += std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) + "\n";
  for (auto& f : kCubeF) s += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) + "\n";
  return s;
}
std::string cube_ply_binary() {
  std::string s = ply_header("binary_little_endian");
  for (auto& v : kCube)
    for (float c : v) put(s, c);
  for (auto& f : kCubeF) {
    s.push_back(char(3));
    for (int i : f) put(s, i);
  }
  return s;
}
std::string cube_off() {
  std::string s = "OFF\n8 12 0\n";
  for (auto& v : kCube) s += std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) + "\n";
  for (auto& f : kCubeF) s += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) + "\n";
  return s;
}
std::string cube_stl_binary() {
  std::string s(80, ' ');
  put(s, std::uint32_t(12));
  for (auto& f : kCubeF) {
    for (float n : {0.f, 0.f, 1.f}) put(s, n);
    for (int i : f)
      for (float c : kCube[i]) put(s, c);
    s += std::string(2, '\0');
  }
  return s;
}

TEST(MalformedMeshFiles, ValidCubesLoad) {
  // the baselines the broken variants below are cut from
  TempDir d;
  for (auto [name, bytes] : {std::pair{"a.ply", cube_ply_ascii()}, {"b.ply", cube_ply_binary()}, {"c.off", cube_off()},
                             {"d.stl", cube_stl_binary()}}) {
    auto m = read_mesh(d.write(name, bytes));
    EXPECT_EQ(m.mesh.n_faces(), 12u) << name;
  }
}

TEST(MalformedMeshFiles, PlyWithoutEndHeader) {
  TempDir d;
  for (const std::string fmt : {"ascii", "binary_little_endian", "binary_big_endian"}) {
    std::string h = ply_header(fmt);
    h = h.substr(0, h.find("end_header"));
    EXPECT_THAT(refusal(d.write("noend.ply", h)), AllOf(HasSubstr("noend.ply"), HasSubstr("never ends"))) << fmt;
    // and followed by data that never says end_header either
    EXPECT_THAT(refusal(d.write("noend2.ply", h + std::string(5000, '\x01'))), HasSubstr("noend2.ply")) << fmt;
    EXPECT_THAT(refusal(d.write("noend3.ply", h + "0 0 0\n1 0 0\n")), HasSubstr("noend3.ply")) << fmt;
  }
}

TEST(MalformedMeshFiles, PlyHeaderCutAnywhere) {
  TempDir d;
  for (const std::string fmt : {"ascii", "binary_little_endian"}) {
    const std::string h = ply_header(fmt);
    for (std::size_t cut = 1; cut < h.size(); ++cut)
      EXPECT_THAT(refusal(d.write("cut.ply", h.substr(0, cut))), HasSubstr("cut.ply")) << fmt << " cut at " << cut;
  }
}

TEST(MalformedMeshFiles, PlyBinaryBodyShorterThanDeclared) {
  TempDir d;
  const std::string full = cube_ply_binary();
  const std::size_t body = ply_header("binary_little_endian").size();
  for (std::size_t cut = body; cut < full.size(); ++cut)
    EXPECT_THAT(refusal(d.write("short.ply", full.substr(0, cut))), AllOf(HasSubstr("short.ply"), HasSubstr("truncated")))
        << "cut at " << cut;
}

TEST(MalformedMeshFiles, PlyAsciiBodyShorterThanDeclared) {
  TempDir d;
  const std::string full = cube_ply_ascii();
  const std::size_t body = ply_header("ascii").size();
  // every cut before the last face's line (a cut inside its last index can still read)
  const std::size_t last_line = full.rfind('\n', full.size() - 2);
  for (std::size_t cut = body; cut < last_line; ++cut)
    EXPECT_THAT(refusal(d.write("short.ply", full.substr(0, cut))), HasSubstr("short.ply")) << "cut at " << cut;
}

TEST(MalformedMeshFiles, PlyCountsBeyondTheFile) {
  TempDir d;
  const std::string bin = cube_ply_binary(), ascii = cube_ply_ascii();
  const std::string bin_body = bin.substr(ply_header("binary_little_endian").size());
  const std::string ascii_body = ascii.substr(ply_header("ascii").size());
  for (auto [nv, nf] : {std::pair{4294967295LL, 12LL}, {8LL, 4294967295LL}, {8LL, 13LL}, {8LL, 11LL}}) {
    const auto mismatch = AnyOf(HasSubstr("truncated"), HasSubstr("does not match the data"));
    auto msg = refusal(d.write("big.ply", ply_header("binary_little_endian", nv, nf) + bin_body));
    EXPECT_THAT(msg, AllOf(HasSubstr("big.ply"), mismatch)) << nv << " " << nf;
    msg = refusal(d.write("bigascii.ply", ply_header("ascii", nv, nf) + ascii_body));
    EXPECT_THAT(msg, AllOf(HasSubstr("bigascii.ply"), mismatch)) << nv << " " << nf;
  }
  // counts off by one the other way still hold in the file: refused as whatever the shifted
  // data then is (here degenerate faces, or a coordinate read as a face size)
  for (auto [nv, nf] : {std::pair{9LL, 12LL}, {7LL, 12LL}}) {
    EXPECT_THAT(refusal(d.write("shift.ply", ply_header("binary_little_endian", nv, nf) + bin_body)), HasSubstr("shift.ply"));
    EXPECT_THAT(refusal(d.write("shift.ply", ply_header("ascii", nv, nf) + ascii_body)), HasSubstr("shift.ply"));
  }
  // a count that is not a 32-bit number, and a face list longer than the file
  EXPECT_THAT(refusal(d.write("neg.ply", ply_header("ascii", -1, 12) + ascii_body)),
              AllOf(HasSubstr("neg.ply"), HasSubstr("line 4"), HasSubstr("'-1'")));
  EXPECT_THAT(refusal(d.write("huge.ply", ply_header("ascii", 99999999999LL, 12) + ascii_body)),
              AllOf(HasSubstr("huge.ply"), HasSubstr("99999999999")));
  std::string longface = bin.substr(0, bin.size() - 13);
  longface += char(255);
  longface += std::string(12, '\0');
  EXPECT_THAT(refusal(d.write("longface.ply", longface)), AllOf(HasSubstr("longface.ply"), HasSubstr("255 values")));
}

TEST(MalformedMeshFiles, PlyLayoutsOpenMeshWouldMisread) {
  TempDir d;
  const std::string body = cube_ply_ascii().substr(ply_header("ascii").size());
  auto with_header = [&](const std::string& from, const std::string& to) {
    std::string h = ply_header("ascii");
    h.replace(h.find(from), from.size(), to);
    return h + body;
  };
  EXPECT_THAT(refusal(d.write("a.ply", with_header("element vertex 8\n", "property float w\nelement vertex 8\n"))),
              AllOf(HasSubstr("a.ply"), HasSubstr("before any 'element'")));
  EXPECT_THAT(refusal(d.write("b.ply", with_header("property float z\n", ""))),
              AllOf(HasSubstr("b.ply"), HasSubstr("named 'z'")));
  EXPECT_THAT(refusal(d.write("c.ply", with_header("property float z\n", "property float z\nproperty list uchar int n\n"))),
              AllOf(HasSubstr("c.ply"), HasSubstr("list property 'n'")));
  EXPECT_THAT(refusal(d.write("e.ply", with_header("list uchar int", "list uint int"))),
              AllOf(HasSubstr("e.ply"), HasSubstr("'uint'")));
  EXPECT_THAT(refusal(d.write("f.ply", with_header("property float x", "property flaot x"))),
              AllOf(HasSubstr("f.ply"), HasSubstr("line 5"), HasSubstr("unknown property type")));
  EXPECT_THAT(refusal(d.write("g.ply", with_header("comment a cube", "bogus a cube"))),
              AllOf(HasSubstr("g.ply"), HasSubstr("'bogus'")));
  // a version the reader cannot read as a number stopped its stream: its header loop spun
  EXPECT_THAT(refusal(d.write("v.ply", with_header("ascii 1.0", "ascii vertex_indic1.0"))),
              AllOf(HasSubstr("v.ply"), HasSubstr("line 2"), HasSubstr("format version")));
  // ... and so did one too large for a float
  EXPECT_THAT(refusal(d.write("w.ply", with_header("ascii 1.0", "ascii 3333333333333333333333333333333333333333331.0"))),
              AllOf(HasSubstr("w.ply"), HasSubstr("line 2"), HasSubstr("not a PLY version")));
  // a value the reader cannot read leaves its stream stuck: named with its line
  std::string s = cube_ply_ascii();
  s.replace(s.find("1.000000"), 8, "1.0.0");
  EXPECT_THAT(refusal(d.write("h.ply", s)), AllOf(HasSubstr("h.ply"), HasSubstr("'1.0.0' is not a number")));
  s = cube_ply_ascii();
  s.replace(s.rfind("3 "), 1, "3.5");
  EXPECT_THAT(refusal(d.write("i.ply", s)), AllOf(HasSubstr("i.ply"), HasSubstr("line 30"), HasSubstr("whole number")));
  s = cube_ply_ascii();
  s.replace(s.find("1.000000"), 8, "1e39");
  EXPECT_THAT(refusal(d.write("j.ply", s)), AllOf(HasSubstr("j.ply"), HasSubstr("too large")));
  // a face texcoord list: OpenMesh reads one value of it and takes the next for a vertex count
  std::string t = with_header("property list uchar int vertex_indices\n",
                              "property list uchar int vertex_indices\nproperty list uchar float texcoord\n");
  t = t.substr(0, t.find("end_header\n") + 11);
  for (auto& v : kCube) t += std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) + "\n";
  for (auto& f : kCubeF)
    t += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) + " 6 0 0 1 0 -1 1\n";
  EXPECT_THAT(refusal(d.write("t.ply", t)), AllOf(HasSubstr("t.ply"), HasSubstr("list property 'texcoord'"), HasSubstr("OBJ")));
  // binary: integer coordinates are not read by OpenMesh's binary reader
  std::string b = cube_ply_binary();
  b.replace(b.find("property float x"), 16, "property int   x");
  EXPECT_THAT(refusal(d.write("k.ply", b)), AllOf(HasSubstr("k.ply"), HasSubstr("'x'")));
}

TEST(MalformedMeshFiles, OffCutAnywhereAndCountsBeyondTheFile) {
  TempDir d;
  const std::string off = cube_off();
  const std::size_t last_line = off.rfind('\n', off.size() - 2);
  for (std::size_t cut = 1; cut < last_line; ++cut)
    EXPECT_THAT(refusal(d.write("cut.off", off.substr(0, cut))), HasSubstr("cut.off")) << "cut at " << cut;
  const std::string body = off.substr(off.find("0\n") + 2);
  for (const std::string counts : {"8 4294967295 0", "4294967295 12 0", "9 12 0", "8 13 0"})
    EXPECT_THAT(refusal(d.write("big.off", "OFF\n" + counts + "\n" + body)), HasSubstr("big.off")) << counts;
  EXPECT_THAT(refusal(d.write("neg.off", "OFF\n8 -1 0\n" + body)), AllOf(HasSubstr("neg.off"), HasSubstr("'-1'")));
  // counts on the first line (OpenMesh skips that line) and comments (OpenMesh stops there)
  EXPECT_THAT(refusal(d.write("oneline.off", "OFF 8 12 0\n" + body)),
              AllOf(HasSubstr("oneline.off"), HasSubstr("second line")));
  EXPECT_THAT(refusal(d.write("comment.off", "OFF\n# cube\n8 12 0\n" + body)),
              AllOf(HasSubstr("comment.off"), HasSubstr("comment")));
  std::string colored = off;
  colored.replace(colored.rfind('\n', colored.size() - 2), 1, " 255 0 0\n");
  EXPECT_THAT(refusal(d.write("facecolor.off", colored)), AllOf(HasSubstr("facecolor.off"), HasSubstr("COFF")));
  // values after the counts: OpenMesh reads them as the first vertex, every later value shifts
  EXPECT_THAT(refusal(d.write("aftercounts.off", "OFF\n8 12 0 1.5\n" + body)),
              AllOf(HasSubstr("aftercounts.off"), HasSubstr("line 2"), HasSubstr("alone on their line")));
  // a face with more vertices than the file holds
  EXPECT_THAT(refusal(d.write("longface.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4000000000 0 1 2\n")),
              AllOf(HasSubstr("longface.off"), HasSubstr("truncated")));
}

TEST(MalformedMeshFiles, OffBinaryShorterThanDeclared) {
  TempDir d;
  std::string b = "OFF BINARY\n";
  put(b, std::uint32_t(8));
  put(b, std::uint32_t(12));
  put(b, std::uint32_t(0));
  for (auto& v : kCube)
    for (float c : v) put(b, c);
  for (auto& f : kCubeF) {
    put(b, std::uint32_t(3));
    for (int i : f) put(b, std::uint32_t(i));
  }
  EXPECT_EQ(read_mesh(d.write("ok.off", b)).mesh.n_faces(), 12u);
  for (std::size_t cut = 11; cut < b.size(); cut += 3)
    EXPECT_THAT(refusal(d.write("short.off", b.substr(0, cut))), HasSubstr("short.off")) << "cut at " << cut;
  std::string big = b;
  const std::uint32_t huge = 0xFFFFFFFFu;
  std::memcpy(big.data() + 11, &huge, 4);
  EXPECT_THAT(refusal(d.write("big.off", big)), AllOf(HasSubstr("big.off"), HasSubstr("4294967295 vertices")));
}

TEST(MalformedMeshFiles, StlBinaryShorterOrLongerThanDeclared) {
  TempDir d;
  const std::string stl = cube_stl_binary();
  for (std::size_t cut = 1; cut < stl.size(); cut += 7)
    EXPECT_THAT(refusal(d.write("short.stl", stl.substr(0, cut))), HasSubstr("short.stl")) << "cut at " << cut;
  std::string big = stl;
  const std::uint32_t huge = 0xFFFFFFFFu;
  std::memcpy(big.data() + 80, &huge, 4);
  EXPECT_THAT(refusal(d.write("big.stl", big)), AllOf(HasSubstr("big.stl"), HasSubstr("4294967295 triangles")));
  EXPECT_THAT(refusal(d.write("tail.stl", stl + "trailing")), AllOf(HasSubstr("tail.stl"), HasSubstr("trailing")));
  // a binary STL whose header starts with "solid" still reads as binary when the sizes agree
  std::string solid = stl;
  solid.replace(0, 5, "solid");
  EXPECT_EQ(read_mesh(d.write("solid.stl", solid)).mesh.n_faces(), 12u);
}

TEST(MalformedMeshFiles, ObjMaterialLibraries) {
  TempDir d;
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n";
  // a material library that is a folder: OpenMesh's reader would read it without end
  fs::create_directories(d.path() / "lib.mtl");
  EXPECT_THAT(refusal(d.write("dir.obj", "mtllib lib.mtl\n" + obj)),
              AllOf(HasSubstr("dir.obj"), HasSubstr("lib.mtl"), HasSubstr("not a regular file")));
  // garbage in the material library: the mesh loads (the texture it names is missing: a warning)
  d.write("junk.mtl", std::string("newmtl\nKd nan inf x\nmap_Kd\n\0\x01\xff map_Kd -o 1 tex.png\n", 40));
  auto loaded = load_mesh_file(d.write("junk.obj", "mtllib junk.mtl\nusemtl x\n" + obj));
  EXPECT_EQ(loaded.mesh.mesh.n_faces(), 1u);
  // a corner without a vertex index made OpenMesh's OBJ reader assert (abort the process)
  EXPECT_THAT(refusal(d.write("novertex.obj", "v 0 0 0\nvt 0 0\nf /1\n")),
              AllOf(HasSubstr("novertex.obj"), HasSubstr("line 3"), HasSubstr("'/1' has no vertex index")));
  EXPECT_THAT(refusal(d.write("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n")),
              AllOf(HasSubstr("zero.obj"), HasSubstr("vertex index 0")));
  // indices far beyond the vertices
  EXPECT_THAT(refusal(d.write("far.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999\n")), HasSubstr("far.obj"));
  EXPECT_THAT(refusal(d.write("far2.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 2147483647\n")),
              AllOf(HasSubstr("far2.obj"), HasSubstr("refers to vertex")));
}

TEST(MalformedMeshFiles, NotARegularFile) {
  TempDir d;
  fs::create_directories(d.path() / "folder.ply");
  EXPECT_THAT(refusal((d.path() / "folder.ply").string()), AllOf(HasSubstr("folder.ply"), HasSubstr("not a regular file")));
  const auto fifo = d.path() / "pipe.obj";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_THAT(refusal(fifo.string()), AllOf(HasSubstr("pipe.obj"), HasSubstr("not a regular file")));
}

// --- images ---------------------------------------------------------------------------------

std::string png_ihdr(std::uint32_t w, std::uint32_t h, int depth = 8, int type = 2) {
  auto be = [](std::uint32_t v) {
    std::string s(4, '\0');
    for (int i = 0; i < 4; ++i) s[i] = char((v >> (24 - 8 * i)) & 0xFF);
    return s;
  };
  std::string s = "\x89PNG\r\n\x1a\n";
  s += be(13) + "IHDR" + be(w) + be(h) + char(depth) + char(type) + std::string(3, '\0') + be(0);
  return s + be(0) + "IDAT" + be(0) + be(0) + "IEND" + be(0);
}

std::string image_refusal(const std::string& path) {
  try {
    load_image(path);
  } catch (const InvalidInput& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << path << ": expected InvalidInput, got " << e.what();
    return e.what();
  }
  ADD_FAILURE() << path << ": loaded, expected InvalidInput";
  return "";
}

TEST(MalformedImages, PngHeaderChecks) {
  TempDir d;
  EXPECT_THAT(image_refusal(d.write("huge.png", png_ihdr(100000, 100000))),
              AllOf(HasSubstr("huge.png"), HasSubstr("100000x100000"), HasSubstr("16384x16384")));
  EXPECT_THAT(image_refusal(d.write("big.png", png_ihdr(8000, 8000))),
              AllOf(HasSubstr("big.png"), HasSubstr("cannot hold")));
  EXPECT_THAT(image_refusal(d.write("zero.png", png_ihdr(0, 5))), AllOf(HasSubstr("zero.png"), HasSubstr("empty")));
  EXPECT_THAT(image_refusal(d.write("depth.png", png_ihdr(4, 4, 7))), AllOf(HasSubstr("depth.png"), HasSubstr("bit depth 7")));
  EXPECT_THAT(image_refusal(d.write("text.png", "not an image at all, just text")),
              AllOf(HasSubstr("text.png"), HasSubstr("not a PNG")));
  EXPECT_THAT(image_refusal(d.write("cut.png", png_ihdr(4, 4).substr(0, 20))), HasSubstr("cut.png"));
}

TEST(MalformedImages, JpegHeaderChecks) {
  TempDir d;
  auto sof = [](int h, int w) {
    std::string s = "\xFF\xD8";
    s += "\xFF\xE0";
    s += std::string("\x00\x10", 2) + "JFIF" + std::string(10, '\0');
    s += "\xFF\xC0";
    s += std::string("\x00\x11\x08", 3);
    s += char(h >> 8);
    s += char(h & 0xFF);
    s += char(w >> 8);
    s += char(w & 0xFF);
    s += std::string("\x03\x01\x22\x00\x02\x11\x01\x03\x11\x01", 10);
    return s + "\xFF\xD9";
  };
  EXPECT_THAT(image_refusal(d.write("big.jpg", sof(60000, 60000))),
              AllOf(HasSubstr("big.jpg"), HasSubstr("60000x60000")));
  EXPECT_THAT(image_refusal(d.write("mid.jpg", sof(4000, 4000))), AllOf(HasSubstr("mid.jpg"), HasSubstr("cannot hold")));
  EXPECT_THAT(image_refusal(d.write("zero.jpg", sof(0, 100))), AllOf(HasSubstr("zero.jpg"), HasSubstr("empty")));
  EXPECT_THAT(image_refusal(d.write("nosof.jpg", std::string("\xFF\xD8\xFF\xDA\x00\x02", 6))),
              AllOf(HasSubstr("nosof.jpg"), HasSubstr("no frame header")));
  EXPECT_THAT(image_refusal(d.write("cut.jpg", std::string("\xFF\xD8\xFF\xE0\x40\x00JFIF", 10))),
              AllOf(HasSubstr("cut.jpg"), HasSubstr("past the end")));
  EXPECT_THAT(image_refusal(d.write("text.jpg", "plain text")), AllOf(HasSubstr("text.jpg"), HasSubstr("not a JPEG")));
}

}  // namespace
}  // namespace patina
