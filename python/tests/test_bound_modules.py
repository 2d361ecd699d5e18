"""The modules bound after the core: acc/dec families, servo, axis loads, NC in/out, machine
files, logs and surface scans. Expected values are closed forms or round trips."""
import math
import pickle

import numpy as np
import pytest

import rotsync

DT = 0.001


def test_exponential_stage_has_mean_delay_t_and_variance_t2_plus_dt2_over_6():
    T = 0.02
    f = rotsync.FilterConfig([rotsync.Stage(rotsync.StageKind.Exponential, T)], DT)
    mo = rotsync.moments(rotsync.kernel(f), DT)
    assert mo.mean_delay_s == pytest.approx(T, rel=1e-6)
    assert mo.variance_s2 == pytest.approx(T * T + DT * DT / 6, rel=1e-6)
    assert not rotsync.is_symmetric(f)


def test_bell_kernel_is_the_raised_cosine():
    n = 40
    f = rotsync.FilterConfig([rotsync.Stage(rotsync.StageKind.Bell, n * DT)], DT)
    k = np.arange(n)
    expected = (1 - np.cos(2 * np.pi * (k + 0.5) / n)) / n
    np.testing.assert_allclose(rotsync.kernel(f), expected, rtol=0, atol=1e-15)
    x = np.zeros(200)
    x[100:] = 1.0
    y = rotsync.FilterChain(f, 1).run(x)  # a step in: the cumulative kernel out
    np.testing.assert_allclose(y[100:100 + n], np.cumsum(expected), atol=1e-14)


def test_const_acc_stage_resolves_to_t_equal_feed_over_accel():
    f = rotsync.FilterConfig([rotsync.Stage(rotsync.StageKind.ConstAccel, accel_mm_s2=1500.0)], DT)
    assert rotsync.depends_on_feed(f)
    r = rotsync.resolve_feed(f, 153.0)
    assert r.stages[0].time_constant_s == pytest.approx(153.0 / 1500.0, rel=1e-15)
    e = pytest.raises(rotsync.Error, rotsync.resolve_feed, f, 1.0).value  # T < cycle
    assert "1500" in e.message


def test_servo_following_error_on_a_ramp_is_one_minus_ff_times_v_over_kv():
    kv, ff, v = 40.0, 0.25, 120.0
    loop = rotsync.AxisLoop(rotsync.AxisServo(kv_per_s=kv, velocity_ff=ff), DT)
    t = np.arange(0, 1.0, DT)
    c = np.where(t > 0.1, v * (t - 0.1), 0.0)
    x = loop.run(c)
    assert x.shape == c.shape
    assert c[-1] - x[-1] == pytest.approx((1 - ff) * v / kv, rel=1e-9)
    cfg = rotsync.ServoConfig(rotsync.AxisServo(kv_per_s=kv, velocity_ff=ff))
    assert rotsync.max_lag_s(cfg) == pytest.approx((1 - ff) / kv)
    assert rotsync.settle_time_s(cfg) == pytest.approx(14 / kv)


def test_simconfig_with_every_new_field_pickles_and_simulates_the_same():
    loop = rotsync.VelocityLoop(kp_per_s=500, ti_s=0.02, drive_s=0.001)
    servo = rotsync.ServoConfig([rotsync.AxisServo(30, 0.5)] * 3 + [rotsync.AxisServo(20, 0.0, 0.3, loop)] * 2)
    chains = [None, None, None,
              rotsync.FilterConfig([rotsync.Stage(rotsync.StageKind.Exponential, 0.01)], DT),
              rotsync.FilterConfig([rotsync.Stage(rotsync.StageKind.Bell, 0.05),
                                    rotsync.Stage(rotsync.StageKind.ConstAccel, 0.0, 3000.0)], DT)]
    sim = rotsync.SimConfig(scheme=rotsync.Scheme.Mcs, axis_filter=chains, servo=servo,
                            before=rotsync.FeedProfileConfig(1800, 30000, False),
                            ik=rotsync.IkOptions(1e-8, rotsync.Branch.SymMinus, False), extra_settle_s=0.05,
                            max_cycles=5e6)
    sim2 = pickle.loads(pickle.dumps(sim))
    assert sim2.max_cycles == 5e6
    assert repr(sim2) == repr(sim)
    assert sim2.axis_filter == sim.axis_filter and sim2.axis_filter[4].stages[1].accel_mm_s2 == 3000.0
    assert repr(sim2.servo) == repr(sim.servo) and sim2.servo.axes[4].velocity_loop.ti_s == 0.02
    assert (sim2.before.accel_mm_s2, sim2.before.jerk_mm_s3, sim2.before.axis_limits) == (1800, 30000, False)
    assert (sim2.ik.pole_tol_rad, sim2.ik.branch, sim2.ik.check_travel) == (1e-8, rotsync.Branch.SymMinus, False)
    assert rotsync.has_axis_chains(sim) and rotsync.chain_of(sim, 0) == sim.filter
    m = rotsync.paper_machine()
    cfg = rotsync.ReversalConfig(feed_mm_min=5000, length_mm=40, y_start_mm=-20)
    a = rotsync.run_reversal(cfg, m, sim).to_dict()
    b = rotsync.run_reversal(cfg, m, sim2).to_dict()
    assert a == b


def test_servo_series_come_as_numpy_without_copies():
    m = rotsync.paper_machine()
    cfg = rotsync.ReversalConfig(feed_mm_min=6000, length_mm=30, y_start_mm=-15)
    sim = rotsync.reversal_sim_config(cfg, rotsync.SimConfig(servo=rotsync.ServoConfig(rotsync.AxisServo(kv_per_s=50))))
    r = rotsync.simulate(rotsync.reversal_path(cfg, m), m, sim)
    n = len(r.t)
    assert r.act.shape == (n, 5) and r.tip_act.shape == (n, 3) and r.error_act.shape == (n,)
    assert not r.act.flags.owndata and r.act.base is not None  # the C++ vector's memory
    assert r.stats.max_abs_error_act_mm == pytest.approx(np.abs(r.error_act).max(), rel=1e-12)
    np.testing.assert_allclose(r.tip_act, rotsync.forward(m, r.act)["tip"], atol=1e-9)
    plain = rotsync.simulate(rotsync.reversal_path(cfg, m), m, rotsync.reversal_sim_config(cfg))
    assert "act" not in plain.keys() and plain.stats.max_abs_error_act_mm is None


def test_axis_loads_of_a_parabola_are_its_derivatives():
    a = 2000.0
    m = rotsync.paper_machine()
    m.linear[0].max_accel_mm_s2 = 0.5 * a
    t = np.arange(0, 0.2, DT)
    cmd = np.zeros((len(t), 5))
    cmd[:, 0] = 0.5 * a * t**2
    acc = rotsync.AxisLoadAccumulator(m, DT)
    acc.add_series(t, cmd)
    loads = acc.finish()
    x = loads.axis[0]
    assert x.velocity.value == pytest.approx(a * (t[-1] - DT / 2), rel=1e-9)
    assert x.accel.value == pytest.approx(a, rel=1e-9)
    assert (x.min_pos, x.max_pos) == (0.0, pytest.approx(cmd[-1, 0]))
    assert x.accel_exceeded and not x.velocity_exceeded and loads.dynamic_exceeded()
    d = loads.to_dict()
    assert d["X"]["peak_accel_mm_per_s2"] == pytest.approx(a) and d["any_exceeded"] is True
    assert d["X"]["limit_accel_mm_per_s2"] == 0.5 * a and d["Y"]["limit_jerk_mm_per_s3"] is None


@pytest.mark.parametrize("dialect", ["fanuc", "siemens", "heidenhain", "linuxcnc"])
def test_written_programs_read_back_to_the_path(dialect):
    m = rotsync.builtin_machine("linuxcnc-xyzbc-trt") if dialect == "linuxcnc" else rotsync.paper_machine()
    cfg = rotsync.ReversalConfig(feed_mm_min=7120, blocks_per_half=3)
    path = rotsync.reversal_path(cfg, m)
    text = rotsync.write_program(path, dialect, rotsync.WriteOptions(machine=m, comments=[rotsync.reversal_marker(cfg)]))
    prog = rotsync.read_program(text, f"rev.{dialect}", rotsync.ReadOptions(machine=m))
    assert prog.dialect == rotsync.parse_dialect(dialect)
    assert rotsync.detect_dialect(text) == prog.dialect
    np.testing.assert_allclose(prog.path.tips, path.tips, atol=1e-6)  # 6 decimals
    np.testing.assert_allclose(prog.path.rotary, path.rotary, atol=1e-6 * math.pi / 180)
    np.testing.assert_allclose(prog.path.feed_mm_s[1:], path.feed_mm_s[1:], rtol=1e-9)
    assert repr(prog.reversal) == repr(rotsync.parse_reversal_marker(rotsync.reversal_marker(cfg)))


def test_machine_files_round_trip_every_builtin():
    rng = np.random.default_rng(5)
    axes = np.column_stack([rng.uniform(-100, 100, (64, 3)), rng.uniform(-1.5, 1.5, (64, 2))])
    for m in rotsync.builtin_machines():
        m2 = rotsync.parse_machine_toml(rotsync.machine_to_toml(m), m.name + ".toml")
        assert (m2.name, m2.axis_names(), m2.tool_length_mm) == (m.name, m.axis_names(), m.tool_length_mm)
        assert rotsync.kinematic_type(m2) == rotsync.kinematic_type(m)
        a, b = rotsync.forward(m, axes), rotsync.forward(m2, axes)
        np.testing.assert_allclose(b["tip"], a["tip"], atol=1e-9, err_msg=m.name)
        np.testing.assert_allclose(b["orientation"], a["orientation"], atol=1e-12, err_msg=m.name)
        for r, r2 in zip(m.rotary, m2.rotary):
            assert r2.max_velocity_rad_s == pytest.approx(r.max_velocity_rad_s, rel=1e-14)


def test_log_arrays_round_trip_and_convert_degrees():
    rng = np.random.default_rng(3)
    n = 50
    t = np.arange(n) * 0.002
    axes = rng.uniform(-50, 50, (n, 5))
    rows = ["t,X,Y,Z,B,C,line"] + [",".join(repr(float(v)) for v in [t[i], *axes[i]]) + ",7" for i in range(n)]
    log = rotsync.parse_log("\n".join(rows) + "\n", "log.csv", rotsync.linuxcnc_preset(rotsync.paper_machine()))
    arr = log.arrays()
    assert len(log) == n and log[-1].file_line == n + 1
    np.testing.assert_array_equal(arr["t"], t)
    np.testing.assert_allclose(arr["axes"][:, :3], axes[:, :3], rtol=1e-15)
    np.testing.assert_allclose(arr["axes"][:, 3:], np.radians(axes[:, 3:]), rtol=1e-15)
    assert (arr["program_line"] == 7).all()


def test_surface_step_of_a_tilted_step_profile_is_the_step():
    x = np.linspace(0, 100, 201)
    h, slope = 0.012, 3e-4
    z = slope * x + np.where(x > 50, h, 0.0)
    p = rotsync.Profile(x, z, y_mm=5.0)
    np.testing.assert_array_equal(p.x_mm, x)
    np.testing.assert_array_equal(p.z_mm, z)
    assert not p.z_mm.flags.owndata and np.shares_memory(p.z_mm, p.z_mm.base.z_mm)  # views
    r = rotsync.analyze_profile(p, rotsync.StepOptions(transition_mm=4))
    assert r.step_mm == pytest.approx(h, abs=1e-12) and r.reversal_x_mm == 50
    line = x * slope + 1.0
    assert rotsync.straightness_least_squares(x, line) == pytest.approx(0, abs=1e-12)
    spike = line.copy()
    spike[77] += 0.004  # one interior point off a line: no tilt narrows the zone below it
    mz = rotsync.straightness_minimum_zone(x, spike)
    assert mz.width_mm == pytest.approx(0.004, abs=1e-12) and mz.slope == pytest.approx(slope, abs=1e-12)


def test_run_longer_than_max_cycles_raises_before_it_starts():
    # 40 mm at 5000 mm/min: 0.48 s of motion = 480 cycles at 1 ms, plus the filters' settling.
    cfg = rotsync.ReversalConfig(feed_mm_min=5000, length_mm=40, y_start_mm=-20)
    with pytest.raises(rotsync.Error, match=r"the run needs .* cycles .* more than max_cycles 100"):
        rotsync.run_reversal(cfg, rotsync.paper_machine(), rotsync.SimConfig(max_cycles=100))
    with pytest.raises(rotsync.Error, match=r"max_cycles must be in \[1, 1e12\]"):
        rotsync.run_reversal(cfg, rotsync.paper_machine(), rotsync.SimConfig(max_cycles=0))


@pytest.mark.parametrize("dialect", ["fanuc", "siemens", "heidenhain"])
def test_singularity_program_in_vector_form_reads_back_to_the_tests_orientations(dialect):
    cfg = rotsync.SingularityConfig()
    path = rotsync.singularity_path(cfg, 0.001)
    m = rotsync.paper_machine()
    text = rotsync.write_program(path, dialect, rotsync.WriteOptions(machine=m, tool_vector=True,
                                                                     vector_decimals=7))
    prog = rotsync.read_program(text, f"sing.{dialect}", rotsync.ReadOptions(machine=m))
    tips, ori = prog.path.tips, prog.path.orientations
    np.testing.assert_allclose(np.linalg.norm(ori, axis=1), 1.0, atol=1e-6)
    expected = np.array([rotsync.singularity_orientation(cfg, x) for x in tips[:, 0]])
    np.testing.assert_allclose(ori, expected, atol=2e-7)  # 7 decimals per component
    with pytest.raises(rotsync.Error, match="LinuxCNC G-code has no tool-vector words"):
        rotsync.write_program(path, "linuxcnc", rotsync.WriteOptions(machine=m, tool_vector=True))


def test_with_rotary_angles_gives_angles_whose_fk_is_the_path():
    cfg = rotsync.SingularityConfig()
    path = rotsync.singularity_path(cfg, 0.001)
    m = rotsync.paper_machine()
    solved = rotsync.with_rotary_angles(path, m)
    axes = np.hstack([np.zeros((len(solved.tips), 3)), solved.rotary])
    for i in range(len(solved.tips)):
        axes[i, :3] = rotsync.linear_for(m, solved.tips[i], solved.rotary[i, 0], solved.rotary[i, 1])
    fk = rotsync.forward(m, axes)
    np.testing.assert_allclose(fk["tip"], path.tips, atol=1e-9)
    np.testing.assert_allclose(fk["orientation"], path.orientations, atol=1e-12)
    c = np.degrees(solved.rotary[:, 1])
    assert abs(abs(c.max() - c.min()) - 90.0) < 0.5  # the C swing of §5


def test_read_options_ik_chooses_the_branch_of_tool_vectors():
    # Tool tilted 30° from Z in the XZ plane: B = +30° under SYM+, -30° under SYM-.
    text = "G21 G90 G94\nG43.5 H1\nG0 X0 Y0 Z50 I0 J0 K1\nG1 X10 I-0.5 J0 K0.8660254 F1000\nM30\n"
    b = {}
    for branch in (rotsync.Branch.SymPlus, rotsync.Branch.SymMinus):
        ro = rotsync.ReadOptions(ik=rotsync.IkOptions(1e-7 * math.pi / 180, branch, True))
        b[branch] = math.degrees(rotsync.read_program(text, "v.nc", ro).path.rotary[-1][0])
    tilt = math.degrees(math.acos(0.8660254))
    assert b[rotsync.Branch.SymPlus] == pytest.approx(tilt, abs=1e-6)
    assert b[rotsync.Branch.SymMinus] == pytest.approx(-tilt, abs=1e-6)
