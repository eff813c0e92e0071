// generate_malformed OUTDIR: writes a fixed set of malformed input files, one per way a reader
// can be fed bad input, plus OUTDIR/manifest.txt listing their names one per line (followed by
// a tab and the subcommand that reads the file when it is not `info`: `map` for OctoMap .bt
// trees, `solve` for tour instances). Every file must make that command exit with code 1 and a
// message naming the file and the problem.
// The output is deterministic: the only randomness is splitmix64 with fixed seeds.

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace {

namespace fs = std::filesystem;

// ---- deterministic randomness ------------------------------------------------------------

struct SplitMix64 {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  std::uint8_t byte() { return static_cast<std::uint8_t>(next() >> 56); }
};

std::string random_bytes(std::uint64_t seed, std::size_t n) {
  SplitMix64 rng{seed};
  std::string out(n, '\0');
  for (auto& c : out) c = static_cast<char>(rng.byte());
  return out;
}

// ---- byte helpers (little-endian unless named otherwise) ---------------------------------

template <class T>
void put(std::string& b, T v) {
  char raw[sizeof(T)];
  std::memcpy(raw, &v, sizeof(T));
  b.append(raw, sizeof(T));
}

template <class T>
void put_at(std::string& b, std::size_t off, T v) {
  std::memcpy(b.data() + off, &v, sizeof(T));
}

void put_be_float(std::string& b, float v) {
  std::uint32_t u;
  std::memcpy(&u, &v, 4);
  for (int s = 24; s >= 0; s -= 8) b.push_back(static_cast<char>((u >> s) & 0xFFu));
}

/// n records of float32 x y z (the points 1..n along a diagonal, all finite and non-zero).
std::string xyz_floats(std::size_t n) {
  std::string b;
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) put(b, static_cast<float>(i + 1) + 0.5f * static_cast<float>(a));
  return b;
}

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

// ---- the output folder -------------------------------------------------------------------

class Writer {
 public:
  explicit Writer(fs::path dir) : dir_(std::move(dir)) {}

  /// `command`: the scantour subcommand that reads the file, with options before the file
  /// (info: point clouds; map: OctoMap .bt trees; solve: tour instances). The manifest lists it
  /// after a tab unless it is plain info.
  void file(const std::string& name, const std::string& bytes,
            const std::string& command = "info") {
    for (const auto& n : names_)
      if (n == name) throw std::runtime_error("duplicate file name " + name);
    std::ofstream out(dir_ / name, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw std::runtime_error("cannot write " + (dir_ / name).string());
    names_.push_back(name);
    commands_.push_back(command);
  }

  void manifest() const {
    std::ofstream out(dir_ / "manifest.txt", std::ios::trunc);
    for (std::size_t i = 0; i < names_.size(); ++i)
      out << names_[i] << (commands_[i] == "info" ? "" : "\t" + commands_[i]) << "\n";
    if (!out) throw std::runtime_error("cannot write the manifest");
  }

  std::size_t size() const { return names_.size(); }

 private:
  fs::path dir_;
  std::vector<std::string> names_;
  std::vector<std::string> commands_;
};

// ---- PCD -------------------------------------------------------------------------------

struct Pcd {
  std::string fields = "x y z";
  std::string size = "4 4 4";
  std::string type = "F F F";
  std::string count = "1 1 1";
  std::string width = "3";
  std::string height = "1";
  std::string points = "3";
  std::string data = "ascii";

  std::string header() const {
    std::string h = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n";
    if (!fields.empty()) h += "FIELDS " + fields + "\n";
    if (!size.empty()) h += "SIZE " + size + "\n";
    if (!type.empty()) h += "TYPE " + type + "\n";
    if (!count.empty()) h += "COUNT " + count + "\n";
    if (!width.empty()) h += "WIDTH " + width + "\n";
    if (!height.empty()) h += "HEIGHT " + height + "\n";
    h += "VIEWPOINT 0 0 0 1 0 0 0\n";
    if (!points.empty()) h += "POINTS " + points + "\n";
    h += "DATA " + data + "\n";
    return h;
  }
};

const char* kThreeRows = "1.0 2.0 3.0\n4.0 5.0 6.0\n7.0 8.0 9.0\n";

void pcd_files(Writer& w) {
  {  // FIELDS missing, everything else in place
    Pcd p;
    p.fields.clear();
    w.file("pcd_missing_fields.pcd", p.header() + kThreeRows);
  }
  {
    Pcd p;
    p.size = "4 4";
    w.file("pcd_size_values_2_for_3_fields.pcd", p.header() + kThreeRows);
  }
  {
    Pcd p;
    p.type = "F F";
    w.file("pcd_type_values_2_for_3_fields.pcd", p.header() + kThreeRows);
  }
  {
    Pcd p;
    p.count = "1 1 1 1";
    w.file("pcd_count_values_4_for_3_fields.pcd", p.header() + kThreeRows);
  }
  {
    Pcd p;
    p.count = "1 0 1";
    w.file("pcd_count_0.pcd", p.header() + kThreeRows);
  }
  {
    Pcd p;
    p.type = "F X F";
    w.file("pcd_type_X.pcd", p.header() + kThreeRows);
  }
  {
    Pcd p;
    p.size = "4 3 4";
    w.file("pcd_size_3.pcd", p.header() + kThreeRows);
  }
  {
    Pcd p;
    p.size = "8 8 8";
    p.type = "I I I";
    w.file("pcd_int_size_8.pcd", p.header() + "1 2 3\n4 5 6\n7 8 9\n");
  }
  {
    Pcd p;
    p.width = "0";
    p.points = "0";
    w.file("pcd_points_0.pcd", p.header());
  }
  {
    Pcd p;
    p.width = "0";
    p.points = "0";
    p.data = "binary";
    w.file("pcd_points_0_binary.pcd", p.header());
  }
  {
    Pcd p;
    p.width = "4294967295";
    p.points = "4294967295";
    p.data = "binary";
    w.file("pcd_points_0xffffffff.pcd", p.header() + xyz_floats(3));
  }
  {
    Pcd p;
    p.width = "4294967295";
    p.points = "4294967295";
    w.file("pcd_points_0xffffffff_ascii.pcd", p.header() + kThreeRows);
  }
  {
    Pcd p;
    p.width = "4294967295";
    p.points = "4294967295";
    p.data = "binary_compressed";
    std::string b = p.header();
    put<std::uint32_t>(b, 36);
    put<std::uint32_t>(b, 0xFFFFFFFFu);
    b += xyz_floats(3);
    w.file("pcd_points_0xffffffff_compressed.pcd", b);
  }
  {
    Pcd p;
    p.points = "-1";
    w.file("pcd_points_negative.pcd", p.header() + kThreeRows);
  }
  {
    Pcd p;
    p.width = "abc";
    w.file("pcd_width_not_a_number.pcd", p.header() + kThreeRows);
  }
  {
    Pcd p;
    p.width = "3";
    p.height = "2";
    p.points = "5";
    w.file("pcd_width_x_height_ne_points.pcd", p.header() + kThreeRows + kThreeRows);
  }
  {
    Pcd p;
    p.width = "4294967296";
    p.height = "4294967296";
    p.points = "0";
    w.file("pcd_width_x_height_overflows_64bit.pcd", p.header() + kThreeRows);
  }
  {  // 2^16 x 2^16 wraps to 0 in 32 bits; the data holds 3 points
    Pcd p;
    p.width = "65536";
    p.height = "65536";
    p.points = "4294967296";
    p.data = "binary";
    w.file("pcd_width_x_height_2pow32.pcd", p.header() + xyz_floats(3));
  }
  {
    Pcd p;
    p.height.clear();
    w.file("pcd_no_height.pcd", p.header() + kThreeRows);
  }
  {
    Pcd p;
    p.width = "4";
    p.points = "4";
    p.data = "binary";
    std::string body = xyz_floats(4);
    body.pop_back();
    w.file("pcd_binary_short_by_1_byte.pcd", p.header() + body);
  }
  {
    Pcd p;
    p.width = "1000";
    p.points = "1000";
    p.data = "binary";
    w.file("pcd_binary_1000_points_data_for_3.pcd", p.header() + xyz_floats(3));
  }
  {
    Pcd p;
    p.data = "binary";
    w.file("pcd_binary_header_only.pcd", p.header());
  }
  {
    Pcd p;
    p.data = "binary";
    std::string b = p.header();
    b.pop_back();  // the file ends on "DATA binary", no newline
    w.file("pcd_binary_ends_on_data_line.pcd", b);
  }
  {
    Pcd p;
    w.file("pcd_ascii_header_only.pcd", p.header());
  }
  {
    Pcd p;
    std::string b = p.header();
    b.pop_back();
    w.file("pcd_ascii_ends_on_data_line.pcd", b);
  }
  {
    Pcd p;
    p.width = "4";
    p.points = "4";
    p.data = "binary";
    std::string b = p.header();
    b.append(48, '\0');
    w.file("pcd_binary_all_zero_points.pcd", b);
  }
  {
    Pcd p;
    p.width = "4";
    p.points = "4";
    p.data = "binary";
    std::string b = p.header();
    for (int i = 0; i < 12; ++i) put(b, kNaN);
    w.file("pcd_binary_all_nan_points.pcd", b);
  }
  // binary_compressed: two uint32 size words (compressed, uncompressed), then LZF.
  {
    Pcd p;
    p.data = "binary_compressed";
    std::string b = p.header();
    put<std::uint32_t>(b, 0);
    put<std::uint32_t>(b, 0);
    b += random_bytes(11, 36);
    w.file("pcd_compressed_size_words_0.pcd", b);
  }
  {
    Pcd p;
    p.data = "binary_compressed";
    std::string b = p.header();
    put<std::uint32_t>(b, 0);
    put<std::uint32_t>(b, 36);
    b += random_bytes(12, 36);
    w.file("pcd_compressed_csize_0.pcd", b);
  }
  {
    Pcd p;
    p.data = "binary_compressed";
    std::string b = p.header();
    put<std::uint32_t>(b, 1000000);
    put<std::uint32_t>(b, 36);
    b += random_bytes(13, 36);
    w.file("pcd_compressed_csize_exceeds_file.pcd", b);
  }
  {
    Pcd p;
    p.data = "binary_compressed";
    std::string b = p.header();
    put<std::uint32_t>(b, 37);
    put<std::uint32_t>(b, 35);  // 3 points x 12 bytes = 36
    b.push_back(35);            // LZF literal run of 36 bytes
    b += xyz_floats(3);
    w.file("pcd_compressed_usize_wrong.pcd", b);
  }
  {
    Pcd p;
    p.data = "binary_compressed";
    std::string b = p.header();
    put<std::uint32_t>(b, 4);
    w.file("pcd_compressed_size_words_truncated.pcd", b);
  }
  {  // plausible size words; the stream starts with a back-reference before the output start
    Pcd p;
    p.data = "binary_compressed";
    std::string b = p.header();
    std::string lzf = random_bytes(14, 40);
    lzf[0] = static_cast<char>(0xFF);
    lzf[1] = static_cast<char>(0xFF);
    put<std::uint32_t>(b, static_cast<std::uint32_t>(lzf.size()));
    put<std::uint32_t>(b, 36);
    w.file("pcd_compressed_garbage_lzf.pcd", b + lzf);
  }
  {  // a well-formed LZF stream that decompresses to 24 bytes where 36 are promised
    Pcd p;
    p.data = "binary_compressed";
    std::string b = p.header();
    std::string lzf(1, static_cast<char>(23));  // literal run of 24 bytes
    lzf += xyz_floats(2);
    put<std::uint32_t>(b, static_cast<std::uint32_t>(lzf.size()));
    put<std::uint32_t>(b, 36);
    w.file("pcd_compressed_lzf_output_short.pcd", b + lzf);
  }
  {  // a literal run that claims 32 bytes but the stream holds 10
    Pcd p;
    p.data = "binary_compressed";
    std::string b = p.header();
    std::string lzf(1, static_cast<char>(31));
    lzf += random_bytes(15, 10);
    put<std::uint32_t>(b, static_cast<std::uint32_t>(lzf.size()));
    put<std::uint32_t>(b, 36);
    w.file("pcd_compressed_lzf_literal_past_end.pcd", b + lzf);
  }
  {
    Pcd p;
    p.width = "5";
    p.points = "5";
    w.file("pcd_ascii_5_points_3_rows.pcd", p.header() + kThreeRows);
  }
  {
    Pcd p;
    w.file("pcd_ascii_row_with_2_values.pcd", p.header() + "1.0 2.0 3.0\n4.0 5.0\n7.0 8.0 9.0\n");
  }
  {
    Pcd p;
    w.file("pcd_ascii_row_with_4_values.pcd",
           p.header() + "1.0 2.0 3.0\n4.0 5.0 6.0 6.5\n7.0 8.0 9.0\n");
  }
  {
    Pcd p;
    w.file("pcd_ascii_words_not_numbers.pcd",
           p.header() + "1.0 2.0 3.0\none two three\n7.0 8.0 9.0\n");
  }
  {
    Pcd p;
    p.fields = "x y z intensity";
    p.size = "4 4 4 1";
    p.type = "F F F U";
    p.count = "1 1 1 1";
    w.file("pcd_ascii_uint8_300.pcd", p.header() + "1 2 3 10\n4 5 6 300\n7 8 9 20\n");
  }
  {
    Pcd p;
    p.fields = "x y z intensity";
    p.size = "4 4 4 1";
    p.type = "F F F U";
    p.count = "1 1 1 1";
    w.file("pcd_ascii_uint8_negative.pcd", p.header() + "1 2 3 10\n4 5 6 -1\n7 8 9 20\n");
  }
  {
    Pcd p;
    p.fields = "x y z ring";
    p.size = "4 4 4 2";
    p.type = "F F F I";
    p.count = "1 1 1 1";
    w.file("pcd_ascii_int16_fraction.pcd", p.header() + "1 2 3 1\n4 5 6 2.5\n7 8 9 3\n");
  }
  {
    Pcd p;
    w.file("pcd_ascii_all_nan.pcd", p.header() + "nan nan nan\nnan nan nan\nnan nan nan\n");
  }
  {
    Pcd p;
    w.file("pcd_ascii_all_inf.pcd", p.header() + "inf inf inf\n-inf -inf -inf\ninf -inf inf\n");
  }
  {
    Pcd p;
    w.file("pcd_ascii_all_zero.pcd", p.header() + "0 0 0\n0.0 0.0 0.0\n-0 -0 -0\n");
  }
  {  // 100 MB of values per point declared by a 300-byte file
    Pcd p;
    p.fields = "x y z";
    p.size = "4 4 4";
    p.type = "F F F";
    p.count = "1 1 1";
    for (int i = 0; i < 99; ++i) {
      p.fields += " f" + std::to_string(i);
      p.size += " 1";
      p.type += " U";
      p.count += " 1000000";
    }
    w.file("pcd_ascii_99M_values_per_point.pcd", p.header() + kThreeRows);
  }
  {
    Pcd p;
    p.data = "binary_lzma";
    w.file("pcd_data_unknown_kind.pcd", p.header() + kThreeRows);
  }
  {
    Pcd p;
    p.data = "";
    w.file("pcd_data_empty.pcd", p.header() + kThreeRows);
  }
  {
    Pcd p;
    p.fields = "a b c";
    w.file("pcd_no_xyz_fields.pcd", p.header() + kThreeRows);
  }
  {
    Pcd p;
    p.fields = "x y intensity";
    w.file("pcd_no_z_field.pcd", p.header() + kThreeRows);
  }
  {  // PCL keeps only the last of repeated lines, so it would read 2 fields with 3 sizes
    Pcd p;
    p.fields = "x\nFIELDS y z";
    w.file("pcd_fields_line_twice.pcd", p.header() + kThreeRows);
  }
  {
    Pcd p;
    p.size = "4\nSIZE 4 4";
    p.data = "binary";
    w.file("pcd_size_line_twice.pcd", p.header() + xyz_floats(3));
  }
  {
    std::string b = Pcd{}.header();
    const std::string good = "VIEWPOINT 0 0 0 1 0 0 0\n";
    w.file("pcd_viewpoint_2_values.pcd",
           b.replace(b.find(good), good.size(), "VIEWPOINT 0 0\n") + kThreeRows);
  }
  {
    std::string b = Pcd{}.header();
    const std::string good = "VIEWPOINT 0 0 0 1 0 0 0\n";
    w.file("pcd_viewpoint_words.pcd",
           b.replace(b.find(good), good.size(), "VIEWPOINT a b c d e f g\n") + kThreeRows);
  }
  w.file("pcd_truncated_header_mid_line.pcd",
         "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4");
  w.file("pcd_unknown_header_key.pcd",
         "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOLOUR red\n"
         "WIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA ascii\n" +
             std::string(kThreeRows));
  {
    std::string b = "# .PCD v0.7\n";
    for (int i = 0; i < 1000; ++i) b += "# comment " + std::to_string(i) + "\n";
    Pcd p;
    w.file("pcd_no_data_line_in_1000_lines.pcd", b + p.header() + kThreeRows);
  }
}

// ---- PLY -------------------------------------------------------------------------------

std::string ply_header(const std::string& format, const std::string& elements) {
  return "ply\nformat " + format + " 1.0\ncomment scantour malformed-input suite\n" + elements +
         "end_header\n";
}

const char* kVertexXyz = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";

void ply_files(Writer& w) {
  w.file("ply_no_end_header.ply",
         "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
         "property float z\n1 2 3\n4 5 6\n7 8 9\n");
  w.file("ply_truncated_header.ply",
         "ply\nformat binary_little_endian 1.0\nelement vertex 3\nprope");
  w.file("ply_unknown_format.ply", ply_header("binary_middle_endian", kVertexXyz) + xyz_floats(3));
  w.file("ply_version_2.ply",
         "ply\nformat ascii 2.0\n" + std::string(kVertexXyz) + "end_header\n" + kThreeRows);
  w.file("ply_no_format_line.ply", "ply\n" + std::string(kVertexXyz) + "end_header\n" + kThreeRows);
  w.file("ply_first_line_not_ply.ply",
         "plyx\nformat ascii 1.0\n" + std::string(kVertexXyz) + "end_header\n" + kThreeRows);
  w.file("ply_unknown_keyword.ply",
         ply_header("ascii", std::string(kVertexXyz) + "texture wood.png\n") + kThreeRows);
  w.file("ply_vertex_count_0xffffffff.ply",
         ply_header(
             "binary_little_endian",
             "element vertex 4294967295\nproperty float x\nproperty float y\nproperty float z\n") +
             xyz_floats(3));
  w.file("ply_vertex_count_2pow31_minus_1.ply",
         ply_header(
             "binary_little_endian",
             "element vertex 2147483647\nproperty float x\nproperty float y\nproperty float z\n") +
             xyz_floats(3));
  w.file("ply_vertex_count_negative.ply",
         ply_header("ascii",
                    "element vertex -3\nproperty float x\nproperty float y\nproperty float z\n") +
             kThreeRows);
  w.file("ply_vertex_count_0.ply",
         ply_header("binary_little_endian",
                    "element vertex 0\nproperty float x\nproperty float y\nproperty float z\n"));
  w.file("ply_ascii_5_vertices_3_rows.ply",
         ply_header("ascii",
                    "element vertex 5\nproperty float x\nproperty float y\nproperty float z\n") +
             kThreeRows);
  w.file("ply_binary_10_vertices_data_for_3.ply",
         ply_header("binary_little_endian",
                    "element vertex 10\nproperty float x\nproperty float y\nproperty float z\n") +
             xyz_floats(3));
  {
    std::string body = xyz_floats(3);
    body.pop_back();
    w.file("ply_binary_truncated_by_1_byte.ply",
           ply_header("binary_little_endian", kVertexXyz) + body);
  }
  w.file("ply_binary_header_only.ply", ply_header("binary_little_endian", kVertexXyz));
  {
    std::string b;
    for (int i = 0; i < 3; ++i)
      for (int a = 0; a < 3; ++a) put_be_float(b, static_cast<float>(i * 3 + a + 1));
    b.resize(b.size() - 5);
    w.file("ply_big_endian_truncated.ply", ply_header("binary_big_endian", kVertexXyz) + b);
  }
  const std::string face = "element face 2\nproperty list uchar int vertex_indices\n";
  {  // the first face claims 200 indices; 2 follow
    std::string b = xyz_floats(3);
    b.push_back(static_cast<char>(200));
    put<std::int32_t>(b, 0);
    put<std::int32_t>(b, 1);
    w.file("ply_list_count_past_eof.ply",
           ply_header("binary_little_endian", kVertexXyz + face) + b);
  }
  {  // a uint list count of 2^32-1
    std::string b = xyz_floats(3);
    put<std::uint32_t>(b, 0xFFFFFFFFu);
    put<std::int32_t>(b, 0);
    put<std::int32_t>(b, 1);
    put<std::int32_t>(b, 2);
    w.file("ply_list_count_0xffffffff.ply",
           ply_header("binary_little_endian",
                      std::string(kVertexXyz) +
                          "element face 1\nproperty list uint int vertex_indices\n") +
               b);
  }
  {  // face 0 is complete and ends the file; face 1 has not even its count byte
    std::string b = xyz_floats(3);
    b.push_back(3);
    put<std::int32_t>(b, 0);
    put<std::int32_t>(b, 1);
    put<std::int32_t>(b, 2);
    w.file("ply_list_second_record_missing.ply",
           ply_header("binary_little_endian", kVertexXyz + face) + b);
  }
  {  // the same on a big-endian file, with a ushort count: face 1 has one of its two count bytes
    std::string b;
    for (int i = 0; i < 9; ++i) put_be_float(b, static_cast<float>(i + 1));
    b.push_back(0);
    b.push_back(1);
    b.append("\0\0\0\0", 4);
    b.push_back(0);
    w.file("ply_big_endian_list_count_cut.ply",
           ply_header("binary_big_endian",
                      std::string(kVertexXyz) +
                          "element face 2\nproperty list ushort int vertex_indices\n") +
               b);
  }
  w.file("ply_ascii_too_few_values.ply", ply_header("ascii", kVertexXyz) + "1 2 3\n4 5\n7 8 9\n");
  w.file("ply_ascii_too_many_values.ply",
         ply_header("ascii", kVertexXyz) + "1 2 3\n4 5 6 7\n7 8 9\n");
  w.file("ply_ascii_not_numbers.ply", ply_header("ascii", kVertexXyz) + "1 2 3\n4 five 6\n7 8 9\n");
  w.file("ply_ascii_uchar_300.ply",
         ply_header("ascii", std::string(kVertexXyz) + "property uchar red\n") +
             "1 2 3 10\n4 5 6 300\n7 8 9 20\n");
  w.file("ply_ascii_int_fraction.ply",
         ply_header("ascii", "element vertex 3\nproperty int x\nproperty int y\nproperty int z\n") +
             "1 2 3\n4 5.5 6\n7 8 9\n");
  w.file("ply_ascii_list_length_not_a_number.ply",
         ply_header("ascii", kVertexXyz + face) + kThreeRows + "3 0 1 2\nthree 0 1 2\n");
  w.file("ply_ascii_list_too_short.ply",
         ply_header("ascii", kVertexXyz + face) + kThreeRows + "3 0 1 2\n4 0 1\n");
  w.file("ply_ascii_all_nan.ply",
         ply_header("ascii", kVertexXyz) + "nan nan nan\nnan nan nan\nnan nan nan\n");
  {
    std::string b;
    for (int i = 0; i < 9; ++i) put(b, kInf);
    w.file("ply_binary_all_inf.ply", ply_header("binary_little_endian", kVertexXyz) + b);
  }
  w.file("ply_binary_all_zero.ply",
         ply_header("binary_little_endian", kVertexXyz) + std::string(36, '\0'));
  w.file("ply_no_vertex_element.ply",
         ply_header("ascii",
                    "element point 3\nproperty float x\nproperty float y\nproperty float z\n") +
             kThreeRows);
  w.file("ply_vertex_without_z.ply",
         ply_header("ascii",
                    "element vertex 3\nproperty float x\nproperty float y\nproperty float w\n") +
             kThreeRows);
  w.file(
      "ply_vertex_x_is_list.ply",
      ply_header(
          "ascii",
          "element vertex 3\nproperty list uchar float x\nproperty float y\nproperty float z\n") +
          "1 1 2 3\n1 4 5 6\n1 7 8 9\n");
  w.file("ply_property_before_element.ply",
         ply_header("ascii",
                    "property float x\nelement vertex 3\nproperty float y\nproperty float z\n") +
             kThreeRows);
  w.file("ply_unknown_property_type.ply",
         ply_header("ascii",
                    "element vertex 3\nproperty float128 x\nproperty float y\nproperty float z\n") +
             kThreeRows);
  w.file("ply_list_count_type_float.ply",
         ply_header(
             "ascii",
             kVertexXyz + std::string("element face 1\nproperty list float int vertex_indices\n")) +
             kThreeRows + "3 0 1 2\n");
  w.file("ply_vertex_element_twice.ply",
         ply_header("binary_little_endian", std::string(kVertexXyz) + kVertexXyz) + xyz_floats(6));
  w.file("ply_property_x_twice.ply",
         ply_header("ascii",
                    "element vertex 3\nproperty float x\nproperty float x\nproperty float y\n"
                    "property float z\n") +
             "1 2 3 4\n4 5 6 7\n7 8 9 1\n");
  w.file("ply_element_without_properties.ply",
         ply_header("binary_little_endian", std::string(kVertexXyz) + "element junk 2147483647\n") +
             xyz_floats(3));
  w.file("ply_malformed_property_line.ply",
         ply_header("ascii",
                    "element vertex 3\nproperty float\nproperty float y\nproperty float z\n") +
             kThreeRows);
}

// ---- text: XYZ / CSV / TXT / PTS / ASC ----------------------------------------------------

void text_files(Writer& w) {
  w.file("xyz_two_columns.xyz", "1.0 2.0\n3.0 4.0\n5.0 6.0\n");
  w.file("xyz_one_column.xyz", "1.5\n2.5\n3.5\n");
  w.file("xyz_ragged_rows.xyz", "1 2 3\n4 5 6 7\n8 9 10\n");
  w.file("csv_ragged_rows.csv", "1,2,3\n4,5\n6,7,8\n");
  w.file("xyz_words_in_middle.xyz", "1 2 3\n4 5 6\nhello big world\n7 8 9\n");
  w.file("txt_word_in_a_row.txt", "1 2 3\n4 five 6\n7 8 9\n");
  w.file("csv_empty_value.csv", "1,2,3\n4,,6\n7,8,9\n");
  w.file("csv_header_without_xyz.csv", "a,b,c\n1,2,3\n4,5,6\n");
  w.file("txt_header_without_z.txt", "x y intensity\n1 2 3\n4 5 6\n");
  w.file("csv_header_only.csv", "x,y,z\n");
  w.file("xyz_second_header_line.xyz", "x y z\n1 2 3\nx y z\n4 5 6\n");
  w.file("pts_count_5_holds_2.pts", "5\n1 2 3 10\n4 5 6 20\n");
  w.file("pts_count_0xffffffff.pts", "4294967295\n1 2 3 10\n4 5 6 20\n");
  w.file("pts_count_only.pts", "3\n");
  w.file("xyz_all_nan.xyz", "nan nan nan\nNaN NaN NaN\nnan nan nan\n");
  w.file("xyz_all_inf.xyz", "inf inf inf\n-inf -inf -inf\ninf inf -inf\n");
  w.file("xyz_overflow_1e999.xyz", "1e999 1e999 1e999\n-1e999 -1e999 -1e999\n");
  w.file("xyz_all_zero.xyz", "0 0 0\n0.0 0.0 0.0\n0 0 0\n");
  w.file("txt_comments_only.txt", "# exported by nothing\n// no points here\n% really\n");
  w.file("txt_nul_bytes.txt", std::string("1 2 3\n4 5\0 6\n7 8 9\n", 18));
  w.file("asc_words_only.asc", "this is not a point cloud\njust prose\n");
  w.file("csv_semicolon_word.csv", "1;2;3\n4;x5;6\n");
}

// ---- KITTI .bin ---------------------------------------------------------------------------

void kitti_files(Writer& w) {
  {
    std::string b;
    for (int i = 0; i < 8; ++i) put(b, static_cast<float>(i + 1));
    b.push_back('\x01');
    w.file("kitti_size_33_not_multiple_of_16.bin", b);
  }
  w.file("kitti_size_15.bin", std::string(15, '\x41'));
  w.file("kitti_all_zero_records.bin", std::string(16 * 64, '\0'));
  {
    std::string b;
    for (int i = 0; i < 64; ++i) {
      for (int a = 0; a < 3; ++a) put(b, kNaN);
      put(b, 0.5f);
    }
    w.file("kitti_all_nan_records.bin", b);
  }
  {
    std::string b;
    for (int i = 0; i < 64; ++i) {
      put(b, kInf);
      put(b, -kInf);
      put(b, kNaN);
      put(b, 0.5f);
    }
    w.file("kitti_all_inf_records.bin", b);
  }
}

// ---- LAS ----------------------------------------------------------------------------------

/// A LAS header of `minor` (2 or 4) with `n` records of point format 0 (20 bytes), and the
/// records themselves: point i at (i+1, i+2, i+3) m with scale 0.01.
std::string las(int minor, std::uint32_t n) {
  const std::uint16_t header = minor >= 4 ? 375 : 227;
  std::string b(header, '\0');
  std::memcpy(b.data(), "LASF", 4);
  b[24] = 1;
  b[25] = static_cast<char>(minor);
  std::memcpy(b.data() + 26, "scantour", 8);
  std::memcpy(b.data() + 58, "generate_malformed", 18);
  put_at<std::uint16_t>(b, 90, 1);
  put_at<std::uint16_t>(b, 92, 2024);
  put_at<std::uint16_t>(b, 94, header);
  put_at<std::uint32_t>(b, 96, header);
  put_at<std::uint32_t>(b, 100, 0);
  b[104] = 0;
  put_at<std::uint16_t>(b, 105, 20);
  put_at<std::uint32_t>(b, 107, n);
  put_at<std::uint32_t>(b, 111, n);
  for (std::size_t a = 0; a < 3; ++a) {
    put_at<double>(b, 131 + 8 * a, 0.01);
    put_at<double>(b, 155 + 8 * a, 0.0);
  }
  put_at<double>(b, 179, static_cast<double>(n) + 1);  // max x, min x, ...
  put_at<double>(b, 187, 1.0);
  put_at<double>(b, 195, static_cast<double>(n) + 2);
  put_at<double>(b, 203, 2.0);
  put_at<double>(b, 211, static_cast<double>(n) + 3);
  put_at<double>(b, 219, 3.0);
  if (minor >= 4) put_at<std::uint64_t>(b, 247, n);
  for (std::uint32_t i = 0; i < n; ++i) {
    std::string rec(20, '\0');
    for (std::size_t a = 0; a < 3; ++a)
      put_at<std::int32_t>(rec, 4 * a, static_cast<std::int32_t>(100 * (i + 1 + a)));
    rec[14] = 0x09;  // return 1 of 1
    rec[15] = 2;     // ground
    b += rec;
  }
  return b;
}

void las_files(Writer& w) {
  w.file("las_truncated_header_100_bytes.las", las(2, 3).substr(0, 100));
  w.file("las_truncated_header_226_bytes.las", las(2, 0).substr(0, 226));
  {
    std::string b = las(2, 3);
    std::memcpy(b.data(), "LASX", 4);
    w.file("las_bad_signature.las", b);
  }
  w.file("las_text_content.las", "x y z\n1 2 3\n");
  {
    std::string b = las(2, 3);
    b[24] = 2;
    b[25] = 0;
    w.file("las_version_2_0.las", b);
  }
  {
    std::string b = las(2, 3);
    b[25] = 5;
    w.file("las_version_1_5.las", b);
  }
  {
    std::string b = las(2, 3);
    put_at<std::uint32_t>(b, 107, 1000);
    w.file("las_record_count_1000_exceeds_file.las", b);
  }
  {
    std::string b = las(2, 3);
    put_at<std::uint32_t>(b, 107, 0xFFFFFFFFu);
    w.file("las_record_count_0xffffffff.las", b);
  }
  {
    std::string b = las(4, 3);
    put_at<std::uint64_t>(b, 247, 0xFFFFFFFFFFFFFFFFull);
    w.file("las14_count64_0xffffffffffffffff.las", b);
  }
  {
    std::string b = las(4, 3);
    put_at<std::uint64_t>(b, 247, 4);
    w.file("las14_count64_one_more_than_data.las", b);
  }
  {
    std::string b = las(2, 3);
    b.resize(b.size() - 1);
    w.file("las_last_record_short_by_1_byte.las", b);
  }
  {
    std::string b = las(2, 3);
    b[104] = 3;  // format 3 needs 34 bytes a record
    w.file("las_record_length_20_for_format_3.las", b);
  }
  {
    std::string b = las(2, 3);
    put_at<std::uint16_t>(b, 105, 0);
    w.file("las_record_length_0.las", b);
  }
  {
    std::string b = las(2, 3);
    put_at<std::uint32_t>(b, 96, 100000);
    w.file("las_offset_to_points_past_end.las", b);
  }
  {
    std::string b = las(2, 3);
    put_at<std::uint32_t>(b, 96, 100);
    w.file("las_offset_to_points_inside_header.las", b);
  }
  {
    std::string b = las(2, 3);
    put_at<std::uint16_t>(b, 94, 100);
    w.file("las_header_size_100.las", b);
  }
  {
    std::string b = las(2, 3);
    put_at<std::uint16_t>(b, 94, 60000);
    w.file("las_header_size_past_end.las", b);
  }
  {
    std::string b = las(2, 3);
    b[104] = 11;
    w.file("las_point_format_11.las", b);
  }
  {
    std::string b = las(2, 3);
    put_at<double>(b, 139, 0.0);
    w.file("las_scale_y_0.las", b);
  }
  {
    std::string b = las(2, 3);
    put_at<double>(b, 147, std::numeric_limits<double>::quiet_NaN());
    w.file("las_scale_z_nan.las", b);
  }
  {
    std::string b = las(2, 3);
    put_at<double>(b, 155, std::numeric_limits<double>::infinity());
    w.file("las_offset_x_inf.las", b);
  }
  {
    std::string b = las(2, 3);
    b[104] = static_cast<char>(0x80 | 3);
    put_at<std::uint16_t>(b, 105, 34);
    w.file("las_laz_flag_bit7.las", b);
  }
  {
    std::string b = las(2, 3);
    b[104] = static_cast<char>(0x40);
    w.file("las_laz_flag_bit6.las", b);
  }
  w.file("las_0_points.las", las(2, 0));
  {
    std::string b = las(2, 4);
    for (std::size_t i = 0; i < 4; ++i) b.replace(227 + 20 * i, 12, std::string(12, '\0'));
    w.file("las_all_points_at_origin.las", b);
  }
}

// ---- LAZ, E57, empty and random files ----------------------------------------------------

void other_files(Writer& w) {
  w.file("laz_with_las_header.laz", las(2, 3));
  w.file("laz_random_bytes.laz", random_bytes(21, 512));
  w.file("e57_signature.e57", "ASTM-E57" + random_bytes(22, 1016));
  w.file("e57_extension_only.e57", random_bytes(23, 512));
  w.file("e57_signature_with_xyz_extension.xyz", "ASTM-E57\n1 2 3\n4 5 6\n");

  const char* kExts[] = {"pcd", "ply", "xyz", "csv", "txt", "pts",
                         "asc", "bin", "las", "laz", "e57"};
  for (const char* ext : kExts) w.file(std::string("empty.") + ext, "");
  w.file("whitespace_only.xyz", "  \n\t\n\r\n");
  w.file("whitespace_only.pcd", "\n\n   \n");
  w.file("whitespace_only.ply", "\n\n");

  // Random bytes: 3 seeds per extension. KITTI files get a size that is not a multiple of 16
  // (otherwise random floats would be a valid, if odd, scan).
  const char* kRandomExts[] = {"pcd", "ply", "xyz", "csv", "txt", "pts", "asc", "bin", "las"};
  std::uint64_t seed = 1000;
  for (const char* ext : kRandomExts) {
    for (int s = 0; s < 3; ++s, ++seed) {
      SplitMix64 rng{seed * 7919};
      std::size_t n = 64 + static_cast<std::size_t>(rng.next() % 4000);
      if (std::string(ext) == "bin" && n % 16 == 0)
        n += 1 + static_cast<std::size_t>(rng.next() % 15);
      w.file("random_seed" + std::to_string(seed) + "." + ext, random_bytes(seed, n));
    }
  }
  // Headers that look right, followed by random bytes where text was expected.
  w.file("pcd_ascii_random_body.pcd", Pcd{}.header() + random_bytes(31, 300));
  w.file("ply_ascii_random_body.ply", ply_header("ascii", kVertexXyz) + random_bytes(32, 300));
  w.file("ply_random_header_tail.ply", "ply\nformat ascii 1.0\n" + random_bytes(33, 300));
}

// ---- readers that must allocate only after the data that justifies it (issue 15) ----------

/// An OctoMap .bt file: the header lines between the signature and "data", then the stream.
std::string bt(const std::string& header_lines, const std::string& stream) {
  return "# Octomap OcTree binary file\n# generate_malformed\n" + header_lines + "data\n" + stream;
}

/// A node stream: a chain of inner nodes (child 0 each) down to `depth`, where child 0 is an
/// occupied leaf: one pruned leaf covering 8^(16 - depth) voxels, in 2 x depth bytes.
std::string bt_chain(int depth) {
  std::string s;
  for (int d = 1; d < depth; ++d) s += std::string("\x03\x00", 2);
  return s + std::string("\x02\x00", 2);
}

void octree_files(Writer& w) {
  auto sized = [](int depth) { return "id OcTree\nsize " + std::to_string(depth + 1) + "\n"; };
  // The root with no children stays an occupied leaf (OctoMap's reader sets every node it
  // reads occupied first): 2^48 voxels from 2 bytes of stream.
  w.file("bt_root_without_children.bt", bt("id OcTree\nsize 1\nres 0.1\n", std::string(2, '\0')),
         "map");
  for (int depth : {1, 4, 7})
    w.file("bt_occupied_leaf_at_depth_" + std::to_string(depth) + ".bt",
           bt(sized(depth) + "res 0.1\n", bt_chain(depth)), "map");
  // A garbled res line and a good one: the old check kept the last, then std::stod threw.
  w.file("bt_res_twice_first_garbled.bt", bt(sized(16) + "res abc\nres 0.1\n", bt_chain(16)),
         "map");
  w.file("bt_res_twice.bt", bt(sized(16) + "res 0.1\nres 0.2\n", bt_chain(16)), "map");
  w.file("bt_res_garbled.bt", bt(sized(16) + "res 0.1x\n", bt_chain(16)), "map");
  w.file("bt_res_two_values.bt", bt(sized(16) + "res 0.1 0.2\n", bt_chain(16)), "map");
  w.file("bt_size_twice.bt", bt(sized(16) + "size 17\nres 0.1\n", bt_chain(16)), "map");
  w.file("bt_size_garbled.bt", bt("id OcTree\nsize 17nodes\nres 0.1\n", bt_chain(16)), "map");
  w.file("bt_id_twice.bt", bt(sized(16) + "id OcTree\nres 0.1\n", bt_chain(16)), "map");
  w.file("bt_data_line_with_text.bt",
         "# Octomap OcTree binary file\nid OcTree\nsize 17\nres 0.1\ndata now\n" + bt_chain(16),
         "map");
}

void instance_files(Writer& w) {
  // DIMENSION far beyond what the file holds: refused before any matrix exists.
  w.file("tsp_dimension_100000_in_93_bytes.tsp",
         "NAME: huge\nTYPE: TSP\nDIMENSION: 100000\nEDGE_WEIGHT_TYPE: EUC_2D\n"
         "NODE_COORD_SECTION\n1 0 0\nEOF\n",
         "solve");
  w.file("tsp_dimension_20000_coords_for_2.tsp",
         "NAME: big\nTYPE: TSP\nDIMENSION: 20000\nEDGE_WEIGHT_TYPE: EUC_2D\n"
         "NODE_COORD_SECTION\n1 0 0\n2 1 1\nEOF\n",
         "solve");
  w.file("atsp_full_matrix_20000_holds_4.atsp",
         "NAME: big\nTYPE: ATSP\nDIMENSION: 20000\nEDGE_WEIGHT_TYPE: EXPLICIT\n"
         "EDGE_WEIGHT_FORMAT: FULL_MATRIX\nEDGE_WEIGHT_SECTION\n0 1\n1 0\nEOF\n",
         "solve");
  w.file("gtsp_dimension_20000_sets_20000.gtsp",
         "NAME: big\nTYPE: GTSP\nDIMENSION: 20000\nGTSP_SETS: 20000\nEDGE_WEIGHT_TYPE: EUC_2D\n"
         "NODE_COORD_SECTION\n1 0 0\n2 1 1\nGTSP_SET_SECTION\n1 1 -1\n2 2 -1\nEOF\n",
         "solve");
  auto coverage = [](const std::string& pois, const std::string& extra) {
    return R"({"format": "scantour-coverage/1", "nodes": [{"x": 0, "y": 0}, {"x": 1, "y": 0}], )"
           R"("pois": )" +
           pois + R"(, "visibility": [[0]])" + extra + "}\n";
  };
  w.file("coverage_pois_minus_1.json", coverage("-1", ""), "solve");
  w.file("coverage_pois_1e13.json", coverage("1e13", ""), "solve");
  w.file("coverage_pois_1.5.json", coverage("1.5", ""), "solve");
  w.file("coverage_pois_2pow40.json", coverage("1099511627776", ""), "solve");
  w.file("coverage_costs_one_row_for_2_nodes.json", coverage("1", R"(, "costs": [[0, 1]])"),
         "solve");
  // From the fuzzer (tests/fuzz): a number beyond a double made nlohmann throw out_of_range.
  w.file("coverage_number_1e400.json", coverage("1", R"(, "costs": [[0, 1e400], [1, 0]])"),
         "solve");
  w.file("coverage_visibility_poi_1.5.json",
         R"({"format": "scantour-coverage/1", "nodes": [{"x": 0, "y": 0}, {"x": 1, "y": 0}], )"
         R"("pois": 2, "visibility": [[1.5]]})"
         "\n",
         "solve");
}

void consistency_files(Writer& w) {
  // PLY header lines PCL acts on. A 250-byte file whose obj_info asks for a 2 x 10^8 cloud.
  const std::string rgb_face = std::string(kVertexXyz) + "property uchar red\n";
  w.file("ply_obj_info_num_cols_200000000.ply",
         ply_header("ascii", "obj_info num_cols 200000000\nobj_info num_rows 1\n" + rgb_face) +
             "1 2 3 10\n4 5 6 20\n7 8 9 30\n");
  w.file("ply_obj_info_num_cols_without_num_rows.ply",
         ply_header("ascii", "obj_info num_cols 3\n" + std::string(kVertexXyz)) + kThreeRows);
  w.file("ply_obj_info_num_rows_not_a_number.ply",
         ply_header("ascii",
                    "obj_info num_cols 3\nobj_info num_rows one\n" + std::string(kVertexXyz)) +
             kThreeRows);
  w.file("ply_alpha_without_rgb.ply",
         ply_header("ascii", std::string(kVertexXyz) + "property uchar alpha\n") +
             "1 2 3 10\n4 5 6 20\n7 8 9 30\n");
  w.file("ply_property_between_red_and_blue.ply",
         ply_header("ascii", std::string(kVertexXyz) +
                                 "property uchar red\nproperty float w\nproperty uchar blue\n") +
             "1 2 3 10 0.5 30\n4 5 6 20 0.5 30\n7 8 9 30 0.5 30\n");
  w.file("ply_blue_without_red.ply",
         ply_header("ascii", std::string(kVertexXyz) + "property uchar blue\n") +
             "1 2 3 10\n4 5 6 20\n7 8 9 30\n");
  {  // a camera whose viewport asks for a 65535 x 65535 cloud; a vertex list makes PCL resize
    std::string b;
    for (int i = 0; i < 3; ++i) {
      for (int a = 0; a < 3; ++a) put(b, static_cast<float>(i + a + 1));
      b.push_back(1);
      put(b, 0.5f);
    }
    put<std::int32_t>(b, 65535);
    put<std::int32_t>(b, 65535);
    w.file(
        "ply_camera_viewport_65535x65535.ply",
        ply_header("binary_little_endian", std::string(kVertexXyz) +
                                               "property list uchar float tex\nelement camera 1\n"
                                               "property int viewportx\nproperty int viewporty\n") +
            b);
  }
  w.file("ply_range_grid_4_cells_for_3_vertices.ply",
         ply_header("ascii", std::string(kVertexXyz) +
                                 "element range_grid 4\nproperty list uchar int vertex_indices\n") +
             kThreeRows + "1 0\n1 1\n0\n1 2\n");
  w.file("ply_vertex_list_lengths_differ.ply",
         ply_header("ascii", std::string(kVertexXyz) + "property list uchar float tex\n") +
             "1 2 3 1 0.5\n4 5 6 2 0.5 0.5\n7 8 9 1 0.5\n");
  // Binary bodies longer than the header says: every record may be shifted.
  w.file("ply_binary_12_bytes_beyond_header.ply",
         ply_header("binary_little_endian", kVertexXyz) + xyz_floats(4));
  {
    Pcd p;
    p.data = "binary";
    w.file("pcd_binary_12_bytes_beyond_header.pcd", p.header() + xyz_floats(4));
  }
  {
    Pcd p;
    w.file("pcd_ascii_rows_beyond_points.pcd", p.header() + kThreeRows + "10 11 12\n");
  }
  // From the fuzzer: a 1e30 m span at a 0.1 m voxel overflowed the voxel count's int64.
  w.file("xyz_span_1e30_voxel_0.1.xyz", "0 0 0\n1e30 0 0\n1 1 1\n", "info --voxel 0.1");
  {
    std::string b;
    for (float v : {1.0f, 1.0f, 1.0f, 0.5f, 3e38f, 0.0f, 0.0f, 0.5f}) put(b, v);
    w.file("kitti_span_3e38_voxel_0.1.bin", b, "info --voxel 0.1");
  }
  // A CR-only text file is read by lines: its second row is short.
  w.file("xyz_cr_only_ragged.xyz", "1 2 3\r4 5\r7 8 9\r");
  {
    std::string b = las(2, 3);
    b.append(20, '\0');
    w.file("las_20_bytes_after_the_points.las", b);
  }
  {
    std::string b = las(4, 3);
    put_at<std::uint32_t>(b, 107, 2);
    w.file("las14_point_counts_disagree.las", b);
  }
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: generate_malformed OUTDIR\n";
    return 2;
  }
  try {
    const fs::path dir = argv[1];
    fs::create_directories(dir);
    Writer w(dir);
    pcd_files(w);
    ply_files(w);
    text_files(w);
    kitti_files(w);
    las_files(w);
    other_files(w);
    octree_files(w);
    instance_files(w);
    consistency_files(w);
    w.manifest();
    std::cout << "generate_malformed: wrote " << w.size() << " files to " << dir.string() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "generate_malformed: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
