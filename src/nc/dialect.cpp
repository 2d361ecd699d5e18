#include "rotsync/nc/dialect.hpp"

#include <algorithm>
#include <cctype>
#include <string>

#include "rotsync/named.hpp"

namespace rotsync::nc {

constexpr Named<Dialect> k_dialects[] = {{Dialect::Auto, "auto"},
                                         {Dialect::Fanuc, "fanuc"},
                                         {Dialect::Siemens, "siemens"},
                                         {Dialect::Heidenhain, "heidenhain"},
                                         {Dialect::Linuxcnc, "linuxcnc"}};

std::string_view to_string(Dialect d) noexcept { return name_of(k_dialects, d, "auto"); }

std::optional<Dialect> parse_dialect(std::string_view s) noexcept {
  return parse_named(k_dialects, s);
}

namespace {

bool contains(std::string_view hay, std::string_view needle) {
  return hay.find(needle) != std::string_view::npos;
}

}  // namespace

Dialect detect_dialect(std::string_view text) noexcept {
  std::string up(text.substr(0, std::min<std::size_t>(text.size(), 65536)));
  std::transform(up.begin(), up.end(), up.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  if (const auto p = up.find("ROTSYNC DIALECT="); p != std::string::npos) {
    std::string name;
    for (std::size_t i = p + 16; i < up.size() && std::isalpha(static_cast<unsigned char>(up[i]));
         ++i) {
      name += static_cast<char>(std::tolower(static_cast<unsigned char>(up[i])));
    }
    if (auto d = parse_dialect(name); d && *d != Dialect::Auto) return *d;
  }
  if (contains(up, "BEGIN PGM") || contains(up, "FUNCTION TCPM")) return Dialect::Heidenhain;
  if (contains(up, "TRAORI") || contains(up, "TRAFOOF") || contains(up, "G71") ||
      contains(up, "M17")) {
    return Dialect::Siemens;
  }
  if (contains(up, "G43.4") || contains(up, "G43.5")) return Dialect::Fanuc;
  if (contains(up, "G64 P") || contains(up, "#<") || contains(up, "O<")) return Dialect::Linuxcnc;
  return Dialect::Fanuc;
}

Dialect detect_dialect(std::string_view text, std::string_view file_name) noexcept {
  std::string head(text.substr(0, std::min<std::size_t>(text.size(), 65536)));
  std::transform(head.begin(), head.end(), head.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  if (head.find("ROTSYNC DIALECT=") == std::string::npos) {
    const auto dot = file_name.rfind('.');
    std::string ext(dot == std::string_view::npos ? std::string_view() : file_name.substr(dot + 1));
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == "ngc") return Dialect::Linuxcnc;
    if (ext == "h") return Dialect::Heidenhain;
    if (ext == "mpf" || ext == "spf") return Dialect::Siemens;
  }
  return detect_dialect(text);
}

double rotary_word_sign(Dialect dialect, const kinematics::Machine& m, int index) noexcept {
  if (dialect != Dialect::Linuxcnc) return 1.0;
  const kinematics::RotaryAxis& ax = m.rotary[static_cast<std::size_t>(index)];
  const int k = ax.name == 'A' ? 0 : ax.name == 'B' ? 1 : 2;
  return ax.direction[k] < 0.0 ? -1.0 : 1.0;
}

}  // namespace rotsync::nc
