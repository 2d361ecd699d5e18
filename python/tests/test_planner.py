"""The planned scheme from Python: PlannerConfig on SimConfig, the plan's statistics, and
the commanded axes' finite differences against the machine's limits."""
import math
import pickle

import numpy as np
import pytest

import rotsync

F9180 = 9180.0


def planned_run(tol_mm, rtol_rad):
    m = rotsync.paper_machine()
    cfg = rotsync.ReversalConfig(feed_mm_min=F9180)
    sim = rotsync.reversal_sim_config(cfg, rotsync.SimConfig())
    sim.scheme = rotsync.Scheme.Planned
    sim.planner = rotsync.PlannerConfig(tolerance_mm=tol_mm, rotary_tolerance_rad=rtol_rad)
    return m, rotsync.simulate(rotsync.reversal_path(cfg, m), m, sim)


def test_planner_config_fields_pickle_and_ranges():
    p = rotsync.PlannerConfig(tolerance_mm=0.02, rotary_tolerance_rad=0.003, grid_mm=0.25, max_repairs=10)
    assert (p.tolerance_mm, p.rotary_tolerance_rad, p.grid_mm, p.max_repairs) == (0.02, 0.003, 0.25, 10)
    q = pickle.loads(pickle.dumps(p))
    assert (q.tolerance_mm, q.rotary_tolerance_rad, q.grid_mm, q.max_repairs) == (0.02, 0.003, 0.25, 10)
    assert rotsync.PlannerConfig().tolerance_mm == 0.01  # the CLI's --tolerance default
    assert rotsync.PlannerConfig().rotary_tolerance_rad == pytest.approx(math.radians(0.1))
    with pytest.raises(rotsync.Error):
        rotsync.validate(rotsync.PlannerConfig(rotary_tolerance_rad=0.3))
    s = rotsync.SimConfig(scheme=rotsync.Scheme.Planned, planner=p)
    assert s.planner.grid_mm == 0.25
    assert pickle.loads(pickle.dumps(s)).planner.max_repairs == 10
    assert rotsync.smoothing.PlannerConfig is rotsync.PlannerConfig


def test_planned_reversal_uses_the_tolerances_and_keeps_every_axis_within_its_limits():
    rtol = math.radians(0.5)
    m, r = planned_run(0.01, rtol)
    plan = r.stats.plan
    assert plan is not None and plan.verified
    assert plan.rotary_tolerance_rad == rtol
    assert 0 < plan.max_orientation_deviation_rad <= rtol * (1 + 1e-9)
    assert plan.max_tip_deviation_mm < 1e-12  # the tip path is a straight line
    assert r.stats.max_abs_error_mm < 1e-6
    # Backward differences of the commands, as the axis loads take them, against the limits.
    dt = 0.001
    q = r.cmd
    v = np.diff(q, axis=0) / dt
    a = np.diff(v, axis=0) / dt
    lims = [(ax.max_velocity_mm_s, ax.max_accel_mm_s2) for ax in m.linear] + \
           [(ax.max_velocity_rad_s, ax.max_accel_rad_s2) for ax in m.rotary]
    for j, (vl, al) in enumerate(lims):
        if vl > 0:
            assert np.max(np.abs(v[:, j])) <= vl * (1 + 1e-6), j
        if al > 0:
            assert np.max(np.abs(a[:, j])) <= al * (1 + 1e-6), j
    # A wider blend lets C turn at a higher feed: an exact reversal (tolerance 0) is slower.
    _, exact = planned_run(0.0, 0.0)
    assert exact.stats.plan.max_orientation_deviation_rad == 0.0
    assert exact.stats.motion_time_s > r.stats.motion_time_s
    # Without the planned scheme there is no plan.
    cfg = rotsync.ReversalConfig(feed_mm_min=F9180)
    mcs = rotsync.simulate(rotsync.reversal_path(cfg, m), m,
                           rotsync.reversal_sim_config(cfg, rotsync.SimConfig()), record=False)
    assert mcs.stats.plan is None
