// Issue 27, "nothing crashes, hangs or lies": the reproducers of the readers that trusted
// their files (C4/C5: directories, devices, FIFOs, huge and sparse files as inputs; C9: a
// crafted .npz), of file names that are not UTF-8 (C6), of the replacement of an earlier
// result tree (H1: any depth, never into a mount point), of output sets (P1/P2: plot and
// machines --write-toml on a full disk) and of two misleading messages; each through the
// CLI binary, with a property test over input file kinds. Expected: exit 0 and a sane
// result, or exit 2 and one located line; never a signal, a hang or nan/inf.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "hostile_fixture.hpp"
#include "rotsync/report/html.hpp"

namespace fs = std::filesystem;

namespace {

using namespace rotsync::test::hostile;  // Outcome, Hostile, snapshot, temporaries, ...

/// Seconds `f` takes.
template <class F>
double seconds(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// A tmpfs of `size` (e.g. "64k") at `mnt`, unmounted (lazily) when the object goes.
struct Tmpfs {
  fs::path mnt;
  bool ok = false;
  Tmpfs(fs::path at, const char* size) : mnt(std::move(at)) {
    fs::create_directories(mnt);
    const std::string opt = std::string("size=") + size;
    ok = ::geteuid() == 0 && ::mount("tmpfs", mnt.c_str(), "tmpfs", 0, opt.c_str()) == 0;
  }
  ~Tmpfs() {
    if (ok) ::umount2(mnt.c_str(), MNT_DETACH);
  }
};

// --- C4/C5: every input file read with a cap, special files refused --------------------------

/// The kinds of file an input may be, each made in `dir` under `name`; the reason the
/// readers give for refusing it ("" for the regular file, which is read).
struct FileKind {
  const char* name;
  const char* reason;
};
/// Longer than any run here takes unless it hangs (ASan's Debug build is ~80x slower).
#if defined(__SANITIZE_ADDRESS__)
constexpr double k_hang_s = 600.0;
#else
constexpr double k_hang_s = 30.0;
#endif

constexpr std::array<FileKind, 5> k_kinds{{{"dir_input", "is a directory"},
                                           {"fifo_input", "is a FIFO"},
                                           {"/dev/zero", "is a character device"},
                                           {"sparse_input", "more than the limit"},
                                           {"missing_input", "No such file or directory"}}};

void make_kinds(const fs::path& dir) {
  fs::create_directories(dir / "dir_input");
  ::mkfifo((dir / "fifo_input").c_str(), 0644);
  // 2 GiB, no block of it written: the size fstat gives is what the reader must refuse.
  std::FILE* f = std::fopen((dir / "sparse_input").c_str(), "wb");
  ASSERT_NE(f, nullptr);
  ASSERT_EQ(::ftruncate(::fileno(f), std::int64_t{2} << 30), 0);
  std::fclose(f);
}

TEST_F(Hostile, SpecialAndHugeInputFilesAreRefusedWithTheReasonInEveryReader) {
  // Was: /dev/zero and a 2 GB sparse file -> bad_alloc after 2 GB; `simulate DIR` asked for
  // 2^63 bytes at once; a FIFO without a writer blocked for ever; a directory as a LinuxCNC
  // program was read as an empty program (exit 0).
  make_kinds(dir_);
  write("p.nc", "G0 X0 Y0 Z0\nG1 X10 F600\nM30\n");
  fs::copy_file(std::string(ROTSYNC_SOURCE_DIR) + "/tests/linuxcnc/xyzbc-trt.ini", at("m.ini"));
  fs::copy_file(std::string(ROTSYNC_SOURCE_DIR) + "/tests/linuxcnc/xyzbc-trt.tbl",
                at("xyzbc-trt.tbl"));
  fs::copy_file(std::string(ROTSYNC_SOURCE_DIR) + "/tests/linuxcnc/xyzbc-trt.hal",
                at("xyzbc-trt.hal"));  // its setp of the kinematics pins are read too
  // Each reader: the command with the input as {} (every kind of file goes there).
  const std::vector<std::string> readers = {
      "simulate {} --out out",
      "simulate {} --control linuxcnc --ini m.ini --out out",
      "simulate p.nc --control linuxcnc --ini {} --out out",
      "reversal --machine {}.toml --out out",
      "analyze {} --polyline 0,0,0;1,0,0 --out out",
      "surface {} --format rows --out out",
      "identify --summary {} --out out",
      "report {}",
      "plot {}",
  };
  int cases = 0;
  for (const std::string& cmd : readers) {
    for (const FileKind& k : k_kinds) {
      std::string args = cmd;
      std::string name = k.name;
      // --machine takes NAME.toml files only: the special files get the suffix by a link.
      if (cmd.find("--machine") != std::string::npos) {
        if (name[0] == '/') continue;
        fs::create_symlink(dir_ / name, dir_ / (name + ".toml"));
      }
      args.replace(args.find("{}"), 2, name);
      SCOPED_TRACE(args);
      Outcome r;
      const double s = seconds([&] { r = run(args); });
      ++cases;
      EXPECT_EQ(r.signal, 0) << r.err;
      EXPECT_EQ(r.status, 2) << r.err;
      EXPECT_LT(s, 10.0) << "took " << s << " s";
      // `plot DIR` and `report DIR` read DIR/summary.json: a directory is refused for that.
      const bool dir_command = cmd.starts_with("report") || cmd.starts_with("plot");
      if (!dir_command) EXPECT_NE(r.err.find(k.reason), std::string::npos) << r.err;
      EXPECT_FALSE(has_nonfinite(r.err)) << r.err;
      EXPECT_FALSE(fs::exists(at("out")));
      if (cmd.find("--machine") != std::string::npos) fs::remove(dir_ / (name + ".toml"));
    }
  }
  EXPECT_GE(cases, 40);
}

TEST_F(Hostile, FifoInputIsRefusedWithoutWaitingForAWriter) {
  ASSERT_EQ(::mkfifo(at("p.nc").c_str(), 0644), 0);
  Outcome r;
  const double s = seconds([&] { r = run("simulate p.nc --out out"); });
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("cannot read 'p.nc': is a FIFO (named pipe), not a regular file"),
            std::string::npos)
      << r.err;
  EXPECT_LT(s, 5.0);
}

// --- C9: a crafted .npz --------------------------------------------------------------------

/// A zip archive of stored entries written byte by byte (the format of PKWARE's APPNOTE:
/// local headers, data, central directory, end record), with the uncompressed size each
/// entry's headers claim given apart from its data, as a crafted file would.
struct ZipEntry {
  std::string name, data;
  std::uint32_t claimed_size;
};

std::uint32_t crc32_of(const std::string& s) {
  std::uint32_t c = 0xffffffffu;
  for (unsigned char b : s) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return ~c;
}

void put16(std::string& o, unsigned v) {
  o += static_cast<char>(v & 0xff);
  o += static_cast<char>((v >> 8) & 0xff);
}
void put32(std::string& o, std::uint32_t v) {
  put16(o, v & 0xffff);
  put16(o, v >> 16);
}

std::string stored_zip(const std::vector<ZipEntry>& entries) {
  std::string out, central;
  for (const ZipEntry& e : entries) {
    const auto offset = static_cast<std::uint32_t>(out.size());
    const std::uint32_t crc = crc32_of(e.data);
    auto header = [&](std::string& o, bool central_entry) {
      put32(o, central_entry ? 0x02014b50u : 0x04034b50u);
      if (central_entry) put16(o, 20);  // made by
      put16(o, 20);                     // version needed
      put16(o, 0);                      // flags
      put16(o, 0);                      // stored
      put16(o, 0);                      // time
      put16(o, 0x21);                   // date 1980-01-01
      put32(o, crc);
      put32(o, static_cast<std::uint32_t>(e.data.size()));  // compressed size: the real one
      put32(o, e.claimed_size);                             // uncompressed size: claimed
      put16(o, static_cast<unsigned>(e.name.size()));
      put16(o, 0);  // extra
      if (central_entry) {
        put16(o, 0);  // comment
        put16(o, 0);  // disk
        put16(o, 0);  // internal attributes
        put32(o, 0);  // external attributes
        put32(o, offset);
      }
      o += e.name;
    };
    header(out, false);
    out += e.data;
    header(central, true);
  }
  const auto cd_offset = static_cast<std::uint32_t>(out.size());
  out += central;
  put32(out, 0x06054b50u);
  put16(out, 0);
  put16(out, 0);
  put16(out, static_cast<unsigned>(entries.size()));
  put16(out, static_cast<unsigned>(entries.size()));
  put32(out, static_cast<std::uint32_t>(central.size()));
  put32(out, cd_offset);
  put16(out, 0);
  return out;
}

/// An .npy (format 1.0) with the header dict `dict` and `body` after it.
std::string npy(const std::string& dict, const std::string& body) {
  std::string d = dict;
  while ((10 + d.size() + 1) % 64 != 0) d += ' ';
  d += '\n';
  std::string h = "\x93NUMPY";
  h += '\x01';
  h += '\x00';
  put16(h, static_cast<unsigned>(d.size()));
  return h + d + body;
}

TEST_F(Hostile, CraftedNpzIsRefusedBeforeItsClaimedSizeIsAllocated) {
  // Was: an entry claiming 4 GB was allocated whole; a shape of 20 digits overflowed the
  // row count (and its byte count) and passed the size check.
  const std::string doubles(16, '\0');  // two float64 zeros
  const std::string good =
      npy("{'descr': '<f8', 'fortran_order': False, 'shape': (2,), }", doubles);
  const std::vector<std::pair<std::string, std::vector<ZipEntry>>> cases = {
      {"claims 4294967280 bytes", {{"t_s.npy", good, 0xfffffff0u}}},
      // Claiming less than a stored entry holds: read as claimed, then its CRC fails.
      {"truncated or corrupt (CRC)", {{"t_s.npy", good, 8}}},
      {"is too large",
       {{"t_s.npy",
         npy("{'descr': '<f8', 'fortran_order': False, 'shape': (2305843009213693953,), }",
             doubles),
         0}}},
      {"does not match the shape",
       {{"t_s.npy", npy("{'descr': '<f8', 'fortran_order': False, 'shape': (3,), }", doubles), 0}}},
  };
  fs::create_directories(at("res"));
  std::ofstream(at("res/summary.json")) << R"([{"scheme": "mcs", "series_npz": "s.npz"}])";
  for (auto [needle, entries] : cases) {
    SCOPED_TRACE(needle);
    for (auto& e : entries) {
      if (e.claimed_size == 0) e.claimed_size = static_cast<std::uint32_t>(e.data.size());
    }
    std::ofstream(at("res/s.npz"), std::ios::binary) << stored_zip(entries);
    const Outcome r = run("plot res");
    EXPECT_EQ(r.signal, 0);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("s.npz: entry 't_s.npy': "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  }
  // The same writer with the true sizes is read (the crafted cases fail for their claims).
  std::ofstream(at("res/s.npz"), std::ios::binary)
      << stored_zip({{"t_s.npy", good, static_cast<std::uint32_t>(good.size())}});
  const Outcome ok = run("plot res");
  EXPECT_EQ(ok.signal, 0);
  EXPECT_EQ(ok.err.find("s.npz"), std::string::npos) << ok.err;
}

// --- C6: file names that are not UTF-8 -------------------------------------------------------

TEST_F(Hostile, NonUtf8FileNamesAreWrittenToJsonAsReplacementCharacters) {
  // Was: nlohmann's type_error 316, an abort, in every command that writes a file name to
  // its summary.
  const std::string name = "p\xff\xfe.nc";
  write(name, "G0 X0 Y0 Z0\nG1 X10 F600\nM30\n");
  const Outcome r = run("simulate " + name + " --out out");
  ASSERT_EQ(r.signal, 0) << r.err;
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(at("out/summary.json"));
  const nlohmann::json j = nlohmann::json::parse(in);  // valid UTF-8 JSON
  const std::string text = j.dump();
  EXPECT_NE(text.find("p\xef\xbf\xbd\xef\xbf\xbd.nc"), std::string::npos) << text;  // U+FFFD twice
  // The series are named after the program with '_' for such bytes: found again by report.
  EXPECT_TRUE(fs::exists(at("out/simulate_p___mcs.csv")));
  const Outcome rep = run("report out");
  if (rotsync::report::html_report_available()) {
    EXPECT_EQ(rep.status, 0) << rep.err;
  } else {
    // Built without the chart library: refused as such, the file name never the cause.
    EXPECT_EQ(rep.status, 2) << rep.err;
    EXPECT_NE(rep.err.find("chart library"), std::string::npos) << rep.err;
  }
}

// --- H1: replacing an earlier result tree ----------------------------------------------------

TEST_F(Hostile, EarlierResultWithATreeDeeperThanEightIsReplacedAndTheRunEnds) {
  // Was: a loop for ever (with SIGINT and SIGTERM blocked) once the tree was deeper than 8.
  ASSERT_EQ(run("reversal --feed 9180 --scheme mcs --length 10 --out out").status, 0);
  fs::path d = at("out");
  for (int i = 0; i < 60; ++i) {
    d /= "deep";
    fs::create_directories(d);
    std::ofstream(d / "f.txt") << i;
  }
  fs::create_symlink("/", at("out/deep/root_link"));  // a link is removed, never followed
  Outcome r;
  const double s =
      seconds([&] { r = run("reversal --feed 9180 --scheme mcs --length 10 --out out"); });
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_LT(s, 30.0);
  EXPECT_FALSE(fs::exists(at("out/deep")));
  EXPECT_TRUE(fs::exists(at("out/summary.json")));
  EXPECT_TRUE(temporaries(dir_).empty());
}

TEST_F(Hostile, ReplacingAnEarlierResultNeverCrossesIntoAMountedFileSystem) {
  // Was: the mounted file system's files deleted, then a loop for ever.
  ASSERT_EQ(run("reversal --feed 9180 --scheme mcs --length 10 --out out").status, 0);
  fs::create_directories(at("out/sub"));
  Tmpfs mounted(at("out/sub/mnt"), "64k");
  if (!mounted.ok) GTEST_SKIP() << "needs root to mount a tmpfs";
  std::ofstream(mounted.mnt / "keep.txt") << "not rotsync's";
  Outcome r;
  const double s =
      seconds([&] { r = run("reversal --feed 9180 --scheme mcs --length 10 --out out"); });
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_LT(s, 30.0);
  EXPECT_TRUE(fs::exists(at("out/summary.json")));
  EXPECT_FALSE(fs::exists(at("out/sub")));  // the new results hold no trace of it
  // The earlier tree went aside (the exchange), its mount point and what leads to it stay,
  // with the mounted file system's file.
  fs::path kept;
  for (const auto& e : fs::recursive_directory_iterator(dir_)) {
    if (e.path().filename() == "keep.txt") kept = e.path();
  }
  ASSERT_FALSE(kept.empty()) << "the file on the mounted file system was removed";
  EXPECT_EQ(slurp(kept), "not rotsync's");
  ::umount2(kept.parent_path().c_str(), MNT_DETACH);
  mounted.ok = false;
  // The next run removes what is left (nothing mounted now) and ends.
  EXPECT_EQ(run("reversal --feed 9180 --scheme mcs --length 10 --out out").status, 0);
  EXPECT_TRUE(temporaries(dir_).empty());
}

// --- P1/P2: output sets on a full disk ---------------------------------------------------------

TEST_F(Hostile, MachinesWriteTomlOnAFullDiskLeavesNoFile) {
  // Was: 2 of the 3 machine files left.
  Tmpfs small(at("small"), "8k");
  if (!small.ok) GTEST_SKIP() << "needs root to mount a tmpfs";
  const Outcome r = run("machines --write-toml small/m");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(r.err.find("disk full") != std::string::npos ||
              r.err.find("No space left") != std::string::npos)
      << r.err;
  std::vector<std::string> left;
  for (const auto& e : fs::recursive_directory_iterator(small.mnt))
    left.push_back(e.path().string());
  EXPECT_TRUE(left.empty() || (left.size() == 1 && fs::is_directory(small.mnt / "m")))
      << left.size() << " entries left, e.g. " << left.back();
  // With room, all of them.
  ASSERT_EQ(run("machines --write-toml big").status, 0);
  EXPECT_GE(std::distance(fs::directory_iterator(at("big")), fs::directory_iterator()), 3);
}

TEST_F(Hostile, PlotOnAFullDiskLeavesNoNewFigure) {
  // Was: the figures written before the disk filled were left.
  ASSERT_EQ(run("reversal --feed 9180 --scheme mcs --length 10 --out res").status, 0);
  ASSERT_EQ(run("plot res").status, 0);  // on a disk with room: its figures and their size
  std::uintmax_t figures = 0;
  int count = 0;
  for (const auto& e : fs::directory_iterator(at("res"))) {
    const std::string ext = e.path().extension().string();
    if (ext == ".png" || ext == ".svg") {
      figures += fs::file_size(e.path());
      ++count;
      fs::remove(e.path());
    }
  }
  ASSERT_GE(count, 4);
  Tmpfs small(at("small"), "4m");
  if (!small.ok) GTEST_SKIP() << "needs root to mount a tmpfs";
  fs::copy(at("res"), small.mnt / "res", fs::copy_options::recursive);
  const auto before = snapshot(small.mnt / "res");
  // Fill the disk but for half the figures' bytes: some fit, not all.
  const std::uintmax_t free = fs::space(small.mnt).available;
  ASSERT_GT(free, figures / 2);
  std::ofstream(small.mnt / "filler", std::ios::binary) << std::string(free - figures / 2, 'x');
  const Outcome r = run("plot small/res");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(snapshot(small.mnt / "res"), before) << "figures left behind";
  EXPECT_TRUE(temporaries(small.mnt).empty());
}

// --- JSON read back with its types checked -----------------------------------------------

TEST_F(Hostile, IdentifySummaryOfDriftedTypesIsRefusedNotAnAbort) {
  // Was: a "scheme" that is not a string aborted (nlohmann type_error 302). Every field of a
  // run replaced by a value of each other JSON type: exit 2 with a message naming the file.
  const std::vector<std::string> values = {"7", "\"x\"", "null", "true", "[]", "{}", "[1e308]"};
  int cases = 0;
  for (const char* key : {"scheme", "step_mm", "feed_mm_per_min", "omega_deg_per_min", "x0_mm",
                          "plateau_before_mm", "plateau_before_tilt_mm_per_mm"}) {
    for (const std::string& v : values) {
      nlohmann::json rec = {{"scheme", "mcs"},
                            {"step_mm", 0.01},
                            {"feed_mm_per_min", 3060},
                            {"omega_deg_per_min", 2000},
                            {"x0_mm", 121.286}};
      rec[key] = nlohmann::json::parse(v);
      std::ofstream(at("s.json")) << nlohmann::json::array({rec}).dump();
      SCOPED_TRACE(std::string(key) + " = " + v);
      const Outcome r = run("identify --summary s.json");
      ++cases;
      EXPECT_EQ(r.signal, 0) << r.err;
      EXPECT_TRUE(r.status == 0 || r.status == 2) << r.err;
      if (r.status == 2) EXPECT_NE(r.err.find("s.json"), std::string::npos) << r.err;
      EXPECT_FALSE(has_nonfinite(r.out + r.err)) << r.out << r.err;
    }
  }
  EXPECT_EQ(cases, 49);
}

// --- Property: machine limits over 1e-300..1e308 in the MCS and WCS schemes ------------------

TEST_F(Hostile, RandomMachineLimitsGiveExitZeroOrTwoAndNoNanOrInf) {
  // Dynamic limits of a machine file (velocity, acceleration, jerk of the axes) drawn
  // log-uniformly over 1e-300..1e308: the loads, the feed limit and the feed search of the
  // MCS and WCS schemes see them. Each run ends within its time with exit 0 and finite
  // results, or exit 2 and one line.
  std::ifstream base_in(std::string(ROTSYNC_SOURCE_DIR) + "/machines/paper-bc.toml");
  std::stringstream base;
  base << base_in.rdbuf();
  ASSERT_FALSE(base.str().empty());
  const std::regex limit(R"((max_(velocity|accel|jerk)_[a-z_0-9]+ = )[0-9.e+-]+)");
  std::mt19937 rng(27);
  std::uniform_real_distribution<double> logu(-300.0, 308.0);
  int runs = 0, ok = 0;
  for (int trial = 0; trial < 8; ++trial) {
    // Two of the 15 limits drawn (one above 1e9 is a located refusal of the machine file;
    // all 15 at once would nearly always be refused there).
    const unsigned pick1 = rng() % 15, pick2 = rng() % 15;
    std::string toml;
    std::string rest = base.str();
    std::smatch m;
    for (unsigned k = 0; std::regex_search(rest, m, limit); ++k) {
      char v[40];
      std::snprintf(v, sizeof v, "%.17g", std::pow(10.0, logu(rng)));
      toml += m.prefix().str() + (k == pick1 || k == pick2 ? m[1].str() + v : m[0].str());
      rest = m.suffix().str();
    }
    toml += rest;
    write("m.toml", toml);
    for (const char* cmd :
         {"reversal --machine m.toml --scheme both --length 10 --feed 9180 --out out",
          "singularity --machine m.toml --scheme both --out out"}) {
      SCOPED_TRACE(std::string(cmd) + "\n" + toml);
      fs::remove_all(at("out"));
      Outcome r;
      const double s = seconds([&] { r = run(cmd); });
      ++runs;
      EXPECT_EQ(r.signal, 0) << r.err;
      EXPECT_TRUE(r.status == 0 || r.status == 2) << r.status << ": " << r.err;
      EXPECT_LT(s, k_hang_s);  // a hang, not a timing: the bound is generous
      EXPECT_FALSE(has_nonfinite(r.out + r.err)) << r.out << r.err;
      if (r.status == 0) {
        ++ok;
        EXPECT_FALSE(has_nonfinite(slurp(at("out/summary.json"))));
      } else {
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
      }
    }
  }
  std::printf("machine limits: %d runs, %d exit 0, %d refused\n", runs, ok, runs - ok);
}

// --- Messages ------------------------------------------------------------------------------------

TEST_F(Hostile, DocumentedMaximaOfAngleOptionsAreAccepted) {
  // Was: `--rotary-tolerance 11.46` (the help's maximum) refused by "must be in [0, 0.2] rad
  // = [0, 11.46] deg (got 0.200015 rad = 11.46 deg)".
  EXPECT_EQ(run("reversal --scheme planned --length 20 --rotary-tolerance 11.46 --out o1").status,
            0);
  write("p.nc", "G0 X0 Y0 Z0\nG1 X10 F600\nM30\n");
  EXPECT_EQ(run("simulate p.nc --pole-tol 11.46 --out o2").status, 0);
  refused("simulate p.nc --pole-tol 11.47 --out out",
          {"--pole-tol", "[0, 11.46] deg", "= 11.47 deg"});
  // Just above it: refused, the message agreeing with itself.
  refused("reversal --scheme planned --length 20 --rotary-tolerance 11.47 --out out",
          {"--rotary-tolerance", "[0, 11.46] deg", "= 11.47 deg"});
  // Was: the documented minimum of --fir-scales refused naming no option (the paper's
  // chain times 0.01 has a stage shorter than the cycle).
  refused("tradeoff --fir-scales 0.01 --out out",
          {"--fir-scales: mcs with time constants x0.01: ", "shorter than the cycle"});
}

}  // namespace
