// RowFile (row_file.hpp): rows collected as values in blocks; full blocks formatted and
// written on a second thread, in order, so that the file's bytes do not depend on it.

#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <system_error>
#include <thread>
#include <utility>

#include "rotsync/report/atomic_file.hpp"
#include "rotsync/report/npz.hpp"
#include "row_file.hpp"

namespace rotsync::report::detail {

namespace {
constexpr std::size_t k_rows = 1024;                   // rows per block handed over
constexpr std::size_t k_blocks = 3;                    // blocks in flight, at most
constexpr std::size_t k_flush = std::size_t{1} << 16;  // 64 KiB writes
}  // namespace

struct RowFile::Sink {
  std::optional<AtomicFile> csv;
  std::vector<ColumnFormat> formats;
  FieldCache cache;
  std::string text;  ///< CSV text not yet written
  std::size_t text_used = 0;
  std::optional<NpzWriter> npz;
  std::size_t columns = 0;

  std::vector<std::vector<double>> blocks;  ///< k_rows rows each; allocated as needed
  std::size_t filling = 0;                  ///< the block the simulating thread fills
  std::mutex m;
  std::condition_variable cv;
  std::deque<std::pair<std::size_t, std::size_t>> full;  ///< (block, rows) for the worker
  std::vector<std::size_t> free_blocks;
  bool closing = false;
  std::thread worker;

  ~Sink() { stop(); }

  /// Format and write `n` rows (CSV), or hand them to the npz writer.
  void process(const double* rows, std::size_t n) {
    if (npz) {
      npz->add_rows(rows, n);
      return;
    }
    for (std::size_t r = 0; r < n; ++r, rows += columns) {
      char* const base = text.data();
      text_used = static_cast<std::size_t>(
          format_values(base + text_used, rows, formats.data(), columns, cache) - base);
      if (text_used >= k_flush) flush();
    }
  }
  void flush() {
    csv->write(std::string_view(text.data(), text_used));
    text_used = 0;
  }
  void run() {
    std::unique_lock lock(m);
    for (;;) {
      cv.wait(lock, [&] { return closing || !full.empty(); });
      if (full.empty()) return;
      const auto [b, n] = full.front();
      full.pop_front();
      const double* rows = blocks[b].data();
      lock.unlock();
      process(rows, n);
      lock.lock();
      free_blocks.push_back(b);
      cv.notify_all();
    }
  }
  /// Let the worker finish what it was given and end it.
  void stop() {
    if (!worker.joinable()) return;
    {
      std::lock_guard lock(m);
      closing = true;
    }
    cv.notify_all();
    worker.join();
  }
};

RowFile::RowFile() = default;
RowFile::RowFile(RowFile&&) noexcept = default;
RowFile& RowFile::operator=(RowFile&&) noexcept = default;
RowFile::~RowFile() = default;

Result<RowFile> RowFile::open_file(const std::filesystem::path& file, SeriesFormat format,
                                   std::size_t every, const std::string& header,
                                   std::vector<std::string> columns,
                                   std::vector<ColumnFormat> formats) {
  if (every < 1) {
    return fail(ErrorCode::InvalidArgument, "series decimation must keep every n >= 1 cycles");
  }
  RowFile w;
  w.every_ = every;
  if (format == SeriesFormat::None) return w;
  auto sink = std::make_unique<Sink>();
  sink->columns = formats.size();
  if (format == SeriesFormat::Csv) {
    auto f = AtomicFile::open(file);
    if (!f) return Unexpected{f.error()};
    sink->csv = std::move(*f);
    sink->text.resize(k_flush + k_max_row + FieldCache::k_text + header.size());
    header.copy(sink->text.data(), header.size());
    sink->text_used = header.size();
    sink->formats = std::move(formats);
  } else {
    auto f = NpzWriter::open(file, std::move(columns));
    if (!f) return Unexpected{f.error()};
    sink->npz = std::move(*f);
  }
  sink->blocks.reserve(k_blocks);  // never reallocated while the worker reads it
  sink->blocks.emplace_back(k_rows * sink->columns);
  w.columns_ = sink->columns;
  w.row_ = sink->blocks[0].data();
  w.block_end_ = w.row_ + k_rows * w.columns_;
  w.sink_ = std::move(sink);
  w.name_ = file.filename().string();
  return w;
}

Result<RowFile> RowFile::open(const std::filesystem::path& dir, std::string_view stem,
                              const SeriesOptions& options, const std::string& header,
                              std::vector<std::string> columns, std::vector<ColumnFormat> formats) {
  const char* ext = options.format == SeriesFormat::Npz ? ".npz" : ".csv";
  return open_file(dir / (std::string(stem) + ext), options.format, options.every, header,
                   std::move(columns), std::move(formats));
}

void RowFile::hand_over() {
  Sink& s = *sink_;
  if (!s.worker.joinable()) {
    try {
      s.worker = std::thread([&s] { s.run(); });
    } catch (const std::system_error&) {  // no thread to be had: format here
      s.process(s.blocks[s.filling].data(), k_rows);
      row_ = s.blocks[s.filling].data();
      return;
    }
  }
  {
    std::unique_lock lock(s.m);
    s.full.emplace_back(s.filling, k_rows);
    if (s.free_blocks.empty() && s.blocks.size() < k_blocks) {
      s.blocks.emplace_back(k_rows * columns_);
      s.free_blocks.push_back(s.blocks.size() - 1);
    }
    s.cv.notify_all();
    s.cv.wait(lock, [&] { return !s.free_blocks.empty(); });
    s.filling = s.free_blocks.back();
    s.free_blocks.pop_back();
  }
  row_ = s.blocks[s.filling].data();
  block_end_ = row_ + k_rows * columns_;
}

Result<void> RowFile::commit() {
  if (!sink_) return {};
  if (row_ == nullptr) return fail(ErrorCode::Io, name_ + ": file is not open");  // committed
  Sink& s = *sink_;
  const double* begin = s.blocks[s.filling].data();
  const auto rows = static_cast<std::size_t>(row_ - begin) / columns_;
  row_ = nullptr;  // no more rows
  if (s.worker.joinable()) {
    {
      std::lock_guard lock(s.m);
      if (rows > 0) s.full.emplace_back(s.filling, rows);
    }
    s.stop();
  } else {
    s.process(begin, rows);
  }
  if (s.csv) {
    s.flush();
    return s.csv->commit();
  }
  return s.npz->commit();
}

}  // namespace rotsync::report::detail
