#pragma once
/// \file markers.hpp
/// The machine-readable header comments by which a program says which test it is, written by
/// `rotsync generate` and read back by `rotsync simulate` (from nc::Program::header_comments).

#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "rotsync/testpiece/reversal.hpp"
#include "rotsync/testpiece/singularity.hpp"

namespace rotsync::testpiece {

/// The header comment text of a reversal test (without comment delimiters):
/// "ROTSYNC REVERSAL AXIS=C FEED=9180 X0=121.286 YSTART=-91.8 LENGTH=183.6 PEAK=45 BLOCKS=1".
[[nodiscard]] std::string reversal_marker(const ReversalConfig& cfg);

/// Parse the text of `reversal_marker` (std::nullopt if `comment` is not one).
[[nodiscard]] std::optional<ReversalConfig> parse_reversal_marker(std::string_view comment);

/// The header comment of the near-singularity test: "ROTSYNC SINGULARITY FEED=1000 TILT=0.1
/// LENGTH=60 Y=2 RADIUS=3 TRANSITION=1 BLOCKS=240" (BLOCKS = the transition blocks written,
/// never 0, so the test does not depend on the cycle).
[[nodiscard]] std::string singularity_marker(const SingularityConfig& cfg);

/// Parse the text of `singularity_marker` (std::nullopt if not one, or not a valid test).
[[nodiscard]] std::optional<SingularityConfig> parse_singularity_marker(std::string_view comment);

/// The first reversal (singularity) marker among a program's header comments, if any.
[[nodiscard]] std::optional<ReversalConfig> find_reversal_marker(
    std::span<const std::string> comments);
[[nodiscard]] std::optional<SingularityConfig> find_singularity_marker(
    std::span<const std::string> comments);

}  // namespace rotsync::testpiece
