#include "rotsync/nc/reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <utility>
#include <vector>

#include "reader/reader_impl.hpp"
#include "rotsync/io/read_file.hpp"
#include "rotsync/limits.hpp"
#include "rotsync/path_storage.hpp"

namespace rotsync::nc {

std::string Diagnostic::to_string() const {
  return fmt::format("{}:{}:{}: warning: {}", where.file, where.line, where.column, message);
}

namespace detail {

Result<void> Reader::check_options() const {
  if (!(opt_.rapid_rate_mm_min >= 1.0 && opt_.rapid_rate_mm_min <= 1e6)) {
    return fail_field(ErrorCode::InvalidArgument, "rapid_rate_mm_min",
                      fmt::format("rapid_rate_mm_min must be in [1, 1e6] mm/min (got {})",
                                  opt_.rapid_rate_mm_min));
  }
  if (!(opt_.chord_tol_mm >= 1e-6 && opt_.chord_tol_mm <= 1.0)) {
    return fail_field(
        ErrorCode::InvalidArgument, "chord_tol_mm",
        fmt::format("chord_tol_mm must be in [1e-06, 1] mm (got {})", opt_.chord_tol_mm));
  }
  if (!(opt_.max_errors >= 1 && opt_.max_errors <= 1000)) {
    return fail_field(ErrorCode::InvalidArgument, "max_errors",
                      fmt::format("max_errors must be in [1, 1000] (got {})", opt_.max_errors));
  }
  if (!(opt_.max_repeated_blocks >= 1.0 && opt_.max_repeated_blocks <= 1e8)) {
    return fail_field(
        ErrorCode::InvalidArgument, "max_repeated_blocks",
        fmt::format("max_repeated_blocks must be in [1, 1e8] (got {})", opt_.max_repeated_blocks));
  }
  return kinematics::validate(m_);
}

void Reader::split_lines() {
  // A line ends at LF, CR LF or a lone CR (old Mac and some DNC tools write CR only).
  const char* p = text_.data();
  const char* const end = p + text_.size();
  const bool any_cr = std::memchr(p, '\r', text_.size()) != nullptr;
  // Room for every line at once (no copies as the vector grows) for lines of 8 bytes or more
  // on average (a CAM program's are 20-60), up to 2^26 lines (1 GiB): address space only, the
  // pages are used as the lines fill them. (Shorter lines, more lines: the vector grows.)
  lines_.reserve(std::min<std::size_t>(text_.size() / 8 + 64, std::size_t{1} << 26));
  advise_huge_pages(lines_.data(), lines_.capacity() * sizeof(std::string_view));
  while (p < end) {
    const char* nl =
        static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
    const char* le = nl ? nl : end;
    if (any_cr) {  // a CR before the LF ends the line there (CR LF or lone CR)
      const char* cr =
          static_cast<const char*>(std::memchr(p, '\r', static_cast<std::size_t>(le - p)));
      if (cr) {
        lines_.emplace_back(p, static_cast<std::size_t>(cr - p));
        p = cr + 1 < end && cr[1] == '\n' ? cr + 2 : cr + 1;
        continue;
      }
    }
    lines_.emplace_back(p, static_cast<std::size_t>(le - p));
    p = nl ? nl + 1 : end;
  }
}

void Reader::reserve_points() {
  // A point per line for a program of straight moves (arcs and subprograms add more: the
  // vector grows then), at most the points a path may have.
  // (Huge pages for a large program's: a quarter of the reading time at 10^6 blocks.)
  rotsync::reserve_points(
      pts_, std::min(lines_.size(), static_cast<std::size_t>(k_max_path_points)) + 16);
}

Result<void> Reader::read_line(std::size_t pc, Block& b) {
  const int ln = static_cast<int>(pc) + 1;
  const std::string_view line = lines_[pc];
  Result<bool> got =
      d_ == Dialect::Heidenhain ? parse_heidenhain(line, ln, b) : parse_iso(line, ln, b);
  if (!got) {
    assign_.clear();  // a line in error sets nothing
    return Unexpected{std::move(got).error()};
  }
  apply_assignments();
  if (*got) ROTSYNC_TRY(execute(b));
  if (b.end && !stack_.empty()) {
    return error(stack_.back().call_line, 0,
                 fmt::format("subprogram {} called here has no end (LBL 0) before END PGM "
                             "at line {}",
                             stack_.back().shown, ln));
  }
  return {};
}

bool Reader::record_error(std::vector<Error>& errors, const Error& err, std::size_t pc) {
  // Every located error of the program, up to the limit; an unlocated one (an option) or a
  // size limit ends reading at once. A block in error changes the state no further than it
  // got, so later errors may follow from an earlier one, as in a compiler. A line run again
  // (a subprogram) reports its error once.
  const int ln = static_cast<int>(pc);  // pc is already past the line in error
  Error e = err;
  if (!stack_.empty() && e.where.line == ln) {
    e.message +=
        fmt::format(" (in {} called at line {})", stack_.back().shown, stack_.back().call_line);
  }
  const bool seen = std::any_of(errors.begin(), errors.end(), [&](const Error& x) {
    return x.where.line == e.where.line && x.where.column == e.where.column;
  });
  if (!seen) errors.push_back(std::move(e));
  if (fatal_ || err.where.line == 0) return false;
  if (errors.size() >= opt_.max_errors) {
    if (pc < lines_.size()) {
      errors.push_back(Error{ErrorCode::Parse,
                             fmt::format("reading stopped after {} errors (the limit, "
                                         "max_errors)",
                                         errors.size()),
                             SourcePos{file_, ln, 0}, "max_errors"});
    }
    return false;
  }
  return true;
}

std::vector<Error> Reader::read_lines() {
  Block b;
  std::vector<Error> errors;
  std::size_t pc = 0;
  double executed = 0.0;
  const double max_executed = static_cast<double>(lines_.size()) + opt_.max_repeated_blocks;
  while (pc < lines_.size() && !stopped_) {
    const int ln = static_cast<int>(pc) + 1;
    b.clear(ln);
    if (flow_.kind != FlowKind::None || !flow_.label.empty()) flow_ = Flow{};
    Result<void> done;
    if (++executed > max_executed) {
      fatal_ = true;
      done = error(ln, 0,
                   fmt::format("the program executes more than {:.3g} blocks beyond its own {} "
                               "lines through subprogram calls and repeats (the limit, "
                               "max_repeated_blocks)",
                               opt_.max_repeated_blocks, lines_.size()));
    } else {
      done = read_line(pc, b);
    }
    if (done) {
      if (flow_.kind == FlowKind::None) {
        ++pc;
        continue;
      }
      done = control(pc, b);
      if (done) continue;
    }
    ++pc;
    if (!record_error(errors, done.error(), pc)) break;
  }
  if (errors.empty() && !stopped_ && !stack_.empty()) {
    const CallFrame& f = stack_.back();
    errors.push_back(
        Error{ErrorCode::Parse,
              fmt::format("{} {} called here is not ended ({}) before the end of "
                          "the file",
                          f.kind == FlowKind::Repeat ? "repeat" : "subprogram", f.shown,
                          d_ == Dialect::Fanuc      ? "M99"
                          : d_ == Dialect::Siemens  ? "M17 or RET"
                          : d_ == Dialect::Linuxcnc ? "endsub"
                                                    : "LBL 0"),
              SourcePos{file_, f.call_line, 0}});
  }
  return errors;
}

Result<Program> Reader::run() {
  ROTSYNC_TRY(check_options());
  d_ = opt_.dialect == Dialect::Auto ? detect_dialect(text_, file_) : opt_.dialect;
  prog_.dialect = d_;
  for (int i = 0; i < 2; ++i) sign_[static_cast<std::size_t>(i)] = rotary_word_sign(d_, m_, i);
  tcp_ = d_ == Dialect::Linuxcnc;  // xyzbc-trt-kins: world coordinates always
  // The lines, for a program counter: subprograms and repeats jump.
  split_lines();
  reserve_points();
  std::vector<Error> errors = read_lines();
  if (!errors.empty()) {
    Error first = std::move(errors.front());
    first.more.assign(std::make_move_iterator(errors.begin() + 1),
                      std::make_move_iterator(errors.end()));
    return Unexpected{std::move(first)};
  }
  const int ln = static_cast<int>(lines_.size());
  prog_.lines = static_cast<std::size_t>(ln);
  orient_points();
  if (pts_.size() < 2) {
    return fail(ErrorCode::Parse,
                fmt::format("the program has {}: a simulation needs at least two positions",
                            text_.empty()  ? "no text (empty file)"
                            : pts_.empty() ? "no motion"
                                           : "only one position"),
                SourcePos{file_, std::max(ln, 1), 0});
  }
  finish_modes();
  auto path = make_path(std::move(pts_), std::move(arcs_));
  if (!path) return Unexpected{path.error()};
  prog_.path = std::move(*path);
  return std::move(prog_);
}

}  // namespace detail

Result<Program> read_program(std::string_view text, const std::string& file_name,
                             const ReadOptions& opt) {
  // A UTF-8 byte order mark (editors on Windows write one) is not part of the first line.
  constexpr std::string_view k_bom = "\xEF\xBB\xBF";
  if (text.substr(0, k_bom.size()) == k_bom) text.remove_prefix(k_bom.size());
  detail::Reader r(text, file_name, opt);
  return r.run();
}

Result<Program> read_program_file(const std::filesystem::path& file, const ReadOptions& opt) {
  auto text = io::read_regular_file_bytes(file);
  if (!text) return Unexpected{text.error()};
  return read_program(text->view(), file.string(), opt);
}

}  // namespace rotsync::nc
