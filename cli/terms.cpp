// The library's errors and warnings in the CLI's words: the fields and advice they name
// become the flags that set them; printed with control bytes escaped.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <string_view>
#include <utility>

#include "options.hpp"

namespace rotsync::cli {

std::string printable(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t len = c < 0x80           ? 1
                      : (c >> 5) == 0x6  ? 2
                      : (c >> 4) == 0xE  ? 3
                      : (c >> 3) == 0x1E ? 4
                                         : 0;
    bool ok = len > 0 && i + len <= s.size() && !(c < 0x20 && c != '\t') && c != 0x7f;
    for (std::size_t k = 1; ok && k < len; ++k)
      ok = (static_cast<unsigned char>(s[i + k]) >> 6) == 0x2;
    if (ok) {
      out.append(s, i, len);
      i += len;
    } else {
      out += fmt::format("\\x{:02X}", static_cast<unsigned>(c));
      ++i;
    }
  }
  return out;
}

namespace {

/// The CLI's flag for each field the library names in its errors (Error::field).
constexpr std::pair<std::string_view, std::string_view> k_flag_of[] = {
    {"feed_mm_min", "--feed"},
    {"offset_mm", "--x0"},
    {"length_mm", "--length"},
    {"y_start_mm", "--y-start"},
    {"peak_deg", "--peak"},
    {"blocks_per_half", "--blocks"},
    {"axis", "--axis"},
    {"cycle_s", "--cycle"},
    {"max_cycles", "--max-cycles"},
    {"tilt_deg", "--tilt"},
    {"y_mm", "--y"},
    {"ball_radius_mm", "--ball-radius"},
    {"transition_mm", "--transition"},
    {"transition_blocks", "--transition-blocks"},
    {"chord_tol_mm", "--chord-tol"},
    {"rapid_rate_mm_min", "--rapid-rate"},
    {"work_offset", "--work-offset"},
    {"tool", "--tool"},
    {"pole_tol_rad", "--pole-tol"},
    {"accdec", "--accdec"},
    {"servo", "--servo"},
    {"decimals", "--decimals"},
    {"vector_decimals", "--vector-decimals"},
    {"max_errors", "--max-errors"},
    {"filter_scales", "--fir-scales"},
    {"tolerances_mm", "--tolerances"},
    {"rotary_tolerances_rad", "--rotary-tolerances"},
    {"dx_mm", "--pitch"},
    {"y_tolerance_mm", "--y-tol"},
    {"skip_rows", "--skip-rows"},
    {"outlier_mad_k", "--outliers"},
    {"branch", "--branch"},
    {"dialect", "--dialect"},
    {"tool_vector", "--form vector"},
    {"period_s", "--period"},
    {"tilt_u", "--tilt-u"},
    {"tilts", "--tilt-before/--tilt-after"},
    {"worst_blocks", "--worst"},
    {"reversal_axis", "--reversal-axis"},
    {"simulate", "--simulate"},
};

/// The CLI's flag for each setting the library names in its advice, in any message: phrases
/// that say only that (ReadOptions::lenient, ::machine; testpiece::clamp_peak_to_travel;
/// WriteOptions::tool_vector off).
constexpr std::pair<std::string_view, std::string_view> k_advice[] = {
    {"lenient reading", "--lenient"},
    {"the reader's machine", "--machine"},
    {"clamp_peak_to_travel", "--allow-travel"},
    {"tool_vector = false", "--form angles"},
    {"the log's column mapping", "--columns"},
    {"the constant axes", "--constant"},
    {"without a time column, the sampling period", "without a time column, --period"},
    {"with the acc/dec model", "with --accdec"},
    {"the shared chain (accdec)", "--accdec"},
};

bool is_word_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_'; }

}  // namespace

Error in_cli_terms(Error e) {
  for (Error& more : e.more) more = in_cli_terms(std::move(more));
  // The terms to render: the error's field and every advice phrase; the longest first, so
  // that "tool_vector = false" is taken before the field "tool_vector".
  std::vector<std::pair<std::string_view, std::string_view>> terms(std::begin(k_advice),
                                                                   std::end(k_advice));
  const auto field = std::find_if(std::begin(k_flag_of), std::end(k_flag_of),
                                  [&](const auto& f) { return f.first == e.field; });
  if (!e.field.empty() && field != std::end(k_flag_of)) terms.push_back(*field);
  std::stable_sort(terms.begin(), terms.end(),
                   [](const auto& a, const auto& b) { return a.first.size() > b.first.size(); });
  // Every whole-word mention of a term becomes its flag; a field never named leads as its flag.
  std::string out;
  bool field_named = false;
  for (std::size_t i = 0; i < e.message.size();) {
    const auto hit = std::find_if(terms.begin(), terms.end(), [&](const auto& t) {
      const std::string_view w = t.first;
      return e.message.compare(i, w.size(), w) == 0 &&
             (i == 0 || !is_word_char(e.message[i - 1])) &&
             (i + w.size() >= e.message.size() || !is_word_char(e.message[i + w.size()]));
    });
    if (hit == terms.end()) {
      out += e.message[i++];
      continue;
    }
    out += hit->second;
    field_named = field_named || hit->first == e.field;
    i += hit->first.size();
  }
  const bool lead = !e.field.empty() && field != std::end(k_flag_of) && !field_named;
  e.message = lead ? std::string(field->second) + ": " + out : out;
  e.field.clear();
  return e;
}

std::string in_cli_terms(std::string warning, std::string field) {
  return in_cli_terms(Error{ErrorCode::InvalidArgument, std::move(warning), {}, std::move(field)})
      .message;
}

int report_error(const Error& error) {
  const Error e = in_cli_terms(error);
  auto print = [](const Error& one) {
    const std::string text =
        one.where.file.empty() ? "rotsync: " + one.line_string() : one.line_string();
    std::fprintf(stderr, "%s\n", printable(text).c_str());
  };
  print(e);
  for (const Error& more : e.more) print(more);
  return exit_status(e.code);
}

Error with_option(const std::string& option, Error e) {
  e.message = option + ": " + e.message;
  return e;
}

}  // namespace rotsync::cli
