#pragma once
// Size and seed of the property tests, set on the test binary's command line:
//   test_kinematics --count=N --seed=S [gtest options]
#include <cstdint>

namespace rotsync::test {

struct PropertyArgs {
  int count = 200;              ///< random poses per machine
  std::uint64_t seed = 20240601;
};

/// The values parsed by main (test_main.cpp).
PropertyArgs& property_args();

}  // namespace rotsync::test
