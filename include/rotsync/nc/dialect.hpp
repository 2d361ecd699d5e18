#pragma once
/// \file dialect.hpp
/// The NC dialects rotsync writes and reads.
///
/// | dialect      | control                         | tool center point control             |
/// |--------------|---------------------------------|---------------------------------------|
/// | `fanuc`      | Fanuc 30i/31i-B5                | G43.4 H_ (angles), G43.5 H_ (vector I J K),
/// G49 off | | `siemens`    | Siemens 840D sl                 | TRAORI ... TRAFOOF | | `heidenhain`
/// | Heidenhain TNC 640, Klartext    | FUNCTION TCPM ... / FUNCTION RESET TCPM (M128/M129) | |
/// `linuxcnc`   | LinuxCNC 2.9, xyzbc-trt-kins    | always on (world = table frame)       |
///
/// Rotary angles are the machine's own angles (its `RotaryAxis::direction`), except in
/// `linuxcnc`, whose xyzbc-trt-kins fixes +A, +B, +C as right-hand rotations of the
/// workpiece about +X, +Y, +Z: a word value there is `sign · angle` with
/// sign = the sign of `direction · (+X|+Y|+Z)` (−1 for both axes of the paper's machine).

#include <optional>
#include <string_view>

#include "rotsync/kinematics/machine.hpp"

namespace rotsync::nc {

/// An NC dialect. `Auto` (reading only) detects it from the text.
enum class Dialect { Auto, Fanuc, Siemens, Heidenhain, Linuxcnc };

/// "auto", "fanuc", "siemens", "heidenhain", "linuxcnc".
[[nodiscard]] std::string_view to_string(Dialect d) noexcept;
/// Inverse of `to_string`; std::nullopt for anything else.
[[nodiscard]] std::optional<Dialect> parse_dialect(std::string_view s) noexcept;

/// The dialect of a program's text: a `ROTSYNC DIALECT=...` header comment if present, else
/// the first telling construct (BEGIN PGM, TRAORI, G43.4/G43.5, ...), else `Fanuc` (plain
/// ISO 6983 G-code). Looks at the first 64 KiB only.
[[nodiscard]] Dialect detect_dialect(std::string_view text) noexcept;

/// Same, with the file name's extension taking precedence over the constructs (but not over
/// the header comment): `.ngc` LinuxCNC, `.h` Heidenhain, `.mpf`/`.spf` Siemens.
[[nodiscard]] Dialect detect_dialect(std::string_view text, std::string_view file_name) noexcept;

/// Sign of a machine rotary angle as written in `dialect`: −1/+1 for `Linuxcnc` (see the file
/// comment), +1 for every other dialect. `index` is 0 (R1) or 1 (R2).
[[nodiscard]] double rotary_word_sign(Dialect dialect, const kinematics::Machine& m,
                                      int index) noexcept;

}  // namespace rotsync::nc
