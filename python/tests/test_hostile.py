"""Issue 15, Python: every bound object validated on construction and at every entry point;
NaN in, error out; no uninitialised object reachable; every call ends."""
import math
import pickle

import numpy as np
import pytest

import rotsync


def test_path_cannot_be_created_uninitialised():
    # Was: rotsync.evaluate(rotsync.Path.__new__(rotsync.Path), 1.0) segfaulted.
    with pytest.raises(TypeError, match="cannot be created directly|No constructor defined"):
        rotsync.Path.__new__(rotsync.Path)


def test_new_of_a_class_with_a_constructor_constructs_it():
    cfg = rotsync.ReversalConfig.__new__(rotsync.ReversalConfig)
    assert cfg.feed_mm_min == rotsync.ReversalConfig().feed_mm_min  # a real, default object
    sim = rotsync.SimConfig.__new__(rotsync.SimConfig)
    assert sim.max_cycles == rotsync.SimConfig().max_cycles


def test_objects_still_pickle_after_sealing():
    sim = rotsync.SimConfig(max_cycles=12345.0)
    back = pickle.loads(pickle.dumps(sim))
    assert back.max_cycles == 12345.0


def test_interpolator_with_nan_cycle_raises_at_once():
    # Was: Interpolator(cycle_s=nan) never returned.
    p = rotsync.make_path(np.array([[0.0, 0, 0], [10.0, 0, 0]]), np.array([[0.0, 0, 1], [0.0, 0, 1]]),
                          feed_mm_s=50.0)
    for bad in (math.nan, math.inf, 0.0, 1e-20, -1.0):
        with pytest.raises((rotsync.Error, ValueError, TypeError)):
            rotsync.Interpolator(p, rotsync.InterpConfig(cycle_s=bad))
    ip = rotsync.Interpolator(p, rotsync.InterpConfig(cycle_s=0.001))
    assert ip.cycle_count() == sum(1 for _ in ip)


def test_inverse_with_nan_previous_raises():
    # Was: NaN returned without an error.
    m = rotsync.paper_machine()
    pose = rotsync.Pose(tip=[10.0, 0, 0], orientation=[0.0, 0.0, 1.0])
    with pytest.raises(rotsync.Error, match="previous"):
        rotsync.inverse(m, pose, [math.nan] * 5)


def test_axis_load_accumulator_refuses_non_finite_input():
    # Was: fed inf, it reported nothing exceeded.
    m = rotsync.paper_machine()
    acc = rotsync.AxisLoadAccumulator(m, 0.001)
    with pytest.raises(rotsync.Error, match="finite"):
        acc.add(0.0, [math.inf, 0, 0, 0, 0])
    with pytest.raises(rotsync.Error, match="finite"):
        acc.add(math.nan, [0, 0, 0, 0, 0])
    with pytest.raises(rotsync.Error):
        rotsync.AxisLoadAccumulator(m, math.nan)


def test_specs_take_the_cli_strings():
    f, before = rotsync.parse_accdec("before:acc=2000,jerk=50000+fir:0.1,0.064", 0.001)
    assert [s.time_constant_s for s in f.stages] == [0.1, 0.064]
    assert before.accel_mm_s2 == 2000.0
    with pytest.raises(rotsync.Error, match="taps"):
        rotsync.parse_accdec("fir:5,5", 1e-6)
    a = rotsync.parse_servo("kv=30,ff=0.9")
    assert a.kv_per_s == 30.0 and a.velocity_ff == 0.9
    with pytest.raises(rotsync.Error, match="kv must be in"):
        rotsync.parse_servo("kv=1e-320")


def test_library_errors_name_fields_not_cli_flags():
    m = rotsync.paper_machine()
    with pytest.raises(rotsync.Error) as e:
        rotsync.reversal_path(rotsync.ReversalConfig(feed_mm_min=1e-320), m)
    assert "feed_mm_min" in str(e.value) and "--" not in str(e.value)
