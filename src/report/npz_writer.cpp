// NpzWriter: the .npz archive of a series written as minizip wrote it (stored entries, a
// fixed date, zip64 fields where minizip put them), byte for byte, without minizip's
// byte-by-byte copy: the CRC-32 of each column is taken block by block as the rows are
// spilled (libdeflate's, carry-less multiplication), the npy header's joined to it at the end
// (zlib's crc32_combine), and the spilled blocks go into the archive with copy_file_range.

#include <fcntl.h>
#include <fmt/format.h>
#include <libdeflate.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>

#include "rotsync/report/npz.hpp"

namespace rotsync::report {

static_assert(std::endian::native == std::endian::little,
              "the .npy writer stores the machine's doubles as '<f8'");

namespace {

/// The .npy (format 1.0) header of a 1-D float64 array of `n` values: magic, version,
/// header length, then the dict padded with spaces so the data starts at a multiple of 64.
std::string npy_header(std::size_t n) {
  std::string dict = fmt::format("{{'descr': '<f8', 'fortran_order': False, 'shape': ({},), }}", n);
  const std::size_t total = (10 + dict.size() + 1 + 63) / 64 * 64;
  dict.append(total - 10 - dict.size() - 1, ' ');
  dict += '\n';
  std::string h = "\x93NUMPY";
  h += '\x01';
  h += '\x00';
  h += static_cast<char>(dict.size() & 0xff);
  h += static_cast<char>((dict.size() >> 8) & 0xff);
  return h + dict;
}

std::string errno_text() { return std::strerror(errno); }

/// Little-endian fields of the zip records.
void put16(std::string& s, std::uint64_t v) {
  s += static_cast<char>(v & 0xff);
  s += static_cast<char>((v >> 8) & 0xff);
}
void put32(std::string& s, std::uint64_t v) {
  put16(s, v & 0xffff);
  put16(s, (v >> 16) & 0xffff);
}
void put64(std::string& s, std::uint64_t v) {
  put32(s, v & 0xffffffffULL);
  put32(s, v >> 32);
}

constexpr std::uint32_t k_dos_date = 0x00210000;  // 1980-01-01 00:00: the same bytes every run
constexpr std::uint64_t k_invalid32 = 0xffffffffULL;

/// All of `n` bytes at `p` to `fd`. False on an error.
bool write_all(int fd, const void* p, std::size_t n) {
  const auto* b = static_cast<const char*>(p);
  while (n > 0) {
    const ssize_t w = ::write(fd, b, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    b += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

/// `n` bytes of `in` from `offset` appended to `out`: in the kernel (copy_file_range), or
/// through a buffer where the kernel cannot (a pipe, another file system).
bool copy_range(int in, off_t offset, int out, std::size_t n, std::vector<char>& buf) {
  while (n > 0) {
    const ssize_t c = ::copy_file_range(in, &offset, out, nullptr, n, 0);
    if (c < 0 && errno == EINTR) continue;
    if (c <= 0) break;
    n -= static_cast<std::size_t>(c);
  }
  while (n > 0) {
    const std::size_t want = std::min(n, buf.size());
    const ssize_t r = ::pread(in, buf.data(), want, offset);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0 || !write_all(out, buf.data(), static_cast<std::size_t>(r))) return false;
    offset += r;
    n -= static_cast<std::size_t>(r);
  }
  return true;
}

/// One archive entry's records as minizip 1.1 writes a stored entry (zip.c: the local
/// header with the CRC and sizes filled in, a zip64 extra field when the caller asks for one,
/// which rotsync did for entries of 4 GiB or more; the central header's zip64 fields).
struct Entry {
  std::string name;
  std::uint32_t crc = 0;
  std::uint64_t size = 0, offset = 0;
};

std::string local_header(const Entry& e, std::uint64_t limit) {
  const bool zip64 = e.size >= limit;
  std::string h;
  put32(h, 0x04034b50);
  put16(h, zip64 ? 45 : 20);
  put16(h, 0);  // flags
  put16(h, 0);  // stored
  put32(h, k_dos_date);
  put32(h, e.crc);
  put32(h, zip64 ? k_invalid32 : e.size);
  put32(h, zip64 ? k_invalid32 : e.size);
  put16(h, e.name.size());
  put16(h, zip64 ? 20 : 0);
  h += e.name;
  if (zip64) {
    put16(h, 1);
    put16(h, 16);
    put64(h, e.size);
    put64(h, e.size);
  }
  return h;
}

void central_header(std::string& cd, const Entry& e, std::uint64_t limit) {
  const bool big_size = e.size >= limit, big_offset = e.offset >= limit;
  const std::uint64_t extra = (big_size ? 16 : 0) + (big_offset ? 8 : 0);
  put32(cd, 0x02014b50);
  put16(cd, big_size || big_offset ? 45 : 0);  // made by
  put16(cd, big_size || big_offset ? 45 : 20);
  put16(cd, 0);
  put16(cd, 0);
  put32(cd, k_dos_date);
  put32(cd, e.crc);
  put32(cd, big_size ? k_invalid32 : e.size);
  put32(cd, big_size ? k_invalid32 : e.size);
  put16(cd, e.name.size());
  put16(cd, extra > 0 ? extra + 4 : 0);
  put16(cd, 0);  // comment
  put16(cd, 0);  // disk
  put16(cd, 0);  // internal attributes
  put32(cd, 0);  // external attributes
  put32(cd, big_offset ? k_invalid32 : e.offset);
  cd += e.name;
  if (extra > 0) {
    put16(cd, 1);
    put16(cd, extra);
    if (big_size) {
      put64(cd, e.size);
      put64(cd, e.size);
    }
    if (big_offset) put64(cd, e.offset);
  }
}

/// The central directory's end records (zip64 ones when it starts at 4 GiB or more).
void end_records(std::string& out, std::uint64_t entries, std::uint64_t cd_size,
                 std::uint64_t cd_offset, std::uint64_t limit) {
  if (cd_offset >= limit || entries > 0xffff) {
    const std::uint64_t eocd64 = cd_offset + cd_size;
    put32(out, 0x06064b50);
    put64(out, 44);
    put16(out, 45);
    put16(out, 45);
    put32(out, 0);
    put32(out, 0);
    put64(out, entries);
    put64(out, entries);
    put64(out, cd_size);
    put64(out, cd_offset);
    put32(out, 0x07064b50);
    put32(out, 0);
    put64(out, eocd64);
    put32(out, 1);
  }
  put32(out, 0x06054b50);
  put16(out, 0);
  put16(out, 0);
  put16(out, std::min<std::uint64_t>(entries, 0xffff));
  put16(out, std::min<std::uint64_t>(entries, 0xffff));
  put32(out, cd_size);
  put32(out, cd_offset >= limit ? k_invalid32 : cd_offset);
  put16(out, 0);  // comment
}

}  // namespace

Result<NpzWriter> NpzWriter::open(const std::filesystem::path& file,
                                  std::vector<std::string> columns) {
  if (columns.empty()) return fail(ErrorCode::InvalidArgument, "an .npz needs at least one column");
  auto f = AtomicFile::open(file);
  if (!f) return Unexpected{f.error()};
  NpzWriter w;
  w.file_ = std::move(*f);
  // The spill file sits beside the target (same file system, not RAM) and is unlinked at
  // once, so nothing is left behind whatever happens to the process.
  std::filesystem::path spill = w.file_.temporary();
  spill += ".rows";
  w.spill_ = ::open(spill.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (w.spill_ < 0) {
    return fail(ErrorCode::Io, fmt::format("{}: cannot write: {}", spill.string(), errno_text()));
  }
  ::unlink(spill.c_str());
  w.names_ = std::move(columns);
  w.block_.assign(w.names_.size() * k_block, 0.0);
  w.crc_.assign(w.names_.size(), 0);
  return w;
}

NpzWriter::NpzWriter(NpzWriter&& o) noexcept
    : zip64_limit(o.zip64_limit),
      file_(std::move(o.file_)),
      names_(std::move(o.names_)),
      block_(std::move(o.block_)),
      crc_(std::move(o.crc_)),
      in_block_(o.in_block_),
      full_blocks_(o.full_blocks_),
      rows_(o.rows_),
      spill_(std::exchange(o.spill_, -1)),
      failed_(o.failed_) {}

NpzWriter& NpzWriter::operator=(NpzWriter&& o) noexcept {
  if (this != &o) {
    if (spill_ >= 0) ::close(spill_);
    zip64_limit = o.zip64_limit;
    file_ = std::move(o.file_);
    names_ = std::move(o.names_);
    block_ = std::move(o.block_);
    crc_ = std::move(o.crc_);
    in_block_ = o.in_block_;
    full_blocks_ = o.full_blocks_;
    rows_ = o.rows_;
    spill_ = std::exchange(o.spill_, -1);
    failed_ = o.failed_;
  }
  return *this;
}

NpzWriter::~NpzWriter() {
  if (spill_ >= 0) ::close(spill_);
}

void NpzWriter::add_row(const double* values) { add_rows(values, 1); }

void NpzWriter::add_rows(const double* values, std::size_t n) {
  const std::size_t nc = names_.size();
  while (n > 0) {
    const std::size_t take = std::min(n, k_block - in_block_);
    for (std::size_t c = 0; c < nc; ++c) {
      double* col = block_.data() + c * k_block + in_block_;
      for (std::size_t r = 0; r < take; ++r) col[r] = values[r * nc + c];
    }
    values += take * nc;
    n -= take;
    rows_ += take;
    in_block_ += take;
    if (in_block_ == k_block) spill();
  }
}

void NpzWriter::spill() {
  const std::size_t nc = names_.size();
  for (std::size_t c = 0; c < nc; ++c) {
    crc_[c] = static_cast<std::uint32_t>(
        libdeflate_crc32(crc_[c], block_.data() + c * k_block, k_block * sizeof(double)));
  }
  if (!failed_ && !write_all(spill_, block_.data(), block_.size() * sizeof(double))) failed_ = true;
  ++full_blocks_;
  in_block_ = 0;
}

Result<void> NpzWriter::commit() {
  const std::string target = file_.target().string();
  if (spill_ < 0) return fail(ErrorCode::Io, target + ": file is not open");
  auto failed = [&] {
    return fail(ErrorCode::Io, fmt::format("{}: write failed (disk full?)", target));
  };
  if (failed_) return failed();
  // The temporary is written by name (AtomicFile::temporary) and renamed by `file_.commit`.
  const int out = ::open(file_.temporary().c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
  if (out < 0)
    return fail(ErrorCode::Io, fmt::format("{}: cannot write: {}", target, errno_text()));
  const std::size_t nc = names_.size();
  const std::size_t block_bytes = k_block * sizeof(double);
  const std::size_t tail_bytes = in_block_ * sizeof(double);
  const std::string header = npy_header(rows_);
  const auto header_crc = static_cast<std::uint32_t>(
      crc32(0, reinterpret_cast<const Bytef*>(header.data()), static_cast<uInt>(header.size())));
  const auto data_bytes = static_cast<z_off64_t>(rows_ * sizeof(double));
  std::vector<char> buf(std::size_t{1} << 16);
  std::vector<Entry> entries;
  std::uint64_t pos = 0;
  bool ok = true;
  for (std::size_t c = 0; c < nc && ok; ++c) {
    const double* tail = block_.data() + c * k_block;
    const auto data_crc = static_cast<std::uint32_t>(libdeflate_crc32(crc_[c], tail, tail_bytes));
    Entry e{names_[c] + ".npy", 0, header.size() + rows_ * sizeof(double), pos};
    e.crc = static_cast<std::uint32_t>(crc32_combine64(header_crc, data_crc, data_bytes));
    const std::string lh = local_header(e, zip64_limit) + header;
    ok = write_all(out, lh.data(), lh.size());
    for (std::size_t b = 0; b < full_blocks_ && ok; ++b) {
      ok =
          copy_range(spill_, static_cast<off_t>((b * nc + c) * block_bytes), out, block_bytes, buf);
    }
    ok = ok && write_all(out, tail, tail_bytes);
    pos += lh.size() + rows_ * sizeof(double);
    entries.push_back(std::move(e));
  }
  std::string cd;
  for (const Entry& e : entries) central_header(cd, e, zip64_limit);
  const std::uint64_t cd_size = cd.size();
  end_records(cd, entries.size(), cd_size, pos, zip64_limit);
  ok = ok && write_all(out, cd.data(), cd.size());
  ok = ::close(out) == 0 && ok;
  ::close(spill_);
  spill_ = -1;
  if (!ok) return failed();
  return file_.commit();
}

}  // namespace rotsync::report
