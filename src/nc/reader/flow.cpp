// The flow of an NC program: subprograms with repeat counts, within the program's own file.
// Fanuc M98 P L / M99 with O numbers, Siemens L100 / PROC name ... M17 or RET, LinuxCNC
// o-word sub / endsub / call / return / repeat / endrepeat, Heidenhain LBL / LBL 0 /
// CALL LBL [REP]. The lexers set the reader's Flow; control() moves the program counter
// and keeps the call stack. See reader_impl.hpp.

#include <cctype>
#include <cmath>
#include <string>

#include "reader_impl.hpp"

namespace rotsync::nc::detail {

namespace {

bool space(char c) { return c == ' ' || c == '\t' || c == '\r'; }
bool digit(char c) { return c >= '0' && c <= '9'; }

void skip_spaces(std::string_view s, std::size_t& i) {
  while (i < s.size() && space(s[i])) ++i;
}

/// Digits at `i` as a canonical number string ("0100" -> "100"), or nothing.
std::optional<std::string> number_at(std::string_view s, std::size_t& i) {
  const std::size_t b = i;
  while (i < s.size() && digit(s[i])) ++i;
  if (i == b || i - b > 9) return std::nullopt;
  return std::to_string(std::stol(std::string(s.substr(b, i - b))));
}

/// LinuxCNC o-word label at `i` (on the 'o'): "100" or "<name>" (lower case, no spaces).
std::optional<std::string> oword_label(std::string_view s, std::size_t& i) {
  ++i;
  if (i < s.size() && s[i] == '<') {
    const std::size_t close = s.find('>', i);
    if (close == std::string_view::npos) return std::nullopt;
    std::string name = "<";
    for (std::size_t k = i + 1; k < close; ++k) {
      if (!space(s[k])) name += static_cast<char>(std::tolower(static_cast<unsigned char>(s[k])));
    }
    i = close + 1;
    return name + ">";
  }
  return number_at(s, i);
}

/// The lower-case letters at `i`.
std::string word_at(std::string_view s, std::size_t& i) {
  std::string w;
  while (i < s.size() && is_letter(s[i])) {
    w += static_cast<char>(std::tolower(static_cast<unsigned char>(s[i])));
    ++i;
  }
  return w;
}

/// LinuxCNC: the label and keyword of an o-word line ("o100 sub"), if it is one.
std::optional<std::pair<std::string, std::string>> oword_line(std::string_view s) {
  std::size_t i = 0;
  skip_spaces(s, i);
  if (i >= s.size() || (s[i] != 'o' && s[i] != 'O')) return std::nullopt;
  auto label = oword_label(s, i);
  if (!label) return std::nullopt;
  skip_spaces(s, i);
  return std::pair{*label, word_at(s, i)};
}

bool is_integer_count(double v) { return v >= 0.0 && v <= 1e9 && v == std::floor(v); }

}  // namespace

const std::unordered_map<std::string, LabelDef>& Reader::labels() {
  if (labels_) return *labels_;
  labels_.emplace();
  auto define = [&](std::string key, std::size_t line, bool has_args = false) {
    auto [it, fresh] = labels_->try_emplace(std::move(key), LabelDef{line, 0, has_args});
    if (!fresh && it->second.duplicate_line == 0) it->second.duplicate_line = static_cast<int>(line) + 1;
  };
  for (std::size_t n = 0; n < lines_.size(); ++n) {
    const std::string_view s = lines_[n];
    std::size_t i = 0;
    skip_spaces(s, i);
    if (i >= s.size()) continue;
    switch (d_) {
      case Dialect::Fanuc:
        if (s[i] == 'O' || s[i] == 'o') {
          ++i;
          if (auto num = number_at(s, i)) define("O" + *num, n);
        }
        break;
      case Dialect::Siemens: {
        if (s[i] == 'N' || s[i] == 'n') {  // block number
          ++i;
          while (i < s.size() && digit(s[i])) ++i;
          skip_spaces(s, i);
        }
        std::size_t k = i;
        std::string w = word_at(s, k);
        if (w != "proc" || k >= s.size() || !space(s[k])) break;
        skip_spaces(s, k);
        std::string name;
        while (k < s.size() && (is_letter(s[k]) || digit(s[k]) || s[k] == '_')) name += up(s[k++]);
        if (name.empty()) break;
        skip_spaces(s, k);
        bool args = false;
        if (k < s.size() && s[k] == '(') {
          for (++k; k < s.size() && s[k] != ')'; ++k) args = args || !space(s[k]);
        }
        define(name, n, args);
        break;
      }
      case Dialect::Linuxcnc:
        if (auto o = oword_line(s); o && o->second == "sub") define("o" + o->first, n);
        break;
      case Dialect::Heidenhain: {
        while (i < s.size() && digit(s[i])) ++i;  // block number
        skip_spaces(s, i);
        std::size_t k = i;
        if (word_at(s, k) != "lbl") break;
        skip_spaces(s, k);
        if (k < s.size() && s[k] == '"') {
          const std::size_t close = s.find('"', k + 1);
          if (close != std::string_view::npos) define(std::string(s.substr(k, close - k + 1)), n);
        } else if (auto num = number_at(s, k); num && *num != "0") {
          define(*num, n);
        }
        break;
      }
      default: break;
    }
  }
  return *labels_;
}

std::optional<std::size_t> Reader::find_oword(const std::string& label, std::string_view kw,
                                              std::size_t from) {
  if (const auto it = oword_match_.find(from); it != oword_match_.end()) return it->second;
  for (std::size_t n = from + 1; n < lines_.size(); ++n) {
    const auto o = oword_line(lines_[n]);
    if (o && "o" + o->first == label && o->second == kw) {
      oword_match_.emplace(from, n);
      return n;
    }
  }
  return std::nullopt;
}

Result<bool> Reader::parse_oword(std::string_view line, std::size_t pos, int ln, Block& b) {
  const int col = static_cast<int>(pos) + 1;
  b.first_col = col;
  std::size_t i = pos;
  auto label = oword_label(line, i);
  if (!label) return error(ln, col, "o-word needs a number or a <name>, as o100 or o<part>");
  skip_spaces(line, i);
  const std::string kw = word_at(line, i);
  flow_.label = "o" + *label;
  flow_.shown = "o" + *label;
  flow_.col = col;
  if (kw == "sub") {
    flow_.kind = FlowKind::SubDef;
  } else if (kw == "endsub" || kw == "return") {
    flow_.kind = FlowKind::Return;
    skip_spaces(line, i);
    if (i < line.size() && line[i] == '[') {  // a return value: #<_value>
      auto v = value(line, i, ln, true);
      if (!v) return Unexpected{v.error()};
    }
  } else if (kw == "call") {
    flow_.kind = FlowKind::Call;
    for (skip_spaces(line, i); i < line.size() && line[i] == '['; skip_spaces(line, i)) {
      if (flow_.args.size() == 30) return error(ln, static_cast<int>(i) + 1, "more than 30 arguments");
      auto v = value(line, i, ln, true);
      if (!v) return Unexpected{v.error()};
      flow_.args.push_back(*v);
    }
  } else if (kw == "repeat") {
    flow_.kind = FlowKind::Repeat;
    skip_spaces(line, i);
    if (i >= line.size() || line[i] != '[') {
      return error(ln, static_cast<int>(i) + 1, fmt::format("{} repeat needs a count in [ ]", flow_.shown));
    }
    auto v = value(line, i, ln, true);
    if (!v) return Unexpected{v.error()};
    flow_.count = *v;
  } else if (kw == "endrepeat") {
    flow_.kind = FlowKind::EndRepeat;
  } else if (kw == "if" || kw == "elseif" || kw == "else" || kw == "endif" || kw == "while" ||
             kw == "endwhile" || kw == "do" || kw == "break" || kw == "continue") {
    flow_ = Flow{};
    ROTSYNC_TRY(refuse(ln, col, fmt::format("LinuxCNC o-word '{}' (conditions and loops)", kw)));
    return false;
  } else {
    flow_ = Flow{};
    return error(ln, col, fmt::format("unknown o-word '{}'; read: sub, endsub, call, return, "
                                      "repeat, endrepeat",
                                      kw));
  }
  skip_spaces(line, i);
  if (i < line.size() && line[i] == '(') {
    const std::size_t close = line.find(')', i);
    if (close == std::string_view::npos) {
      return error(ln, static_cast<int>(i) + 1, "comment '(' is not closed by ')' on this line");
    }
    i = close + 1;
    skip_spaces(line, i);
  }
  if (i < line.size() && line[i] != ';') {
    return error(ln, static_cast<int>(i) + 1,
                 fmt::format("unexpected '{}' after '{} {}'", printable(line[i]), flow_.shown, kw));
  }
  return false;
}

Result<bool> Reader::heidenhain_flow(std::string_view line, std::size_t i, const std::string& kw,
                                     int ln, int kcol) {
  auto label_at = [&](std::size_t& k) -> Result<std::string> {
    skip_spaces(line, k);
    if (k < line.size() && line[k] == '"') {
      const std::size_t close = line.find('"', k + 1);
      if (close == std::string_view::npos) return error(ln, static_cast<int>(k) + 1, "label name '\"' is not closed");
      std::string name(line.substr(k, close - k + 1));
      k = close + 1;
      return name;
    }
    auto num = number_at(line, k);
    if (!num) return error(ln, static_cast<int>(k) + 1, "LBL needs a number or a \"name\"");
    return *num;
  };
  auto end_of_block = [&](std::size_t k) -> Result<void> {
    skip_spaces(line, k);
    if (k < line.size() && line[k] != ';') {
      return error(ln, static_cast<int>(k) + 1,
                   fmt::format("unexpected '{}' in the {} block", printable(line[k]), kw));
    }
    return {};
  };
  if (kw == "LBL") {
    auto label = label_at(i);
    if (!label) return Unexpected{label.error()};
    ROTSYNC_TRY(end_of_block(i));
    if (*label == "0") flow_.kind = FlowKind::Return;  // end of a subprogram
    return false;                                      // else a mark
  }
  // CALL
  std::size_t k = i;
  skip_spaces(line, k);
  std::string what;
  while (k < line.size() && is_letter(line[k])) what += up(line[k++]);
  if (what != "LBL") {
    ROTSYNC_TRY(refuse(ln, kcol, fmt::format("Heidenhain 'CALL {}' (only CALL LBL is read)", what)));
    return false;
  }
  auto label = label_at(k);
  if (!label) return Unexpected{label.error()};
  if (*label == "0") return error(ln, kcol, "CALL LBL 0: label 0 marks the end of a subprogram");
  flow_.kind = FlowKind::Call;
  flow_.label = *label;
  flow_.shown = "LBL " + *label;
  flow_.col = kcol;
  skip_spaces(line, k);
  std::size_t r = k;
  if (word_at(line, r) == "rep") {
    skip_spaces(line, r);
    const std::size_t at = r;
    auto num = number_at(line, r);
    if (!num) return error(ln, static_cast<int>(at) + 1, "REP needs a number of repeats");
    if (r < line.size() && line[r] == '/') {  // "REP 2/2" as the control shows it
      ++r;
      if (!number_at(line, r)) return error(ln, static_cast<int>(r) + 1, "REP n/n needs a number after '/'");
    }
    flow_.rep = true;
    flow_.count = std::stod(*num);
    k = r;
  }
  ROTSYNC_TRY(end_of_block(k));
  return false;
}

Result<void> Reader::control(std::size_t& pc, const Block& b) {
  switch (flow_.kind) {
    case FlowKind::None: ++pc; return {};
    case FlowKind::Call: return call(pc, b);
    case FlowKind::Return: return ret(pc);
    case FlowKind::SubDef: {
      if (d_ == Dialect::Siemens) {
        if (stack_.empty() && pts_.empty()) {  // the program's own header: PROC MAIN
          ++pc;
          return {};
        }
        return error(b.line, flow_.col,
                     stack_.empty()
                         ? std::string("PROC reached in the main program's sequence after its "
                                       "first moves: end the main program with M30 or M2 before "
                                       "its subprograms")
                         : fmt::format("subprogram {} has no M17 or RET before this PROC",
                                       stack_.back().shown));
      }
      const auto end = find_oword(flow_.label, "endsub", pc);
      if (!end) {
        return error(b.line, flow_.col, fmt::format("{} sub is not closed by {} endsub", flow_.shown, flow_.shown));
      }
      pc = *end + 1;  // a definition is skipped in the sequence
      return {};
    }
    case FlowKind::Repeat: {
      const auto end = find_oword(flow_.label, "endrepeat", pc);
      if (!end) {
        return error(b.line, flow_.col,
                     fmt::format("{} repeat is not closed by {} endrepeat", flow_.shown, flow_.shown));
      }
      if (!is_integer_count(flow_.count)) {
        return error(b.line, flow_.col,
                     fmt::format("{} repeat [{:g}]: the count must be a whole number in [0, 1e9]",
                                 flow_.shown, flow_.count));
      }
      if (flow_.count < 1.0) {
        pc = *end + 1;
        return {};
      }
      if (stack_.size() >= k_max_call_depth) {
        fatal_ = true;
        return error(b.line, flow_.col,
                     fmt::format("calls and repeats nest deeper than {} levels", k_max_call_depth));
      }
      CallFrame f;
      f.kind = FlowKind::Repeat;
      f.label = flow_.label;
      f.shown = flow_.shown;
      f.start = pc + 1;
      f.ret = *end + 1;
      f.remaining = flow_.count - 1.0;
      f.call_line = b.line;
      stack_.push_back(std::move(f));
      ++pc;
      return {};
    }
    case FlowKind::EndRepeat: {
      if (stack_.empty() || stack_.back().kind != FlowKind::Repeat ||
          stack_.back().label != flow_.label) {
        return error(b.line, flow_.col, fmt::format("{} endrepeat without {} repeat", flow_.shown, flow_.shown));
      }
      CallFrame& f = stack_.back();
      if (f.remaining >= 1.0) {
        f.remaining -= 1.0;
        pc = f.start;
      } else {
        pc = f.ret;
        stack_.pop_back();
      }
      return {};
    }
  }
  return {};
}

Result<void> Reader::call(std::size_t& pc, const Block& b) {
  const int ln = b.line;
  double count = 1.0;
  if (d_ == Dialect::Fanuc) {  // M98 P<number> [L<count>], or P<count><4-digit number>
    if (!b.has('P')) return error(ln, flow_.col, "M98 needs P<program number>");
    const double p = b.get('P');
    if (!is_integer_count(p) || p > 99999999.0) {
      return error(ln, b.column('P'), fmt::format("M98 P{:g}: P must be a whole program number", p));
    }
    double number = p;
    if (b.has('L')) {
      count = b.get('L');
      if (!is_integer_count(count) || count > 9999.0) {
        return error(ln, b.column('L'),
                     fmt::format("M98 L{:g}: L (the repeat count) must be a whole number in [0, 9999]", count));
      }
    } else if (p > 9999.0) {
      count = std::floor(p / 10000.0);
      number = p - count * 10000.0;
    }
    flow_.label = fmt::format("O{}", static_cast<long>(number));
    flow_.shown = fmt::format("O{:04d}", static_cast<long>(number));
  } else if (d_ == Dialect::Siemens) {
    if (b.has('P')) {
      count = b.get('P');
      if (!is_integer_count(count) || count > 9999.0) {
        return error(ln, b.column('P'),
                     fmt::format("{} P{:g}: P (the number of runs) must be a whole number in [0, 9999]",
                                 flow_.shown, count));
      }
    }
  } else if (d_ == Dialect::Heidenhain && flow_.rep) {
    if (!is_integer_count(flow_.count) || flow_.count > 65534.0) {
      return error(ln, flow_.col, fmt::format("REP {:g}: at most 65534 repeats", flow_.count));
    }
  }
  const auto& index = labels();
  const auto it = index.find(flow_.label);
  if (it == index.end()) {
    return error(ln, flow_.col,
                 fmt::format("subprogram {} is not in this file (only subprograms defined in the "
                             "program's own file are read)",
                             flow_.shown));
  }
  const LabelDef& def = it->second;
  if (def.duplicate_line) {
    return error(ln, flow_.col,
                 fmt::format("{} is defined twice, at lines {} and {}", flow_.shown, def.line + 1,
                             def.duplicate_line));
  }
  if (def.has_args) {
    return refuse(ln, flow_.col,
                  fmt::format("the call of PROC {} (a subprogram with parameters)", flow_.shown));
  }
  if (d_ == Dialect::Heidenhain && flow_.rep) {
    if (def.line > pc) {
      return error(ln, flow_.col,
                   fmt::format("CALL {} REP: REP repeats the program section from {} (line {}) to "
                               "this block, so the label must come before it; call a subprogram "
                               "without REP",
                               flow_.shown, flow_.shown, def.line + 1));
    }
    auto [rep, fresh] = hh_repeats_.try_emplace(pc, flow_.count);
    if (rep->second >= 1.0) {
      rep->second -= 1.0;
      pc = def.line + 1;
    } else {
      hh_repeats_.erase(rep);  // done: the next pass through counts again
      ++pc;
    }
    return {};
  }
  if (count < 1.0) {  // Fanuc L0: not run
    ++pc;
    return {};
  }
  if (stack_.size() >= k_max_call_depth) {
    fatal_ = true;
    return error(ln, flow_.col,
                 fmt::format("subprogram calls nest deeper than {} levels (does {} call itself?)",
                             k_max_call_depth, flow_.shown));
  }
  CallFrame f;
  f.kind = FlowKind::Call;
  f.label = flow_.label;
  f.shown = flow_.shown;
  f.start = def.line + 1;
  f.ret = pc + 1;
  f.remaining = count - 1.0;
  f.call_line = ln;
  if (d_ == Dialect::Linuxcnc) {  // #1..#30 and names without '_' are local to the call
    f.locals = true;
    for (int k = 1; k <= 30; ++k) {
      f.saved.emplace_back(k, params_.get(k));
      params_.erase(k);
    }
    f.saved_names = params_.take_local_names();
    for (std::size_t k = 0; k < flow_.args.size(); ++k) {
      params_.set(ParamRef{static_cast<int>(k) + 1, {}}, flow_.args[k]);
    }
  }
  stack_.push_back(std::move(f));
  pc = stack_.back().start;
  return {};
}

Result<void> Reader::ret(std::size_t& pc) {
  const int ln = static_cast<int>(pc) + 1;
  if (d_ == Dialect::Linuxcnc) {
    while (!stack_.empty() && stack_.back().kind == FlowKind::Repeat) stack_.pop_back();  // return
  }
  if (stack_.empty()) {
    switch (d_) {
      case Dialect::Fanuc:
        return error(ln, flow_.col ? flow_.col : 1,
                     "M99 outside a subprogram (in a main program it starts it again: an endless "
                     "loop)");
      case Dialect::Siemens: stopped_ = true; return {};  // M17 or RET ends the main program
      case Dialect::Heidenhain: ++pc; return {};          // LBL 0 outside a call: a mark
      default:
        return error(ln, flow_.col, fmt::format("{} endsub or return outside a call", flow_.shown));
    }
  }
  CallFrame& f = stack_.back();
  if (d_ == Dialect::Linuxcnc && f.label != flow_.label) {
    return error(ln, flow_.col,
                 fmt::format("{} ends the subprogram, but {} was called", flow_.shown, f.shown));
  }
  if (f.remaining >= 1.0) {
    f.remaining -= 1.0;
    pc = f.start;
    return {};
  }
  pc = f.ret;
  if (f.locals) {
    for (const auto& [k, v] : f.saved) {
      if (v) {
        params_.set(ParamRef{k, {}}, *v);
      } else {
        params_.erase(k);
      }
    }
    params_.restore_local_names(std::move(f.saved_names));
  }
  stack_.pop_back();
  return {};
}

}  // namespace rotsync::nc::detail
