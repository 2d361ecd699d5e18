// The simulator's and the interpolator's block fast paths (issue 25): on a straight run the
// closest point of each cycle is taken in one loop over the block instead of a search, the
// reference pose of programmed angles likewise, and the interpolator fills a block segment
// by segment. Checked against what does not share their code: the projection onto the line
// (a closed form), the interpolator's cycle-by-cycle `next`, and the reversal accumulator
// fed sample by sample; the columns a block sink reads are the Samples' fields.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include "rotsync/analysis/axis_loads.hpp"
#include "rotsync/analysis/reversal.hpp"
#include "rotsync/interp/interpolator.hpp"
#include "rotsync/kinematics/catalog.hpp"
#include "rotsync/sim/simulator.hpp"
#include "rotsync/testpiece/reversal.hpp"

namespace rotsync {
namespace {

/// One straight segment along +X, with programmed angles (C turns) or without.
Path straight_line(bool programmed) {
  std::vector<PathPoint> pts(2);
  pts[0].tip = Vec3(-40, 5, 0);
  pts[1].tip = Vec3(60, 5, 0);
  pts[1].feed_mm_s = 50.0;  // 2 s
  if (programmed) {
    pts[0].rotary = std::array<double, 2>{0.0, 0.0};
    pts[1].rotary = std::array<double, 2>{0.0, 0.3};
  }
  return make_path(pts).value_or_throw();
}

// Every cycle's nearest point of a single straight segment is the tip's projection onto it:
// distance |(p − a) × e|, path length (p − a)·e (within the segment: the filters only lag).
void expect_projection(bool programmed, smoothing::Scheme scheme) {
  SCOPED_TRACE(::testing::Message()
               << "programmed " << programmed << " scheme " << static_cast<int>(scheme));
  const kinematics::Machine m = kinematics::paper_machine();
  const Path path = straight_line(programmed);
  SimConfig sim;
  sim.scheme = scheme;
  const Vec3 a = path.points[0].tip;
  const Vec3 e = (path.points[1].tip - a).normalized();
  std::size_t n = 0;
  double worst_d = 0.0, worst_s = 0.0;
  auto st = simulate_blocks(path, m, sim, [&](std::span<const Sample> block) {
    for (const Sample& s : block) {
      const Vec3 d = s.tip - a;
      const double along = d.dot(e);
      worst_d = std::max(worst_d, std::abs(s.distance_mm - d.cross(e).norm()));
      worst_s = std::max(worst_s, std::abs(s.s_near_mm - std::clamp(along, 0.0, 100.0)));
      EXPECT_EQ(s.near_segment, 1u);
      ++n;
    }
  });
  ASSERT_TRUE(st) << st.error().message;
  EXPECT_EQ(n, st->cycles);
  EXPECT_GT(n, 2000u);
  EXPECT_LT(worst_d, 1e-9);
  EXPECT_LT(worst_s, 1e-9);
}

TEST(BlockFastPaths, ClosestPointOnAStraightSegmentIsTheProjection) {
  for (bool programmed : {false, true}) {
    for (auto scheme : {smoothing::Scheme::Mcs, smoothing::Scheme::Wcs}) {
      expect_projection(programmed, scheme);
    }
  }
}

// The programmed angles' reference on the segment is linear in s (rotary_at's closed form).
TEST(BlockFastPaths, ProgrammedReferenceAnglesAreLinearInPathLength) {
  const kinematics::Machine m = kinematics::paper_machine();
  const Path path = straight_line(true);
  std::size_t n = 0;
  auto st = simulate_blocks(path, m, SimConfig{}, [&](std::span<const Sample> block) {
    for (const Sample& s : block) {
      const double f = std::clamp(s.s_ref_mm / 100.0, 0.0, 1.0);
      ASSERT_NEAR(s.ref[4], 0.3 * f, 1e-12) << s.t_s;
      ASSERT_NEAR(s.ref[3], 0.0, 1e-15) << s.t_s;
      ++n;
    }
  });
  ASSERT_TRUE(st) << st.error().message;
  EXPECT_EQ(n, st->cycles);
}

// next_block's and next_columns' segment runs give next's samples, bit for bit, across dwells,
// exact stops and zero-length segments, whatever the block size.
TEST(BlockFastPaths, InterpolatorBlocksEqualItsCycleByCycleSamples) {
  std::vector<PathPoint> pts(6);
  pts[1].tip = Vec3(10, 0, 0), pts[1].feed_mm_s = 10.0, pts[1].dwell_s = 0.0125;
  pts[2].tip = Vec3(10, 0, 0), pts[2].feed_mm_s = 5.0;  // zero length
  pts[3].tip = Vec3(10, 7.3, 0), pts[3].feed_mm_s = 40.0, pts[3].exact_stop = true;
  pts[3].motion = Motion::Rapid;
  pts[4].tip = Vec3(0, 7.3, 1), pts[4].feed_mm_s = 33.3;
  pts[5].tip = Vec3(0, 0, 1), pts[5].feed_mm_s = 12.5, pts[5].dwell_s = 0.1;
  const Path p = make_path(pts).value_or_throw();
  const interp::InterpConfig cfg{0.001, 0.05, 0.02};
  interp::Interpolator one(p, cfg);
  std::vector<interp::RefSample> want;
  for (interp::RefSample r; one.next(r);) want.push_back(r);
  ASSERT_EQ(want.size(), one.cycle_count());
  for (std::size_t size : {1u, 7u, 9u, 256u}) {
    SCOPED_TRACE(size);
    interp::Interpolator blocks(p, cfg);
    std::vector<interp::RefSample> got(want.size() + size);
    std::size_t n = 0;
    while (const std::size_t k = blocks.next_block(got.data() + n, size)) n += k;
    ASSERT_EQ(n, want.size());
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_EQ(got[i].index, want[i].index) << i;
      ASSERT_EQ(got[i].t_s, want[i].t_s) << i;
      ASSERT_EQ(got[i].s_mm, want[i].s_mm) << i;
      ASSERT_EQ(got[i].segment, want[i].segment) << i;
    }
    // And as columns (four cycles at a time where they stay on one segment).
    interp::Interpolator columns(p, cfg);
    std::vector<std::size_t> index(want.size() + size), segment(want.size() + size);
    std::vector<double> t(want.size() + size), s(want.size() + size);
    n = 0;
    while (const std::size_t k = columns.next_columns(
               interp::RefColumns{index.data() + n, t.data() + n, s.data() + n, segment.data() + n},
               size)) {
      n += k;
    }
    ASSERT_EQ(n, want.size());
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_EQ(index[i], want[i].index) << i;
      ASSERT_EQ(t[i], want[i].t_s) << i;
      ASSERT_EQ(s[i], want[i].s_mm) << i;
      ASSERT_EQ(segment[i], want[i].segment) << i;
    }
  }
}

// The accumulator fed a block at a time (window by window) sums what it sums fed sample by
// sample: the same plateaus, spreads and tilts, bit for bit.
TEST(BlockFastPaths, ReversalWindowsByBlockEqualThemSampleBySample) {
  const kinematics::Machine m = kinematics::paper_machine();
  testpiece::ReversalConfig t;
  SimConfig sim = analysis::reversal_sim_config(t, SimConfig{});
  const Path path = testpiece::reversal_path(t, m).value_or_throw();
  analysis::ReversalAccumulator by_block(t, sim.filter, 0.0), by_sample(t, sim.filter, 0.0);
  sim.servo = servo::ServoConfig{};
  auto st = simulate_blocks(path, m, sim, [&](std::span<const Sample> block) {
    by_block.add_block(block);
    for (const Sample& s : block) by_sample.add(s);
  });
  ASSERT_TRUE(st) << st.error().message;
  const analysis::ReversalSummary a = by_block.finish(*st), b = by_sample.finish(*st);
  ASSERT_TRUE(a.plateau_before_mm && b.plateau_before_mm);
  EXPECT_EQ(*a.plateau_before_mm, *b.plateau_before_mm);
  EXPECT_EQ(*a.plateau_after_mm, *b.plateau_after_mm);
  EXPECT_EQ(a.plateau_before_spread_mm, b.plateau_before_spread_mm);
  EXPECT_EQ(a.plateau_after_spread_mm, b.plateau_after_spread_mm);
  EXPECT_EQ(a.plateau_before_tilt, b.plateau_before_tilt);
  EXPECT_EQ(a.plateau_after_tilt_u, b.plateau_after_tilt_u);
  ASSERT_TRUE(a.plateau_before_act_mm && b.plateau_before_act_mm);
  EXPECT_EQ(*a.plateau_before_act_mm, *b.plateau_before_act_mm);
  EXPECT_EQ(*a.plateau_after_act_mm, *b.plateau_after_act_mm);
}

// run_columns hands over, per block, the columns of the very samples run_blocks builds (with
// a servo: the actual error too), and the axis loads read from them equal those from Samples.
TEST(BlockFastPaths, ColumnsAreTheSamplesFields) {
  const kinematics::Machine m = kinematics::paper_machine();
  testpiece::ReversalConfig t;
  t.blocks_per_half = 3;
  SimConfig sim = analysis::reversal_sim_config(t, SimConfig{});
  sim.servo = servo::ServoConfig{};
  const Path path = testpiece::reversal_path(t, m).value_or_throw();
  auto run = Simulator::create(path, m, sim);
  ASSERT_TRUE(run) << run.error().message;
  analysis::AxisLoadAccumulator from_columns(m, sim.filter.cycle_s),
      from_samples(m, sim.filter.cycle_s);
  std::vector<double> t_s, err, err_act;
  std::vector<int> line, ref_line;
  std::vector<bool> rapid;
  std::array<std::vector<double>, 5> cmd;
  std::vector<Sample> samples;
  auto st = run->run_columns(
      [&](const SampleColumns& c) {
        ASSERT_NE(c.error_act_mm, nullptr);
        for (std::size_t k = 0; k < c.n; ++k) {
          t_s.push_back(c.t_s[k]), err.push_back(c.error_mm[k]);
          err_act.push_back(c.error_act_mm[k]), line.push_back(c.line[k]);
          ref_line.push_back(c.ref_line[k]), rapid.push_back(c.rapid[k]);
          for (std::size_t a = 0; a < 5; ++a) cmd[a].push_back(c.cmd[a][k]);
        }
        from_columns.add_columns(c);
      },
      [&](std::span<const Sample> b) {
        samples.insert(samples.end(), b.begin(), b.end());
        from_samples.add_block(b);
      });
  ASSERT_TRUE(st) << st.error().message;
  ASSERT_EQ(samples.size(), st->cycles);
  ASSERT_EQ(t_s.size(), samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const Sample& s = samples[i];
    ASSERT_EQ(t_s[i], s.t_s) << i;
    ASSERT_EQ(err[i], s.error_mm) << i;
    ASSERT_EQ(err_act[i], s.error_act_mm) << i;
    ASSERT_EQ(line[i], s.line) << i;
    ASSERT_EQ(ref_line[i], s.ref_line) << i;
    ASSERT_EQ(rapid[i], s.rapid) << i;
    for (std::size_t a = 0; a < 5; ++a) ASSERT_EQ(cmd[a][i], s.cmd[a]) << i;
  }
  const analysis::AxisLoads a = from_columns.finish(), b = from_samples.finish();
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(a.axis[i].velocity.value, b.axis[i].velocity.value);
    EXPECT_EQ(a.axis[i].velocity.t_s, b.axis[i].velocity.t_s);
    EXPECT_EQ(a.axis[i].accel.value, b.axis[i].accel.value);
    EXPECT_EQ(a.axis[i].jerk.value, b.axis[i].jerk.value);
    EXPECT_EQ(a.axis[i].min_pos, b.axis[i].min_pos);
    EXPECT_EQ(a.axis[i].max_pos, b.axis[i].max_pos);
  }
  EXPECT_EQ(a.exceedances.size(), b.exceedances.size());
  EXPECT_GT(a.axis[4].velocity.value, 0.0);  // C turns
}

/// Every Sample of a run handed over in blocks (stage 4 cycle by cycle), and its stats.
std::vector<Sample> samples_of(const Path& path, const kinematics::Machine& m, const SimConfig& sim,
                               SimStats& stats) {
  std::vector<Sample> samples;
  Simulator run = Simulator::create(path, m, sim).value_or_throw();
  stats = run.run_blocks([&](std::span<const Sample> b) {
               samples.insert(samples.end(), b.begin(), b.end());
             })
              .value_or_throw();
  return samples;
}

// Without samples or a servo, stage 4 takes a block whose closest points are known at once
// (Simulator::measure_block); the reference is the same run handing Samples over, which
// measures cycle by cycle: equal stats and columns, on a path with a rapid move (left out of
// the largest error), straight feed moves in two directions, blocks that span two segments,
// with and without an error direction.
TEST(BlockFastPaths, StageFourOfABlockEqualsTheCycleByCycleRun) {
  const kinematics::Machine m = kinematics::paper_machine();
  std::vector<PathPoint> pts(4);
  pts[0].tip = Vec3(-40, 5, 0);
  pts[1].tip = Vec3(-10, 5, 0), pts[1].motion = Motion::Rapid, pts[1].feed_mm_s = 200.0;
  pts[1].exact_stop = true, pts[1].source_line = 2;
  pts[2].tip = Vec3(50, 5, 0), pts[2].feed_mm_s = 40.0, pts[2].source_line = 3;
  pts[3].tip = Vec3(50, 65, 0), pts[3].feed_mm_s = 60.0, pts[3].source_line = 4;
  pts[3].block_number = 40;
  const Path path = make_path(pts).value_or_throw();
  for (const bool with_dir : {false, true}) {
    SCOPED_TRACE(with_dir);
    SimConfig sim;
    sim.scheme = smoothing::Scheme::Wcs;
    if (with_dir) sim.error_dir = Vec3(0.6, 0.8, 0.0);
    SimStats sa;
    const std::vector<Sample> samples = samples_of(path, m, sim, sa);
    std::vector<double> err;
    std::vector<int> line, ref_line;
    std::vector<bool> rapid;
    auto b = Simulator::create(path, m, sim);
    ASSERT_TRUE(b) << b.error().message;
    auto sb = b->run_columns([&](const SampleColumns& c) {
      for (std::size_t k = 0; k < c.n; ++k) {
        err.push_back(c.error_mm[k]), line.push_back(c.line[k]);
        ref_line.push_back(c.ref_line[k]), rapid.push_back(c.rapid[k]);
      }
    });
    ASSERT_TRUE(sb) << sb.error().message;
    EXPECT_EQ(sb->cycles, sa.cycles);
    EXPECT_EQ(sb->rapid_cycles, sa.rapid_cycles);
    EXPECT_GT(sa.rapid_cycles, 0u);
    EXPECT_EQ(sb->max_abs_error_mm, sa.max_abs_error_mm);
    EXPECT_GT(sa.max_abs_error_mm, 0.0);
    EXPECT_EQ(sb->max_abs_error_t_s, sa.max_abs_error_t_s);
    EXPECT_EQ(sb->max_abs_error_s_mm, sa.max_abs_error_s_mm);
    EXPECT_EQ(sb->max_abs_error_line, sa.max_abs_error_line);
    EXPECT_EQ(sb->max_abs_error_block, sa.max_abs_error_block);
    ASSERT_EQ(err.size(), samples.size());
    for (std::size_t i = 0; i < samples.size(); ++i) {
      ASSERT_EQ(err[i], samples[i].error_mm) << i;
      ASSERT_EQ(line[i], samples[i].line) << i;
      ASSERT_EQ(ref_line[i], samples[i].ref_line) << i;
      ASSERT_EQ(rapid[i], samples[i].rapid) << i;
    }
  }
}

// Fine blocks (0.1 mm, each its own NC line and N number, small kinks, programmed angles,
// a cycle or so per block): the closest points of a block come from `closest_points`, the
// reference pose from the generator's segment, and stage 4 from a block (measure_block) or
// cycle by cycle (measure, when Samples are handed over). Both runs agree to the bit, each
// cycle's distance is the brute-force minimum over the segments, its line and N number are
// those of its nearest segment, and the reference angles are the path's at s.
TEST(BlockFastPaths, FineBlocksAgreeWithBruteForceAndTheCycleByCycleRun) {
  const kinematics::Machine m = kinematics::paper_machine();
  std::vector<PathPoint> pts(1500);
  Vec3 pos(-60.0, 10.0, 5.0), dir(1.0, 0.0, 0.0);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    pts[i].tip = pos;
    pts[i].feed_mm_s = 80.0;  // 0.8 blocks per 1 ms cycle
    pts[i].source_line = static_cast<int>(i) + 10;
    pts[i].block_number = 10 * static_cast<int>(i);
    pts[i].rotary = std::array<double, 2>{0.0, 1e-3 * static_cast<double>(i % 700)};
    const double kink = (i % 37 == 0 ? 2e-3 : -3e-4);
    dir = Vec3(dir.x() - kink * dir.y(), dir.y() + kink * dir.x(), 0.0).normalized();
    pos += 0.1 * dir;
  }
  const Path path = make_path(pts).value_or_throw();
  SimConfig sim;
  sim.scheme = smoothing::Scheme::Mcs;
  SimStats sa;
  const std::vector<Sample> samples = samples_of(path, m, sim, sa);
  std::vector<double> err;
  std::vector<int> line;
  std::vector<std::size_t> near;
  auto b = Simulator::create(path, m, sim);
  ASSERT_TRUE(b) << b.error().message;
  auto sb = b->run_columns([&](const SampleColumns& c) {
    for (std::size_t k = 0; k < c.n; ++k) {
      err.push_back(c.error_mm[k]), line.push_back(c.line[k]), near.push_back(c.near_segment[k]);
    }
  });
  ASSERT_TRUE(sb) << sb.error().message;
  EXPECT_EQ(sb->cycles, sa.cycles);
  EXPECT_EQ(sb->max_abs_error_mm, sa.max_abs_error_mm);
  EXPECT_GT(sa.max_abs_error_mm, 1e-4);
  EXPECT_EQ(sb->max_abs_error_t_s, sa.max_abs_error_t_s);
  EXPECT_EQ(sb->max_abs_error_s_mm, sa.max_abs_error_s_mm);
  EXPECT_EQ(sb->max_abs_error_line, sa.max_abs_error_line);
  EXPECT_EQ(sb->max_abs_error_block, sa.max_abs_error_block);
  EXPECT_EQ(sa.max_abs_error_block, 10 * (sa.max_abs_error_line - 10));
  ASSERT_EQ(err.size(), samples.size());
  std::size_t hint = 1, segments_seen = 0, last = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const Sample& s = samples[i];
    ASSERT_EQ(err[i], s.error_mm) << i;
    ASSERT_EQ(line[i], s.line) << i;
    ASSERT_EQ(near[i], s.near_segment) << i;
    ASSERT_EQ(s.line, path.points[s.near_segment].source_line) << i;
    // The distance: the least over every segment (the path does not come back near itself).
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 1; k < path.size(); ++k) {
      const Vec3 p0 = path.points[k - 1].tip, ab = path.points[k].tip - p0;
      const double u = std::clamp((s.tip - p0).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      best = std::min(best, (s.tip - (p0 + u * ab)).norm());
    }
    ASSERT_NEAR(s.distance_mm, best, 1e-12) << i;
    // The reference angles: the path's programmed angles at the reference's s.
    const PathPosition q = position_at(path, s.s_ref_mm, hint);
    const std::array<double, 2> r = rotary_at(path, q);
    ASSERT_EQ(s.ref[3], r[0]) << i;
    ASSERT_EQ(s.ref[4], r[1]) << i;
    segments_seen += s.near_segment != last;
    last = s.near_segment;
  }
  EXPECT_GT(segments_seen, 1000u);  // a new nearest segment nearly every cycle
}

}  // namespace
}  // namespace rotsync
