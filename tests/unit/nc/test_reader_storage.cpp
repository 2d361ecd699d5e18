// What the reader's fast paths must not change: a program read from its file equals the same
// text read from memory (the file's bytes mapped, or read into uncleared storage; a mapped
// file truncated while read ends the process with an error, not a crash), a file the reader
// refuses is refused as io::read_regular_file refuses it, and the travel check of a TCP block
// (which skips the inverse kinematics where the tip lies well inside the travel) still finds
// every end point beyond it.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "rotsync/io/read_file.hpp"
#include "rotsync/kinematics/catalog.hpp"
#include "rotsync/nc/reader.hpp"

namespace rotsync::nc {
namespace {

namespace fs = std::filesystem;

/// A fresh directory for this test's files, removed at the end.
struct TempDir {
  fs::path dir;
  explicit TempDir(const std::string& name)
      : dir(fs::temp_directory_path() / (name + "-" + std::to_string(::getpid()))) {
    fs::create_directories(dir);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  [[nodiscard]] fs::path write(const std::string& file, const std::string& text) const {
    const fs::path p = dir / file;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
};

void expect_same_points(const Program& a, const Program& b) {
  ASSERT_EQ(a.path.size(), b.path.size());
  for (std::size_t i = 0; i < a.path.size(); ++i) {
    const PathPoint& p = a.path.points[i];
    const PathPoint& q = b.path.points[i];
    EXPECT_EQ(p.tip, q.tip) << i;
    EXPECT_EQ(p.orientation, q.orientation) << i;
    EXPECT_EQ(p.rotary, q.rotary) << i;
    EXPECT_EQ(p.feed_mm_s, q.feed_mm_s) << i;
    EXPECT_EQ(p.source_line, q.source_line) << i;
    EXPECT_EQ(p.block_number, q.block_number) << i;
  }
  EXPECT_EQ(a.header_comments, b.header_comments);
  EXPECT_EQ(a.lines, b.lines);
}

TEST(ReaderStorage, ProgramFromItsFileEqualsTheText) {
  TempDir t("rotsync-reader-storage");
  // Line ends of every kind, no line end at the end, a comment (copied out of the text).
  const std::string text =
      "%\r\n(HEADER)\r\nN10 G21 G90 G94\nN20 G0 X0 Y0 Z0 B0 C0\rN30 G1 X1.5 Y-2 F600\r\n"
      "N40 X2.25 Y-2.5 B1.5 C-3\nN50 X3 M30";
  // And a program large enough to be mapped, its header comment kept after the mapping is
  // gone, its last line without a line end.
  std::string large = "%\n(LARGE HEADER)\nG21 G90 G94\nG0 X0 Y0 Z0 B0 C0\nG1 F600\n";
  for (int i = 1; large.size() < 2 * io::k_map_min_bytes; ++i) {
    large += "X" + std::to_string(i % 100) + "." + std::to_string(i % 7) + " Y" +
             std::to_string(i % 13) + " C" + std::to_string(i % 31) + ".25\n";
  }
  large += "X0.5 M30";
  ReadOptions o;
  o.dialect = Dialect::Fanuc;
  for (const std::string& name : {std::string("p.nc"), std::string("large.nc")}) {
    const std::string& program = name == "p.nc" ? text : large;
    auto from_file = read_program_file(t.write(name, program), o);
    auto from_text = read_program(program, (t.dir / name).string(), o);
    ASSERT_TRUE(from_file.has_value()) << from_file.error().to_string();
    ASSERT_TRUE(from_text.has_value()) << from_text.error().to_string();
    if (name == "p.nc") EXPECT_EQ(from_file->path.size(), 5u);
    EXPECT_GT(from_file->path.size(), name == "p.nc" ? 4u : 50000u);
    expect_same_points(*from_file, *from_text);
  }
}

// Lines far shorter than the reader's room for them assumes (8 bytes on average): blank
// lines of every line end between the moves, each move still at its own line.
TEST(ReaderStorage, ShortLinesKeepTheirNumbers) {
  std::string text = "G0 X0 Y0 Z0\n";
  std::vector<int> move_lines;
  int line = 1;
  for (int i = 1; i <= 200; ++i) {
    for (int k = 0; k < 50; ++k, ++line) text += k % 3 == 0 ? "\r\n" : k % 3 == 1 ? "\n" : "\r";
    text += "G1 X" + std::to_string(i) + " F100\n";
    move_lines.push_back(++line);
  }
  ReadOptions o;
  o.dialect = Dialect::Fanuc;
  const auto r = read_program(text, "short.nc", o);
  ASSERT_TRUE(r.has_value()) << r.error().to_string();
  ASSERT_EQ(r->path.size(), 201u);
  EXPECT_EQ(r->lines, static_cast<std::size_t>(line));  // the last line end ends no line more
  for (std::size_t i = 0; i < move_lines.size(); ++i) {
    EXPECT_EQ(r->path.points[i + 1].source_line, move_lines[i]) << i;
    EXPECT_EQ(r->path.points[i + 1].tip.x(), static_cast<double>(i + 1)) << i;
  }
}

TEST(ReaderStorage, BytesOfAFileAreItsText) {
  TempDir t("rotsync-reader-bytes");
  std::string big;
  for (int i = 0; i < 300000; ++i)
    big += "N" + std::to_string(i) + " X" + std::to_string(i % 97) + "\n";
  for (const std::string& text : {std::string(), std::string("G0 X1"), big}) {
    const fs::path p = t.write("b.nc", text);
    auto bytes = io::read_regular_file_bytes(p);
    ASSERT_TRUE(bytes.has_value()) << bytes.error().to_string();
    EXPECT_EQ(bytes->view(), text);
    EXPECT_EQ(bytes->mapped(), text.size() >= io::k_map_min_bytes) << text.size();
    // Moved, the bytes stay where they are (a mapping, or the storage) and stay readable.
    const char* at = bytes->view().data();
    io::FileBytes moved = std::move(*bytes);
    EXPECT_EQ(moved.view().data(), at);
    EXPECT_EQ(moved.view(), text);
    EXPECT_TRUE(bytes->view().empty());
  }
  ASSERT_GE(big.size(), io::k_map_min_bytes);
  // More mappings one after another than the guard has slots, and more alive at once: each
  // slot is given back (every file mapped), and a file beyond the slots is read instead.
  const fs::path p = t.write("big.nc", big);
  for (int i = 0; i < 40; ++i) {
    auto bytes = io::read_regular_file_bytes(p);
    ASSERT_TRUE(bytes.has_value());
    EXPECT_TRUE(bytes->mapped()) << i;
  }
  std::vector<io::FileBytes> alive;
  for (int i = 0; i < 20; ++i) alive.push_back(std::move(io::read_regular_file_bytes(p).value()));
  int mapped = 0;
  for (const io::FileBytes& b : alive) {
    EXPECT_EQ(b.view(), big);
    mapped += b.mapped();
  }
  EXPECT_EQ(mapped, 16);  // the guard's slots
}

// A mapped program truncated while it is read: the read of a page beyond the new end raises
// SIGBUS, which ends the process with the error naming the file, the cleanup function called,
// and the exit status of an I/O error. Another SIGBUS still kills the process as before.
TEST(ReaderStorageDeathTest, TruncatedWhileMappedEndsWithAnError) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  TempDir t("rotsync-reader-truncated");
  const fs::path p = t.write("cut.nc", std::string(8 * io::k_map_min_bytes, 'X'));
  const auto cut_and_read = [&] {
    auto bytes = io::read_regular_file_bytes(p);
    if (!bytes || !bytes->mapped()) std::_Exit(50);
    io::on_input_truncated([]() noexcept { (void)!::write(2, "cleanup called\n", 15); });
    fs::resize_file(p, 0);
    volatile char c = bytes->view()[4 * io::k_map_min_bytes];  // SIGBUS
    (void)c;
    std::_Exit(51);
  };
  EXPECT_EXIT(cut_and_read(), ::testing::ExitedWithCode(exit_status(ErrorCode::Io)),
              "rotsync: error: cannot read '[^']*cut\\.nc': it was truncated while being "
              "read\ncleanup called");
  const auto other = [&] {
    auto bytes = io::read_regular_file_bytes(p);
    std::raise(SIGBUS);
    std::_Exit(52);
  };
  // (Killed by SIGBUS; under a sanitizer, its report and exit, the handler there was before.)
  const auto as_before = [](int status) {
    return (WIFSIGNALED(status) && WTERMSIG(status) == SIGBUS) ||
           (WIFEXITED(status) && WEXITSTATUS(status) != exit_status(ErrorCode::Io));
  };
  EXPECT_EXIT(other(), as_before, "");
}

TEST(ReaderStorage, RefusedAsReadRegularFileRefuses) {
  TempDir t("rotsync-reader-refused");
  const fs::path big = t.write("big.nc", std::string(5000, 'X'));
  const fs::path cases[] = {t.dir, t.dir / "missing.nc"};
  for (const fs::path& p : cases) {
    const auto want = io::read_regular_file(p);
    ASSERT_FALSE(want.has_value());
    const auto got = read_program_file(p, ReadOptions{});
    ASSERT_FALSE(got.has_value());
    EXPECT_EQ(got.error().to_string(), want.error().to_string());
    EXPECT_EQ(io::read_regular_file_bytes(p).error().to_string(), want.error().to_string());
  }
  // Over the cap: the same message as the string reader's.
  EXPECT_EQ(io::read_regular_file_bytes(big, 4096).error().to_string(),
            io::read_regular_file(big, 4096).error().to_string());
}

/// The paper's machine with Z travel [zlo, zhi].
kinematics::Machine with_z_travel(double zlo, double zhi) {
  kinematics::Machine m = kinematics::builtin_machine("paper-bc").value();
  m.linear[2].min_mm = zlo;
  m.linear[2].max_mm = zhi;
  return m;
}

Result<Program> read_tcp(const std::string& moves, const kinematics::Machine& m) {
  ReadOptions o;
  o.dialect = Dialect::Fanuc;
  o.machine = m;
  return read_program("G21 G90 G94\nG43.4 H0\nG0 X0 Y0 Z-50 B0 C0\n" + moves, "t.nc", o);
}

/// The program fails at line 4 with `what` ("beyond its travel") in the message.
void expect_refused(const Result<Program>& r, const std::string& what) {
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().where.line, 4);
  EXPECT_NE(r.error().message.find(what), std::string::npos) << r.error().message;
}

TEST(ReaderStorage, TravelOfTcpBlocksStillChecked) {
  // Z travel [-300, -10] leaves out 0: no tip lies within its inner radius.
  const kinematics::Machine low = with_z_travel(-300.0, -10.0);
  EXPECT_TRUE(read_tcp("G1 X5 Y5 Z-20 F600\n", low).has_value());
  expect_refused(read_tcp("G1 X5 Y5 Z0 F600\n", low), "beyond its travel");
  // Z travel [-200, 500]: the block 450 mm up stays inside at B 0, leaves it tilted by 90°
  // (the table turns the tip's height into X on paper-bc, whose X travel is ±300 mm; B ±120°).
  const kinematics::Machine paper = with_z_travel(-200.0, 500.0);
  EXPECT_TRUE(read_tcp("G1 Z450 F600\n", paper).has_value());
  expect_refused(read_tcp("G1 Z450 B90 F600\n", paper), "beyond its travel");
}

TEST(ReaderStorage, TravelBoundCountsTheRotaryCentres) {
  // The C table axis 250 mm off the origin along X (travel X ±300 mm): the tip at the origin
  // reads inside at C 0 (the axes at the tip); at C 180° the table puts X at 2 × 250 mm, beyond.
  kinematics::Machine m = with_z_travel(-200.0, 500.0);
  const int c = m.rotary_index('C');
  ASSERT_GE(c, 0);
  m.rotary[static_cast<std::size_t>(c)].centre = Vec3(250.0, 0.0, 0.0);
  m.linear[0].min_mm = -300.0;
  m.linear[0].max_mm = 300.0;
  EXPECT_TRUE(read_tcp("G1 X1 Y1 F600\n", m).has_value());
  expect_refused(read_tcp("G1 C180 F600\n", m), "X = 500.000 mm beyond its travel");
}

}  // namespace
}  // namespace rotsync::nc
