// Kinematics against a real controller: LinuxCNC 2.9 xyzbc-trt-kins (all offsets 0) logged
// the world position (wx..wc) and its inverse kinematics (Xc..Cc) every servo cycle
// (tests/data/linuxcnc/README.md). Our linuxcnc-xyzbc-trt-zero must reproduce them.
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "rotsync/kinematics/catalog.hpp"

namespace rotsync::kinematics {
namespace {

constexpr double k_log_tol_mm = 5e-6;  // the log prints 6 decimals (mm and deg)

TEST(LinuxcncLog, InverseAndForwardKinematicsReproduceTheLoggedJoints) {
  const std::string path = std::string(ROTSYNC_SOURCE_DIR) + "/tests/data/linuxcnc/c_reversal.csv";
  std::ifstream in(path);
  ASSERT_TRUE(in.is_open()) << "cannot read " << path;
  const Machine m = *builtin_machine("linuxcnc-xyzbc-trt-zero");
  std::string line;
  std::getline(in, line);  // header
  ASSERT_EQ(line.rfind("t,X,Y,Z,B,C,Xc,Yc,Zc,Bc,Cc,wx,wy,wz,wb,wc", 0), 0u) << line;
  int rows = 0, moving = 0;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
    ASSERT_GE(v.size(), 16u);
    const Vec3 w(v[11], v[12], v[13]);
    const double b = deg_to_rad(v[14]), c = deg_to_rad(v[15]);
    const Vec3 j = linear_for(m, w, b, c);
    EXPECT_NEAR(j.x(), v[6], k_log_tol_mm) << "t = " << v[0];
    EXPECT_NEAR(j.y(), v[7], k_log_tol_mm) << "t = " << v[0];
    EXPECT_NEAR(j.z(), v[8], k_log_tol_mm) << "t = " << v[0];
    Axes5 a;
    a.v = {v[6], v[7], v[8], deg_to_rad(v[9]), deg_to_rad(v[10])};
    EXPECT_LT((forward_tip(m, a) - w).norm(), 2 * k_log_tol_mm) << "t = " << v[0];
    if (std::abs(v[15]) > 1.0) ++moving;
    ++rows;
  }
  EXPECT_GT(rows, 2000);
  EXPECT_GT(moving, 1000);  // C really turned
}

}  // namespace
}  // namespace rotsync::kinematics
