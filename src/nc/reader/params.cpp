// Parameters of the NC reader: values of words and assignments, the dialects' ranges. The
// arithmetic is expr.cpp's, shared by all dialects. See reader_impl.hpp.

#include "reader_impl.hpp"

namespace rotsync::nc::detail {

namespace {

/// The parameters a program may set: Fanuc's local and common variables #1..#999, LinuxCNC's
/// #1..#5000 (above are the control's: offsets, G28 and G30 positions, tool data), all R,
/// Heidenhain Q0..Q1999. Setting the control's own would change offsets the reader does not
/// follow.
int max_settable(Dialect d) {
  switch (d) {
    case Dialect::Fanuc: return 999;
    case Dialect::Linuxcnc: return 5000;
    case Dialect::Heidenhain: return 1999;
    default: return 99999;
  }
}

}  // namespace

Result<double> Reader::value(std::string_view line, std::size_t& pos, int ln, bool operand_only) {
  ExprError e;
  const auto v = operand_only ? eval_operand(line, pos, expr_style(), params_, e)
                              : eval_expr(line, pos, expr_style(), params_, e);
  if (!v) return error(ln, static_cast<int>(e.pos) + 1, e.message);
  return *v;
}

Result<void> Reader::assignment(std::string_view line, std::size_t& pos, int ln, int col,
                                const ParamRef& ref) {
  const ExprStyle s = expr_style();
  if (ref.index == 0 && d_ == Dialect::Fanuc) {
    return error(ln, col, "#0 is Fanuc's null variable: it cannot be set");
  }
  if (ref.index > max_settable(d_)) {
    return refuse(ln, col, fmt::format("setting the control's parameter {} (settable: up to {})",
                                       ref.spelled(s), max_settable(d_)));
  }
  while (pos < line.size() && (line[pos] == ' ' || line[pos] == '\t')) ++pos;
  if (pos >= line.size() || line[pos] != '=') {
    return error(ln, static_cast<int>(pos) + 1,
                 fmt::format("parameter {} here needs '=' and a value", ref.spelled(s)));
  }
  ++pos;
  auto v = value(line, pos, ln, false);
  if (!v) return Unexpected{v.error()};
  if (d_ == Dialect::Linuxcnc) {
    assign_.emplace_back(ref, *v);  // RS274NGC: set after the line is read
  } else {
    params_.set(ref, *v);  // Fanuc, Siemens, Heidenhain: in the order written
  }
  return {};
}

void Reader::apply_assignments() {
  for (const auto& [ref, v] : assign_) params_.set(ref, v);
  assign_.clear();
}

}  // namespace rotsync::nc::detail
