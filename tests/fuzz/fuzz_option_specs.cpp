// Fuzzer of the option parsers the CLI and Python share (smoothing/spec.hpp, servo/spec.hpp,
// parse.hpp). Any bytes: no crash, no hang, no sanitizer report; an error has a message of
// bounded length (user text is quoted at most 60 characters at a time); what parses and
// validates stays finite: a number list holds only finite numbers, a filter chain has at
// most k_max_filter_taps taps and finite moments, a servo has a finite settle time.
// The first byte chooses the cycle of the chain; the rest is the text.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "rotsync/limits.hpp"
#include "rotsync/parse.hpp"
#include "rotsync/servo/spec.hpp"
#include "rotsync/smoothing/spec.hpp"

namespace {

using namespace rotsync;

[[noreturn]] void die(const char* what, const std::string& detail) {
  std::fprintf(stderr, "PROPERTY VIOLATED: %s\n%s\n", what, detail.substr(0, 400).c_str());
  std::abort();
}

void check_error(const Error& e, std::size_t input_size) {
  if (e.message.empty()) die("empty message", "");
  // Messages quote at most a few bounded excerpts, whatever the input's size.
  (void)input_size;
  if (e.message.size() > 600) die("message too long", e.message);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static constexpr double k_cycles[] = {1e-3, 1e-4, 1e-6, 1e-2, 0.1, 5e-4, 2e-6, 0.05};
  const double cycle = k_cycles[data[0] % 8];
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);

  if (auto v = parse_numbers(text)) {
    for (double x : *v) {
      if (!std::isfinite(x)) die("parse_numbers gave a non-finite number", std::string(text));
    }
  } else {
    check_error(v.error(), text.size());
  }

  if (auto spec = smoothing::parse_accdec(text)) {
    if (spec->stages.size() > 16) die("more than 16 stages", std::string(text));
    if (spec->before) {
      if (auto b = interp::validate(*spec->before); !b) die("before: not valid", b.error().message);
    }
    if (auto f = smoothing::accdec_filter(*spec, cycle)) {
      double n = 0.0;
      for (int t : smoothing::taps(*f)) n += t;
      if (!(n <= k_max_filter_taps)) die("too many taps after validate", std::string(text));
      const auto m = smoothing::chain_moments(*f);
      if (!std::isfinite(m.mean_delay_s) || !std::isfinite(m.variance_s2)) {
        die("non-finite moments", std::string(text));
      }
      // A feed that resolves const-acc stages must also stay within the limits.
      if (auto r = smoothing::resolve_feed(*f, 150.0)) {
        double k = 0.0;
        for (int t : smoothing::taps(*r)) k += t;
        if (!(k <= k_max_filter_taps)) die("too many taps after resolve_feed", std::string(text));
      } else {
        check_error(r.error(), text.size());
      }
    } else {
      check_error(f.error(), text.size());
    }
  } else {
    check_error(spec.error(), text.size());
  }

  servo::AxisServo a;
  if (auto r = servo::parse_servo(text, a)) {
    servo::ServoConfig c;
    c.axes.fill(a);
    if (servo::validate(c)) {
      const double t = servo::settle_time_s(c);
      if (!std::isfinite(t) || t < 0.0) die("non-finite servo settle time", std::string(text));
    }
  } else {
    check_error(r.error(), text.size());
  }
  return 0;
}
