#pragma once
/// \file spec.hpp
/// The acc/dec spec language, one text for the CLI (`--accdec`, `--axis-accdec`) and Python:
/// stages joined by '+', each FAMILY:VALUES —
///   fir:T1,T2,...   moving averages of T s          exp:T   first-order lag, T s
///   bell:T          raised-cosine FIR of T s         const-acc:A  moving average T = F/A
///   before:acc=A,jerk=J[,axis-limits=0|1]  S-curve feed profile before interpolation
/// Ranges are those of `validate(FilterConfig)` and `validate(FeedProfileConfig)`; errors say
/// what is wrong in the spec's own words (no option names: a front end prefixes its own).

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rotsync/error.hpp"
#include "rotsync/parse.hpp"
#include "rotsync/interp/feed_profile.hpp"
#include "rotsync/smoothing/filter.hpp"

namespace rotsync::smoothing {

/// A parsed acc/dec spec: the optional profile before interpolation and the filter stages
/// after it (empty: none, the identity).
struct AccDecSpec {
  std::optional<interp::FeedProfileConfig> before;
  std::vector<Stage> stages;
};

/// Parse a spec (syntax, finite numbers, the ranges of the profile before interpolation).
/// Stage values are range-checked by `accdec_filter` against the cycle.
[[nodiscard]] Result<AccDecSpec> parse_accdec(std::string_view text);

/// The filter chain of a spec at a cycle, validated (`validate(FilterConfig)`): a spec with
/// no stage after interpolation gives the identity (one moving average of one cycle).
[[nodiscard]] Result<FilterConfig> accdec_filter(const AccDecSpec& spec, double cycle_s);

}  // namespace rotsync::smoothing
