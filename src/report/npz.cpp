#include "rotsync/report/npz.hpp"

#include <fmt/format.h>
#include <minizip/unzip.h>
#include <sys/stat.h>
#include <unistd.h>

#include <bit>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <utility>

#include "rotsync/io/read_file.hpp"
#include "rotsync/parse.hpp"

namespace rotsync::report {

namespace {

std::string errno_text() { return std::strerror(errno); }

/// Above any 1-D array an .npz of the input limit can hold (checked while reading a shape,
/// before the number could overflow).
constexpr std::size_t k_max_npy_values = std::size_t{1} << 40;

/// The text of `key`'s value in an .npy header dict ('...' or (...) whole, else up to the
/// next ',' or '}'); empty if absent or unterminated.
std::string npy_field(const std::string& dict, const std::string& key) {
  const std::size_t k = dict.find("'" + key + "'");
  if (k == std::string::npos) return {};
  std::size_t v = dict.find(':', k);
  if (v == std::string::npos) return {};
  ++v;
  while (v < dict.size() && dict[v] == ' ') ++v;
  std::size_t e = v;
  if (e < dict.size() && (dict[e] == '\'' || dict[e] == '(')) {
    const char close = dict[e] == '\'' ? '\'' : ')';
    e = dict.find(close, e + 1);
    return e == std::string::npos ? std::string{} : dict.substr(v, e + 1 - v);
  }
  while (e < dict.size() && dict[e] != ',' && dict[e] != '}') ++e;
  return dict.substr(v, e - v);
}

}  // namespace

Result<Table> read_npz(const std::filesystem::path& file) {
  const std::string name = file.string();
  // A regular file only (unzip would wait on a FIFO, read /dev/zero for ever); its size
  // bounds what its entries can hold.
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) {
    return fail(ErrorCode::Io, fmt::format("cannot read '{}': {}", name, errno_text()));
  }
  if (const std::string why = io::not_regular_reason(st.st_mode); !why.empty()) {
    return fail(ErrorCode::Io, fmt::format("cannot read '{}': {}", name, why));
  }
  const auto archive_bytes = static_cast<std::uint64_t>(st.st_size);
  std::uint64_t total = 0;  // bytes of all entries read so far
  unzFile uf = unzOpen64(file.c_str());
  if (uf == nullptr)
    return fail(ErrorCode::Io, fmt::format("cannot read '{}' as a zip archive", name));
  struct Closer {
    unzFile f;
    ~Closer() { unzClose(f); }
  } closer{uf};
  Table t;
  for (int r = unzGoToFirstFile(uf); r == UNZ_OK; r = unzGoToNextFile(uf)) {
    char entry[512];
    unz_file_info64 info{};
    if (unzGetCurrentFileInfo64(uf, &info, entry, sizeof entry, nullptr, 0, nullptr, 0) != UNZ_OK) {
      return fail(ErrorCode::Parse, fmt::format("{}: unreadable zip directory", name));
    }
    std::string ename(entry);
    auto bad = [&](const std::string& why) {
      return fail(ErrorCode::Parse, fmt::format("{}: entry '{}': {}", name, ename, why));
    };
    if (!ename.ends_with(".npy")) continue;
    // The size the zip directory claims is checked before anything is allocated: against
    // what the archive can hold (a stored entry is no larger than the file, deflate expands
    // at most 1032:1) and the input limit for all entries; then the entry is read in chunks,
    // so memory follows the bytes really there.
    const std::uint64_t claimed = info.uncompressed_size;
    const std::uint64_t holds = info.compression_method == 0 ? archive_bytes : archive_bytes * 1032;
    if (claimed > holds) {
      return bad(
          fmt::format("its zip header claims {} bytes, more than an archive of {} bytes "
                      "can hold",
                      claimed, archive_bytes));
    }
    if (claimed > io::k_max_input_bytes - total) {
      return bad(fmt::format("the arrays need {} bytes, more than the limit of {} bytes",
                             total + claimed, io::k_max_input_bytes));
    }
    total += claimed;
    std::string data;
    data.reserve(
        static_cast<std::size_t>(std::min<std::uint64_t>(claimed, std::uint64_t{1} << 24)));
    if (unzOpenCurrentFile(uf) != UNZ_OK) return bad("cannot open");
    std::vector<char> chunk(std::size_t{1} << 16);
    bool too_long = false;
    int got = 0;
    while ((got = unzReadCurrentFile(uf, chunk.data(), static_cast<unsigned>(chunk.size()))) > 0) {
      if (static_cast<std::uint64_t>(got) > claimed - data.size()) {
        too_long = true;
        break;
      }
      data.append(chunk.data(), static_cast<std::size_t>(got));
    }
    const bool crc_ok = unzCloseCurrentFile(uf) == UNZ_OK;
    if (too_long) return bad("holds more data than its zip header claims");
    if (got < 0 || data.size() != claimed || !crc_ok) return bad("truncated or corrupt (CRC)");
    if (data.size() < 10 || data.compare(0, 6, "\x93NUMPY") != 0) return bad("not an .npy array");
    std::size_t hlen = 0, hstart = 0;
    if (data[6] == 1) {
      hlen = static_cast<unsigned char>(data[8]) |
             (static_cast<std::size_t>(static_cast<unsigned char>(data[9])) << 8);
      hstart = 10;
    } else if ((data[6] == 2 || data[6] == 3) && data.size() >= 12) {
      hlen = 0;
      for (int i = 3; i >= 0; --i)
        hlen = (hlen << 8) | static_cast<unsigned char>(data[8 + static_cast<std::size_t>(i)]);
      hstart = 12;
    } else {
      return bad("unknown .npy version");
    }
    if (hstart + hlen > data.size()) return bad("truncated header");
    const std::string dict = data.substr(hstart, hlen);
    const std::string descr = npy_field(dict, "descr"), order = npy_field(dict, "fortran_order"),
                      shape = npy_field(dict, "shape");
    std::size_t width = 0;
    if (descr == "'<f8'" || descr == "'<i8'")
      width = 8;
    else if (descr == "'<f4'" || descr == "'<i4'")
      width = 4;
    else
      return bad(fmt::format("dtype {} is not a little-endian float or int", descr));
    if (shape.size() < 3 || shape.front() != '(') return bad("no shape");
    std::size_t n = 0;
    std::size_t dims = 0;
    bool digit = false;
    for (char ch : shape.substr(1)) {
      if (ch >= '0' && ch <= '9') {
        if (!digit) ++dims, n = 0;
        digit = true;
        if (n > k_max_npy_values) return bad(fmt::format("shape {} is too large", quote(shape)));
        n = n * 10 + static_cast<std::size_t>(ch - '0');
      } else {
        digit = false;
      }
    }
    if (dims != 1 || order.find("False") == std::string::npos) return bad("not a 1-D array");
    const std::size_t body = hstart + hlen;
    if ((data.size() - body) % width != 0 || (data.size() - body) / width != n) {
      return bad("data size does not match the shape");
    }
    std::vector<double> col(n);
    for (std::size_t i = 0; i < n; ++i) {
      const char* p = data.data() + body + i * width;
      if (descr == "'<f8'")
        std::memcpy(&col[i], p, 8);
      else if (descr == "'<f4'") {
        float f;
        std::memcpy(&f, p, 4);
        col[i] = f;
      } else if (descr == "'<i8'") {
        std::int64_t v;
        std::memcpy(&v, p, 8);
        col[i] = static_cast<double>(v);
      } else {
        std::int32_t v;
        std::memcpy(&v, p, 4);
        col[i] = v;
      }
    }
    if (!t.columns.empty() && col.size() != t.rows()) {
      return bad(fmt::format("{} values, the other columns have {}", col.size(), t.rows()));
    }
    t.names.push_back(ename.substr(0, ename.size() - 4));
    t.columns.push_back(std::move(col));
  }
  if (t.names.empty()) return fail(ErrorCode::Parse, fmt::format("{}: no .npy arrays", name));
  return t;
}

}  // namespace rotsync::report
