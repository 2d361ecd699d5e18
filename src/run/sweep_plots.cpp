// The heat maps of a sweep drawn by several processes at once: PLplot draws one figure at a
// time per process (global state, not thread-safe), so shares go to helper processes, fresh
// runs of a rotsync binary (posix_spawn: an exec, not a fork of a process that has threads),
// started before the runs so that they load their fonts meanwhile, each sent its share on
// its standard input.
#include <fmt/format.h>
#include <unistd.h>

#include <iostream>
#include <iterator>
#include <optional>

#include "rotsync/io/read_file.hpp"
#include "rotsync/report/plots.hpp"
#include "rotsync/run/sweep.hpp"
#include "spawn_detail.hpp"

namespace rotsync::run {

HeatMapHelpers HeatMapHelpers::start(unsigned processes, const std::filesystem::path& helper) {
  HeatMapHelpers h;
  h.helper_ = helper;
  if (helper.empty()) return h;
  for (unsigned p = 1; p < processes; ++p) {
    auto c = detail::spawn_with_pipes({helper.string(), "draw-heatmaps", "-"}, false);
    if (!c) {
      h.start_error_ = Error{ErrorCode::Io, fmt::format("cannot start the heat-map helper '{}': {}",
                                                        helper.string(), c.error().message)};
      break;
    }
    h.children_.push_back({c->pid, c->input});
  }
  return h;
}

HeatMapHelpers::HeatMapHelpers(HeatMapHelpers&& o) noexcept
    : helper_(std::move(o.helper_)),
      children_(std::move(o.children_)),
      start_error_(std::move(o.start_error_)) {
  o.children_.clear();
}

HeatMapHelpers::~HeatMapHelpers() { (void)finish(); }

Result<void> HeatMapHelpers::finish() {
  std::optional<Error> first;
  for (Child& c : children_) {  // every helper is waited for; one sent nothing draws nothing
    if (c.input >= 0) ::close(c.input);
    c.input = -1;
    const int status = detail::wait_for(c.pid);
    if (status != 0 && !first) {
      first = Error{ErrorCode::Io, fmt::format("heat-map helper '{}' failed (exit status {})",
                                               helper_.string(), status)};
    }
  }
  children_.clear();
  if (first) return Unexpected{std::move(*first)};
  return {};
}

Result<void> HeatMapHelpers::draw(const std::vector<report::SweepHeatMap>& maps,
                                  const std::filesystem::path& dir) {
  if (start_error_) return Unexpected{*start_error_};
  // Map k to process k % n; process 0 is this one.
  const std::size_t n = std::min(children_.size() + 1, std::max<std::size_t>(1, maps.size()));
  std::vector<std::vector<report::SweepHeatMap>> shares(n);
  for (std::size_t k = 0; k < maps.size(); ++k) {
    report::SweepHeatMap h = maps[k];
    h.file_base = (dir / h.file_base).string();
    shares[k % n].push_back(std::move(h));
  }
  std::optional<Error> first;
  for (std::size_t p = 1; p < n && !first; ++p) {
    Child& c = children_[p - 1];
    if (auto w = detail::write_all(c.input, report::heatmaps_json(shares[p])); !w) {
      first =
          Error{ErrorCode::Io, fmt::format("heat-map helper '{}': cannot send its heat maps: {}",
                                           helper_.string(), w.error().message)};
    }
    ::close(c.input);
    c.input = -1;
  }
  for (std::size_t k = 0; k < shares[0].size() && !first; ++k) {
    if (auto w = report::write_heatmap(shares[0][k].map, shares[0][k].file_base); !w)
      first = w.error();
  }
  // A helper's exit status says more than the broken pipe it left.
  if (auto done = finish(); !done) return done;
  if (first) return Unexpected{std::move(*first)};
  return {};
}

Result<std::size_t> draw_heatmap_file(const std::filesystem::path& file) {
  std::string text;
  if (file == "-") {
    report::warm_up_plots();  // the fonts, while the sweep that started us runs
    text.assign(std::istreambuf_iterator<char>(std::cin), std::istreambuf_iterator<char>());
    if (text.empty()) return std::size_t{0};  // the sweep failed: nothing to draw
  } else {
    auto t = io::read_regular_file(file);
    if (!t) return Unexpected{t.error()};
    text = std::move(*t);
  }
  auto maps = report::heatmaps_from_json(text, file == "-" ? "standard input" : file.string());
  if (!maps) return Unexpected{maps.error()};
  for (const auto& h : *maps) ROTSYNC_TRY(report::write_heatmap(h.map, h.file_base));
  return maps->size();
}

}  // namespace rotsync::run
