// NpzWriter writes the archive itself (no minizip on the writing side): its bytes equal what
// minizip writes for the same columns (stored entries, the fixed date), across block
// boundaries; with the zip64 limit lowered, numpy reads the zip64 records.
#include <gtest/gtest.h>
#include <minizip/zip.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cli_test.hpp"
#include "rotsync/report/npz.hpp"

namespace fs = std::filesystem;
using namespace rotsync;
using rotsync::test::slurp;
using rotsync::test::TempDir;

namespace {

/// numpy's format 1.0 header of a 1-D '<f8' array (numpy/lib/format.py: the dict padded with
/// spaces and a newline so that the data starts at a multiple of 64).
std::string npy_header(std::size_t n) {
  std::string dict =
      "{'descr': '<f8', 'fortran_order': False, 'shape': (" + std::to_string(n) + ",), }";
  while ((10 + dict.size() + 1) % 64 != 0) dict += ' ';
  dict += '\n';
  std::string h = "\x93NUMPY\x01";
  h += '\0';
  h += static_cast<char>(dict.size() & 0xff);
  h += static_cast<char>(dict.size() >> 8);
  return h + dict;
}

/// The archive as minizip writes it (what rotsync wrote before it wrote archives itself).
void minizip_archive(const fs::path& file, const std::vector<std::string>& names,
                     const std::vector<std::vector<double>>& cols) {
  zipFile zf = zipOpen64(file.c_str(), APPEND_STATUS_CREATE);
  ASSERT_NE(zf, nullptr);
  zip_fileinfo info{};
  info.tmz_date.tm_year = 1980;
  info.tmz_date.tm_mday = 1;
  for (std::size_t c = 0; c < names.size(); ++c) {
    const std::string header = npy_header(cols[c].size());
    const std::string entry = names[c] + ".npy";
    ASSERT_EQ(
        zipOpenNewFileInZip64(zf, entry.c_str(), &info, nullptr, 0, nullptr, 0, nullptr, 0, 0, 0),
        ZIP_OK);
    ASSERT_EQ(zipWriteInFileInZip(zf, header.data(), static_cast<unsigned>(header.size())), ZIP_OK);
    if (!cols[c].empty()) {  // (zlib's crc32 of no buffer is 0, whatever came before)
      ASSERT_EQ(zipWriteInFileInZip(zf, cols[c].data(),
                                    static_cast<unsigned>(cols[c].size() * sizeof(double))),
                ZIP_OK);
    }
    ASSERT_EQ(zipCloseFileInZip(zf), ZIP_OK);
  }
  ASSERT_EQ(zipClose(zf, nullptr), ZIP_OK);
}

struct Columns {
  std::vector<std::string> names;
  std::vector<std::vector<double>> cols;
};

Columns random_columns(std::size_t nc, std::size_t rows, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1e3, 1e3);
  Columns c;
  for (std::size_t i = 0; i < nc; ++i) c.names.push_back("col_" + std::to_string(i) + "_mm");
  c.cols.assign(nc, std::vector<double>(rows));
  for (auto& col : c.cols) {
    for (double& v : col) v = u(rng);
  }
  return c;
}

/// The columns through NpzWriter, in row batches of varying size (whole blocks and parts).
void write_npz(const fs::path& file, const Columns& c, std::uint64_t zip64_limit) {
  auto w = report::NpzWriter::open(file, c.names);
  ASSERT_TRUE(w) << w.error().message;
  w->zip64_limit = zip64_limit;
  const std::size_t nc = c.names.size(), rows = c.cols[0].size();
  std::vector<double> batch;
  for (std::size_t r = 0, step = 1; r < rows; r += step, step = step * 3 % 5000 + 1) {
    const std::size_t n = std::min(step, rows - r);
    batch.assign(n * nc, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t k = 0; k < nc; ++k) batch[i * nc + k] = c.cols[k][r + i];
    }
    if (n == 1) {
      w->add_row(batch.data());
    } else {
      w->add_rows(batch.data(), n);
    }
  }
  EXPECT_EQ(w->rows(), rows);
  ASSERT_TRUE(w->commit());
}

}  // namespace

TEST(NpzWriter, BytesEqualMinizipsArchive) {
  const TempDir dir("npz_bytes");
  const fs::path d = dir.path();
  for (std::size_t rows : {std::size_t{0}, std::size_t{1}, std::size_t{4095}, std::size_t{4096},
                           std::size_t{2 * report::NpzWriter::k_block + 77}}) {
    const Columns c = random_columns(5, rows, static_cast<unsigned>(rows) + 1);
    write_npz(d / "ours.npz", c, 0xffffffffULL);
    minizip_archive(d / "minizip.npz", c.names, c.cols);
    ASSERT_EQ(slurp(d / "ours.npz"), slurp(d / "minizip.npz")) << rows << " rows";
  }
}

TEST(NpzWriter, Zip64RecordsReadByNumpy) {
  // Debian's minizip 1.1 unzip (read_npz) reads no zip64 field (it compares the 32-bit fields
  // with a 64-bit -1), so the zip64 records are checked with numpy (Python's zipfile, which
  // checks every CRC): each column equals the raw doubles.
  const std::string py = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  if (std::system((py + " -c 'import numpy' >/dev/null 2>&1").c_str()) != 0) {
    GTEST_SKIP() << "no numpy";
  }
  const TempDir dir("npz_zip64");
  const fs::path d = dir.path();
  Columns one = random_columns(1, 5000, 7);
  one.names[0] = "solo_mm";
  // One entry of 40 128 bytes over a limit of 40 000: zip64 sizes in the local and central
  // headers, the central directory past the limit (zip64 end records).
  write_npz(d / "one.npz", one, 40000);
  const Columns c = random_columns(3, 5000, 9);
  write_npz(d / "z.npz", c, 50000);  // sizes below the limit, the third entry's offset over
  write_npz(d / "all.npz", c, 100);  // every size and every later offset over it
  for (const Columns* cols : {static_cast<const Columns*>(&one), &c}) {
    for (std::size_t k = 0; k < cols->names.size(); ++k) {
      std::ofstream(d / (cols->names[k] + ".bin"), std::ios::binary)
          .write(reinterpret_cast<const char*>(cols->cols[k].data()),
                 static_cast<std::streamsize>(cols->cols[k].size() * sizeof(double)));
    }
  }
  for (const char* f : {"one.npz", "z.npz", "all.npz"}) {
    const std::string keys = f[0] == 'o' ? "['solo_mm']" : "['col_0_mm', 'col_1_mm', 'col_2_mm']";
    const std::string cmd = "cd '" + d.string() + "' && " + py +
                            " -c \"import numpy as np; z = np.load('" + f +
                            "'); assert list(z.keys()) == " + keys +
                            "; assert all((z[k] == np.fromfile(k + '.bin')).all() for k in z)\"";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << f;
  }
  // A flipped byte in the data is caught by the CRC.
  std::string bytes = slurp(d / "z.npz");
  bytes[bytes.size() / 2] ^= 0x55;
  std::ofstream(d / "bad.npz", std::ios::binary) << bytes;
  const std::string bad = "cd '" + d.string() + "' && " + py +
                          " -c \"import numpy as np; z = np.load('bad.npz'); [z[k] for k in z]\" "
                          ">/dev/null 2>&1";
  EXPECT_NE(std::system(bad.c_str()), 0);
}
