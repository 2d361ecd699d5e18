"""The module gives the same summary.json values as `rotsync singularity`, `rotsync simulate
PROGRAM` (with non-default acc/dec chains and servos) and `rotsync identify` for the same
settings: the CLI is run, the same settings are built from the Python API, and every key is
compared (numbers to 1e-12 relative)."""
import math
import pathlib

import pytest

import rotsync
from compare import assert_same, run_json

BOTH = [rotsync.Scheme.Mcs, rotsync.Scheme.Wcs]
MCS = rotsync.Scheme.Mcs
MACHINE_FILE = pathlib.Path(__file__).resolve().parents[2] / "machines" / "paper-bc.toml"


def singularity_report(test, machine, sim_kw, schemes, search_feed=True):
    ik = rotsync.IkOptions(pole_tol_rad=rotsync.deg_to_rad(1e-7))  # the CLI's --pole-tol 1e-7
    runs = []
    for scheme in schemes:
        sim = rotsync.SimConfig(scheme=scheme, ik=ik, **sim_kw)
        s = rotsync.run_singularity(test, machine, sim, search_feed=search_feed)
        runs.append(rotsync.SingularityRun(scheme, s, f"singularity_{rotsync.to_string(scheme)}.csv"))
    return rotsync.SingularityReport(test, sim_kw["filter"], machine, ik, runs).to_dict()


def test_singularity_equals_the_cli_summary(cli, tmp_path):
    out = tmp_path / "s"
    expected = run_json(cli, ["singularity", "--feed", "1500", "--length", "20", "--y", "3",
                              "--transition", "2", "--fir", "0.05,0.02", "--out", str(out)],
                        out / "summary.json")
    test = rotsync.SingularityConfig(feed_mm_min=1500, length_mm=20, y_mm=3, transition_mm=2)
    got = singularity_report(test, rotsync.builtin_machine("paper-bc"),
                             {"filter": rotsync.moving_average_chain([0.05, 0.02], 0.001)}, BOTH)
    assert "feed_limit" in expected["runs"][1]  # WCS exceeds the C limits: the search ran
    assert_same(got, expected)


def test_singularity_with_accdec_and_servo_equals_the_cli_summary(cli, tmp_path):
    out = tmp_path / "s"
    expected = run_json(cli, ["singularity", "--length", "10", "--accdec", "exp:0.02+bell:0.05",
                              "--servo", "kv=40,ff=0.5", "--scheme", "mcs", "--no-feed-limit",
                              "--machine", str(MACHINE_FILE), "--out", str(out)],
                        out / "summary.json")
    filt = rotsync.FilterConfig([rotsync.Stage(rotsync.StageKind.Exponential, 0.02),
                                 rotsync.Stage(rotsync.StageKind.Bell, 0.05)], 0.001)
    servo = rotsync.ServoConfig(rotsync.AxisServo(kv_per_s=40, velocity_ff=0.5))
    machine = rotsync.read_machine_file(str(MACHINE_FILE))
    got = singularity_report(rotsync.SingularityConfig(length_mm=10), machine,
                             {"filter": filt, "servo": servo}, [MCS], search_feed=False)
    assert_same(got, expected)


def program_records(program_file, prog, machine, sims, rapid=24000.0):
    """The records `rotsync simulate` writes for each (scheme, SimConfig)."""
    warnings = [str(w) for w in prog.warnings]
    stem = program_file.stem
    records = []
    for scheme, sim in sims:
        r = rotsync.simulate_program(prog, machine, sim, record=False)
        # The chain as it ran: ConstAccel stages resolved at the program's highest feed.
        ran = rotsync.resolve_feed(sim.filter, rotsync.max_feed_mm_s(prog.path))
        csv = f"simulate_{stem}_{rotsync.to_string(scheme)}.csv"
        if r.reversal is not None:
            j = rotsync.ReversalRun(prog.reversal, scheme, ran, machine.name, r.reversal,
                                    csv).to_dict()
            j["reversal_test"] = True
            j["contour_error"] = "signed, along the test's error direction (Eq. 16)"
        else:
            j = {"scheme": rotsync.to_string(scheme),
                 "max_abs_contour_error_mm": r.stats.max_abs_error_mm,
                 "max_abs_contour_error_time_s": r.stats.max_abs_error_t_s,
                 "reversal_test": False, "cycle_s": sim.filter.cycle_s,
                 "fir_s": rotsync.effective_time_constants(ran), "machine": machine.name,
                 "series_csv": csv, "rotsync_version": rotsync.__version__,
                 "contour_error": "distance of the tool tip to the programmed path"}
        j["max_abs_contour_error_s_mm"] = r.stats.max_abs_error_s_mm
        j["max_abs_contour_error_line"] = r.stats.max_abs_error_line
        j["max_abs_contour_error_block_number"] = r.stats.max_abs_error_block_number
        if r.stats.max_abs_error_act_mm is not None:
            j["max_abs_contour_error_actual_mm"] = r.stats.max_abs_error_act_mm
            j["max_abs_contour_error_actual_time_s"] = r.stats.max_abs_error_act_t_s
        j.update(program=str(program_file), dialect=rotsync.to_string(prog.dialect),
                 lines=prog.lines, motion_blocks=prog.motion_blocks, path_points=len(prog.path),
                 path_length_mm=prog.path.length_mm(), motion_time_s=r.stats.motion_time_s,
                 cycles=r.stats.cycles, rapid_cycles_excluded=r.rapid_cycles,
                 rapid_rate_mm_per_min=rapid, warnings=warnings,
                 program_modes=[{"line": d.line, "code": d.message} for d in prog.modes])
        records.append(j)
    return records


# The CAM-verification keys of `simulate` (issue 24 item 3) come from `run::simulate`
# (rotsync.simulate_file, test_simulate_file.py): the records built here from the module's
# parts leave them out.
CLI_ONLY_SIMULATE_KEYS = ("axis_loads", "limit_violations", "worst_blocks")


def without_cli_only(records):
    return [{k: v for k, v in r.items() if k not in CLI_ONLY_SIMULATE_KEYS} for r in records]


def test_simulate_reversal_program_with_accdec_axis_chain_and_servo_equals_the_cli(cli, tmp_path):
    m = rotsync.builtin_machine("paper-bc")
    test = rotsync.ReversalConfig(feed_mm_min=7120, blocks_per_half=2)
    opt = rotsync.WriteOptions(machine=m, comments=[rotsync.reversal_marker(test)])
    program = tmp_path / "rev.h"
    program.write_text(rotsync.write_program(rotsync.reversal_path(test, m), "heidenhain", opt))
    out = tmp_path / "o"
    expected = run_json(cli, ["simulate", str(program), "--accdec", "bell:0.08+fir:0.03",
                              "--axis-accdec", "C=fir:0.1,0.064", "--servo", "kv=40,ff=0.5",
                              "--scheme", "mcs", "--out", str(out)], out / "summary.json")
    prog = rotsync.read_program_file(str(program), rotsync.ReadOptions(machine=m))
    assert prog.reversal is not None and prog.dialect == rotsync.Dialect.Heidenhain
    chain = rotsync.FilterConfig([rotsync.Stage(rotsync.StageKind.Bell, 0.08),
                                  rotsync.Stage(rotsync.StageKind.MovingAverage, 0.03)], 0.001)
    sim = rotsync.SimConfig(scheme=MCS, filter=chain,
                            axis_filter=[None, None, None, None, rotsync.paper_filter()],
                            servo=rotsync.ServoConfig(rotsync.AxisServo(kv_per_s=40, velocity_ff=0.5)))
    assert_same(program_records(program, prog, m, [(MCS, sim)]), without_cli_only(expected))


GCODE = """%
O1000 (a plain ISO program: machine axes, an arc, a dwell, a rapid)
N10 G90 G21 G94 G17
N20 G0 X0 Y0 Z5
N30 G1 Z0 F600
N40 G1 X20 F1500
N50 G2 X30 Y10 I0 J10
N60 G4 P0.2
N70 G1 Y25 B2 C-5
N80 G0 Z10
N90 M30
%
"""


def test_simulate_plain_program_with_feed_profile_and_velocity_loop_equals_the_cli(cli, tmp_path):
    program = tmp_path / "part.nc"
    program.write_text(GCODE)
    out = tmp_path / "o"
    expected = run_json(cli, ["simulate", str(program), "--accdec",
                              "before:acc=1500,jerk=40000+exp:0.01+const-acc:4000",
                              "--servo", "kv=50,ff=0.8,aff=0.5,kp=600,ti=0.01,td=0.0005",
                              "--rapid-rate", "12000", "--out", str(out)], out / "summary.json")
    m = rotsync.builtin_machine("paper-bc")
    prog = rotsync.read_program(GCODE, str(program), rotsync.ReadOptions(machine=m,
                                                                        rapid_rate_mm_min=12000))
    chain = rotsync.FilterConfig([rotsync.Stage(rotsync.StageKind.Exponential, 0.01),
                                  rotsync.Stage(rotsync.StageKind.ConstAccel, 0.0, 4000)],
                                 0.001)
    loop = rotsync.VelocityLoop(kp_per_s=600, ti_s=0.01, drive_s=0.0005)
    servo = rotsync.ServoConfig(rotsync.AxisServo(50, 0.8, 0.5, loop))
    before = rotsync.FeedProfileConfig(accel_mm_s2=1500, jerk_mm_s3=40000)
    sims = [(s, rotsync.SimConfig(scheme=s, filter=chain, servo=servo, before=before)) for s in BOTH]
    assert_same(program_records(program, prog, m, sims, rapid=12000.0), without_cli_only(expected))


def identify_dict(obs, ident):
    """The JSON `rotsync identify --out` writes, from the Python results."""
    tests = []
    for ob, f in zip(obs, ident.fits):
        j = {"feed_mm_per_min": ob.feed_mm_s * 60.0,
             "omega_deg_per_min": rotsync.rad_per_s_to_deg_per_min(ob.omega_rad_s),
             "x0_mm": ob.offset_mm, "step_mm": abs(ob.step_mm), "step_u_mm": ob.step_u_mm,
             "variance_s2": f.variance_s2.value, "variance_u_s2": f.variance_s2.u,
             "variance_if_one_fir_s2": f.variance_box_s2,
             "variance_if_gaussian_s2": f.variance_gauss_s2,
             "fir1_s": f.fir1_s.value, "fir1_u_s": f.fir1_s.u,
             "fir2_each_s": f.fir2_s.value, "fir2_each_u_s": f.fir2_s.u,
             "accel_if_one_const_acc_mm_per_s2": f.accel_if_const_acc_mm_s2.value,
             "accel_if_one_const_acc_u_mm_per_s2": f.accel_if_const_acc_mm_s2.u}
        if f.variance_plateau_s2 is not None:
            j["variance_from_plateaus_s2"] = f.variance_plateau_s2.value
            j["variance_from_plateaus_u_s2"] = f.variance_plateau_s2.u
        j["tilt_before_mm_per_mm"] = ob.tilt_before
        j["tilt_after_mm_per_mm"] = ob.tilt_after
        j["tilt_u_mm_per_mm"] = ob.tilt_u if ob.tilt_before is not None else None
        for key, e in (("tilt_lag", f.tilt_lag), ("tilt_common", f.tilt_common)):
            j[key + "_mm_per_mm"] = None if e is None else e.value
            j[key + "_u_mm_per_mm"] = None if e is None else e.u
        e = f.variance_symmetric_s2
        j["variance_symmetric_s2"] = None if e is None else e.value
        j["variance_symmetric_u_s2"] = None if e is None else e.u
        j["consistency_z"] = f.consistency_z
        j["warnings"] = [f.warning] if f.warning else []
        tests.append(j)
    s = ident.scaling
    scaling = None if s is None else {
        "sigma0_s2": s.sigma0_s2.value, "sigma0_u_s2": s.sigma0_s2.u,
        "b_s4_per_mm2": s.b_s2_per_mm2_s2.value, "b_u_s4_per_mm2": s.b_s2_per_mm2_s2.u,
        "scales_with_feed": s.scales_with_feed,
        "accel_mm_per_s2": None if s.accel_mm_s2 is None else s.accel_mm_s2.value,
        "accel_u_mm_per_s2": None if s.accel_mm_s2 is None else s.accel_mm_s2.u,
        "chi2": s.chi2, "dof": s.dof, "verdict": s.verdict}
    L = ident.lag
    lag = None if L is None else {
        "tests": L.tests, "tau3_s3": L.tau3_s3.value, "tau3_u_s3": L.tau3_s3.u,
        "tau_s": None if L.tau_s is None else L.tau_s.value,
        "tau_u_s": None if L.tau_s is None else L.tau_s.u, "tau_upper95_s": L.tau_upper95_s,
        "z": L.z, "chi2_symmetric": L.chi2_symmetric, "dof_symmetric": L.tests,
        "chi2_lag": L.chi2_lag, "dof_lag": L.tests - 1, "delta_chi2": L.delta_chi2,
        "p_symmetric": L.p_symmetric, "p_lag_fit": L.p_lag_fit, "delta_aic": L.delta_aic,
        "delta_bic": L.delta_bic, "lag_supported": L.lag_supported, "model": L.model,
        "strength": L.strength, "verdict": L.verdict}
    return {"tests": tests, "scaling": scaling, "lag": lag}


def test_identify_equals_the_cli_json(cli, tmp_path):
    # Inputs: the reversal steps of the paper's chain at three feeds (simulated here).
    m = rotsync.builtin_machine("paper-bc")
    feeds = [3060.0, 7120.0, 9180.0]
    runs = [rotsync.run_reversal(rotsync.ReversalConfig(feed_mm_min=f), m) for f in feeds]
    steps = [r.step_mm for r in runs]
    before = [r.plateau_before_mm for r in runs]
    after = [r.plateau_after_mm for r in runs]
    omegas = [rotsync.rad_per_s_to_deg_per_min(r.omega_rad_s) for r in runs]
    text = lambda v: ",".join(repr(x) for x in v)
    out = tmp_path / "id.json"
    expected = run_json(cli, ["identify", "--step", text(steps), "--feed", text(feeds),
                              "--omega", text(omegas), "--before", text(before), "--after",
                              text(after), "--step-u", "0.001", "--feed-u", "0.01",
                              "--out", str(out)], out)
    obs = [rotsync.ReversalObservation(feed_mm_s=f / 60.0,
                                       omega_rad_s=rotsync.deg_to_rad(w) / 60.0,
                                       offset_mm=121.286, step_mm=s, step_u_mm=0.001,
                                       plateau_before_mm=b, plateau_after_mm=a, plateau_u_mm=0.005,
                                       feed_u_rel=0.01)
           for f, w, s, b, a in zip(feeds, omegas, steps, before, after)]
    got = identify_dict(obs, rotsync.identify(obs))
    assert_same(got, expected)
    # The paper's chain: sigma^2 = (0.1^2 + 0.064^2 - 2e-6)/12 (discrete moving averages).
    var = ((100**2 - 1) + (64**2 - 1)) / 12 * 1e-6
    for f in got["tests"]:
        assert math.isclose(f["variance_s2"], var, rel_tol=0.02)
    assert got["scaling"]["scales_with_feed"] is False


def test_identify_with_tilts_equals_the_cli_json(cli, tmp_path):
    # The lag signature (exp:0.02 at F9180: 5.98e-6 mm/mm) at two feeds, with a
    # set-up tilt of 1e-5 mm/mm on both plateaus.
    out = tmp_path / "id.json"
    feeds, omegas, steps = [7120.0, 9180.0], [3490.2, 4500.0], [-0.1, -0.16]
    w = [rotsync.deg_to_rad(x) / 60.0 for x in omegas]
    tb = [rotsync.lag_tilt(x, 0.02) + 1e-5 for x in w]
    ta = [-rotsync.lag_tilt(x, 0.02) + 1e-5 for x in w]
    text = lambda v: ",".join(repr(x) for x in v)
    expected = run_json(cli, ["identify", "--step", text(steps), "--feed", text(feeds),
                              "--omega", text(omegas), "--tilt-before", text(tb),
                              "--tilt-after", text(ta), "--tilt-u", "1e-6", "--out", str(out)], out)
    obs = [rotsync.ReversalObservation(feed_mm_s=f / 60.0, omega_rad_s=rotsync.deg_to_rad(o) / 60.0,
                                       offset_mm=121.286, step_mm=s, step_u_mm=0.005,
                                       plateau_u_mm=0.005, tilt_before=b, tilt_after=a, tilt_u=1e-6)
           for f, o, s, b, a in zip(feeds, omegas, steps, tb, ta)]
    got = identify_dict(obs, rotsync.identify(obs))
    assert_same(got, expected)
    assert got["lag"]["model"] == "symmetric+lag"
    assert math.isclose(got["lag"]["tau_s"], 0.02, abs_tol=2 * got["lag"]["tau_u_s"])
    for t in got["tests"]:
        assert math.isclose(t["tilt_common_mm_per_mm"], 1e-5, rel_tol=1e-9)


def test_analyze_linuxcnc_log_equals_the_cli_summary(cli, tmp_path):
    # A real tool's output: LinuxCNC's log of a C reversal (tests/data/linuxcnc).
    log_file = MACHINE_FILE.parents[1] / "tests" / "data" / "linuxcnc" / "c_reversal.csv"
    out = tmp_path / "o"
    expected = run_json(cli, ["analyze", str(log_file), "--preset", "linuxcnc",
                              "--machine", "linuxcnc-xyzbc-trt",
                              "--polyline", "-20,10,0;0,10,0;20,10,0", "--error-dir", "0,1,0",
                              "--lines", "4-5", "--feed", "1200", "--out", str(out)],
                        out / "summary.json")
    m = rotsync.builtin_machine("linuxcnc-xyzbc-trt")
    log = rotsync.read_log(str(log_file), rotsync.linuxcnc_preset(m))
    rows_read = len(log)
    lines = log.arrays()["program_line"]
    log = log.select((lines >= 4) & (lines <= 5))
    tips = [[-20.0, 10, 0], [0.0, 10, 0], [20.0, 10, 0]]
    nominal = rotsync.make_path(tips, [[0.0, 0, 1]] * 3, None, 1200 / 60)
    t0 = rotsync.motion_start_s(log)
    stats, series = rotsync.analyze_log(log, nominal, m, rotsync.LogAnalysisConfig([0.0, 1, 0], t0))
    got = [{"source": "log", "scheme": "log", "feed_mm_per_min": 1200.0, "log_file": str(log_file),
            "log_rows": len(log), "t0_s": t0, "max_abs_contour_error_mm": stats.max_abs_error_mm,
            "max_abs_contour_error_time_s": stats.max_abs_error_t_s,
            "max_abs_contour_error_s_mm": stats.max_abs_error_s_mm,
            "max_abs_contour_error_line": stats.max_abs_error_line,
            "max_abs_contour_error_block_number": stats.max_abs_error_block_number,
            "log_rows_read": rows_read, "log_rows_analysed": stats.cycles,
            "rows_kept": "all rows", "tool_length_mm": m.tool_length_mm,
            "nominal_length_mm": nominal.length_mm(), "machine": m.name,
            "series_csv": "log_wcs.csv", "rotsync_version": rotsync.__version__}]
    for row in expected:  # the layout the CLI recognised from the header: a CLI step
        assert row.pop("log_layout")["format"]
        assert row.pop("log_warnings") == []
    assert_same(got, expected)
    assert stats.max_abs_error_line == 0 and stats.max_abs_error_block_number is None  # a polyline
    assert series["tip"].shape == (len(log), 3)
    assert abs(series["error"]).max() == stats.max_abs_error_mm


def test_surface_scan_equals_the_cli_summary(cli, tmp_path):
    # Two profiles (points format, heights in um): a tilted step of 12 um at x = 40 plus a ripple.
    x = [0.5 * i for i in range(161)]
    rows = []
    for y in (0.0, 5.0):
        for xi in x:
            z = 0.3 * xi + (12.0 if xi > 40 else 0.0) + 0.8 * math.sin(0.7 * xi + y)
            rows.append(f"{xi} {y} {z}")
    scan = tmp_path / "scan.txt"
    scan.write_text("# x y z\n" + "\n".join(rows) + "\n")
    out = tmp_path / "o"
    expected = run_json(cli, ["surface", str(scan), "--z-unit", "um", "--transition", "6",
                              "--reversal-x", "40", "--out", str(out)], out / "surface_summary.json")
    profiles = rotsync.read_scan(str(scan), rotsync.ScanOptions(z_unit_mm=1e-3))
    got = []
    for i, p in enumerate(profiles):
        r = rotsync.analyze_profile(p, rotsync.StepOptions(40.0, 6.0))
        j = {"profile": i + 1, "y_mm": r.y_mm, "points": r.points,
             "straightness_ls_mm": r.straightness_ls_mm, "straightness_mz_mm": r.straightness_mz_mm,
             "reversal_x_mm": r.reversal_x_mm, "transition_mm": 6.0, "step_mm": r.step_mm,
             "invalid_points": r.invalid_points, "blank_points": r.blank_points, "outliers": "none",
             "outliers_rejected": len(r.outlier_x_mm), "outlier_x_mm": list(r.outlier_x_mm),
             "scan_layout": "points", "header_lines": 0,
             "scan_file": str(scan), "rotsync_version": rotsync.__version__}
        if r.note:
            j["note"] = r.note
        got.append(j)
    assert_same(got, expected)
    assert all(abs(g["step_mm"] - 0.012) < 0.0016 for g in got)  # 12 um, ripple 0.8 um


LOGS = MACHINE_FILE.parents[1] / "tests" / "data" / "logs"


def log_record(stats, log, rows_read, t0, nominal, m, log_file, feed, rows_kept):
    """The record `rotsync analyze` writes for a log without a reversal test."""
    return [{"source": "log", "scheme": "log", "feed_mm_per_min": feed, "log_file": str(log_file),
             "log_rows": len(log), "t0_s": t0, "max_abs_contour_error_mm": stats.max_abs_error_mm,
             "max_abs_contour_error_time_s": stats.max_abs_error_t_s,
             "max_abs_contour_error_s_mm": stats.max_abs_error_s_mm,
             "max_abs_contour_error_line": stats.max_abs_error_line,
             "max_abs_contour_error_block_number": stats.max_abs_error_block_number,
             "log_rows_read": rows_read, "log_rows_analysed": stats.cycles, "rows_kept": rows_kept,
             "tool_length_mm": m.tool_length_mm, "nominal_length_mm": nominal.length_mm(),
             "machine": m.name, "series_csv": "log_wcs.csv", "rotsync_version": rotsync.__version__}]


def test_analyze_halsampler_trace_with_program_equals_the_cli(cli, tmp_path):
    # A halsampler file (no header, no time column) against the program: only the rows of its
    # feed moves count (the CLI's default with --program), the worst error named by line.
    log_file = LOGS / "halsampler.txt"
    program = MACHINE_FILE.parents[1] / "tests" / "data" / "linuxcnc" / "c_reversal.ngc"
    out = tmp_path / "o"
    columns = "X=#2,Y=#3,Z=#4,B=#5,C=#6,line=#7"
    expected = run_json(cli, ["analyze", str(log_file), "--machine", "linuxcnc-xyzbc-trt",
                              "--program", str(program), "--period", "0.001", "--columns", columns,
                              "--out", str(out)], out / "summary.json")
    m = rotsync.builtin_machine("linuxcnc-xyzbc-trt")
    mp = rotsync.apply_column_spec(rotsync.linuxcnc_preset(m), columns, m)
    mp.time = None
    mp.period_s = 0.001
    log = rotsync.read_log(str(log_file), mp)
    nominal = rotsync.read_program_file(str(program), rotsync.ReadOptions(machine=m)).path
    t0 = rotsync.motion_start_s(log)
    stats, _ = rotsync.analyze_log(log, nominal, m,
                                   rotsync.LogAnalysisConfig(t0_s=t0, feed_moves_only=True), record=False)
    feed = nominal.points[-1].feed_mm_s * 60.0
    got = log_record(stats, log, len(log), t0, nominal, m, log_file, feed, "feed moves of the program")
    for row in expected:  # the layout the CLI recognised from the header: a CLI step
        assert row.pop("log_layout")["format"]
        assert row.pop("log_warnings") == []
    assert_same(got, expected)
    assert stats.max_abs_error_line in (4, 5) and stats.cycles < len(log)  # the two feed moves


def test_analyze_three_axis_trace_with_constants_equals_the_cli(cli, tmp_path):
    # X, Y, C logged only: Z and B given as constants (--constant), a time window (--t-range).
    log_file = LOGS / "xyc_only.csv"
    out = tmp_path / "o"
    expected = run_json(cli, ["analyze", str(log_file), "--machine", "linuxcnc-xyzbc-trt",
                              "--polyline", "-20,10,0;0,10,0;20,10,0", "--feed", "1200",
                              "--constant", "Z=0,B=0", "--t-range", "0.5:", "--out", str(out)],
                        out / "summary.json")
    m = rotsync.builtin_machine("linuxcnc-xyzbc-trt")
    mp = rotsync.apply_constant_spec(rotsync.linuxcnc_preset(m), "Z=0,B=0", m)
    assert mp.constant[2] == 0.0 and mp.constant[3] == 0.0 and mp.constant[0] is None
    log = rotsync.read_log(str(log_file), mp)
    rows_read = len(log)
    log = log.select(log.arrays()["t"] >= 0.5)
    nominal = rotsync.make_path([[-20.0, 10, 0], [0.0, 10, 0], [20.0, 10, 0]], [[0.0, 0, 1]] * 3, None,
                                1200 / 60)
    t0 = rotsync.motion_start_s(log)
    stats, _ = rotsync.analyze_log(log, nominal, m, rotsync.LogAnalysisConfig(t0_s=t0), record=False)
    got = log_record(stats, log, rows_read, t0, nominal, m, log_file, 1200.0, "all rows")
    for row in expected:  # the layout the CLI recognised from the header: a CLI step
        assert row.pop("log_layout")["format"]
        assert row.pop("log_warnings") == []
    assert_same(got, expected)


def test_log_mapping_fields_are_validated():
    mp = rotsync.LogMapping()
    with pytest.raises(rotsync.Error, match="skip_rows"):
        mp.skip_rows = -1
    with pytest.raises(rotsync.Error, match="finite"):
        mp.constant = [None, None, math.nan, None, None]
    mp.skip_rows = 3
    assert mp.skip_rows == 3
