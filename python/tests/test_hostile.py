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


# --- Issue 27 (C10): calls without the GIL use copies, refuse NaN, and stop on Ctrl-C ---------

def _line_path(length_mm=100.0, feed_mm_s=50.0):
    tips = np.array([[0.0, 0, 0], [length_mm, 0, 0]])
    return rotsync.make_path(tips, np.array([[0.0, 0, 1], [0.0, 0, 1]]), feed_mm_s=feed_mm_s)


def test_assigning_the_filter_while_other_threads_simulate_with_it_is_safe():
    # Was: heap corruption (the GIL released and the config used by reference while another
    # thread replaced its filter). Each run now uses a copy taken at the call: its result is
    # that of one of the two filters, whole.
    import threading

    m = rotsync.paper_machine()
    p = _line_path()
    cfg = rotsync.SimConfig()
    short = rotsync.paper_filter()
    long_ = rotsync.FilterConfig([rotsync.Stage(rotsync.StageKind.MovingAverage, 0.3, 0.0)] * 3, 0.001)
    expected = {rotsync.simulate(p, m, rotsync.SimConfig(filter=f), record=False).stats.cycles
                for f in (short, long_)}
    results, errors, stop = [], [], threading.Event()

    def assign():
        while not stop.is_set():
            cfg.filter = long_
            cfg.filter = short

    def run():
        try:
            for _ in range(20):
                results.append(rotsync.simulate(p, m, cfg, record=False).stats.cycles)
        except Exception as e:  # noqa: BLE001 - reported below
            errors.append(e)

    writer = threading.Thread(target=assign)
    runners = [threading.Thread(target=run) for _ in range(3)]
    writer.start()
    for t in runners:
        t.start()
    for t in runners:
        t.join()
    stop.set()
    writer.join()
    assert not errors
    assert len(results) == 60 and set(results) <= expected


def test_evaluate_and_forward_refuse_nan():
    # Was: NaN in, NaN out.
    p = _line_path()
    m = rotsync.paper_machine()
    for bad in (math.nan, math.inf):
        with pytest.raises(rotsync.Error, match="s_mm must be finite"):
            rotsync.evaluate(p, bad)
        with pytest.raises(rotsync.Error, match="s_mm must be finite"):
            rotsync.evaluate(p, np.array([1.0, bad]))
        with pytest.raises(rotsync.Error, match="finite"):
            rotsync.forward(m, [0.0, 0, 0, bad, 0])
        with pytest.raises(rotsync.Error, match="row 1"):
            rotsync.forward(m, np.array([[0.0] * 5, [0, 0, bad, 0, 0]]))
    assert rotsync.evaluate(p, 50.0).tip[0] == pytest.approx(50.0)


_LONG_RUN = """
import sys, time, numpy as np, rotsync
p = rotsync.make_path(np.array([[0.0, 0, 0], [{length}, 0, 0]]), np.array([[0.0, 0, 1], [0.0, 0, 1]]),
                      feed_mm_s=1.0)
cfg = rotsync.SimConfig(filter=rotsync.paper_filter(), max_cycles=1e9)
print("start", flush=True)
try:
    rotsync.{call}
except KeyboardInterrupt:
    print("interrupted", time.monotonic(), flush=True)
    sys.exit(0)
print("ended", flush=True)
"""


@pytest.mark.parametrize("call,length", [
    ("simulate(p, rotsync.paper_machine(), cfg, record=False)", 1e4),
    ("simulate(p, rotsync.paper_machine(), cfg, record=True)", 3e3),  # 3e6 cycles, 0.4 GB reserved
    ("Simulator(p, rotsync.paper_machine(), cfg).run()", 1e4),
    ("run_reversal(rotsync.ReversalConfig(feed_mm_min=0.1), rotsync.paper_machine(), cfg)", 0),  # 1.1e8 cycles
])
def test_ctrl_c_stops_a_long_call_at_once(call, length):
    # Was: Ctrl-C reached the call only when it returned, 29-52 s later.
    import os
    import signal
    import subprocess
    import sys
    import time

    script = _LONG_RUN.replace("{call}", call).replace("{length}", repr(max(length, 10.0)))
    child = subprocess.Popen([sys.executable, "-c", script],
                             stdout=subprocess.PIPE, text=True, env=os.environ.copy())
    try:
        assert child.stdout.readline().strip() == "start"
        time.sleep(0.5)  # well into the run (1e3 s of motion or more at 1 ms: 1e6 cycles)
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        out, _ = child.communicate(timeout=20)
    finally:
        child.kill()
    word, caught = out.split()
    assert word == "interrupted"
    assert child.returncode == 0
    # When the child caught KeyboardInterrupt (CLOCK_MONOTONIC is one clock for both processes),
    # not when it exited: the interpreter's own shutdown takes ~0.17 s more. 0.02-0.04 s at a
    # load of 9 on 2 cores; the bound is a hang detector, not a timing.
    took = float(caught) - sent
    assert 0 <= took < 1.0, f"stopped {took:.2f} s after SIGINT"


def test_recording_more_than_the_memory_limit_is_refused_before_the_run():
    # Was: the arrays of 1e9 cycles reserved (bad_alloc) or grown until the machine swapped.
    p = _line_path(length_mm=1e5, feed_mm_s=1.0)  # 1e5 s of motion: 1e8 cycles, 14 GB
    with pytest.raises(rotsync.Error, match="record: the series of 1e\\+08 cycles need 14.4 GB"):
        rotsync.simulate(p, rotsync.paper_machine(), rotsync.SimConfig(max_cycles=1e9))
