"""rotsync.simulate_file is `rotsync simulate PROGRAM` (run::simulate): for the same program and
settings its report equals the CLI's summary.json key by key (axis loads, limit violations and
worst blocks included), its own summary.json and time series are the CLI's bytes, and the
controller model given as the CLI's text (ControllerSpec) resolves to the same runs."""
import json
import subprocess

import pytest

import rotsync
from compare import assert_same, run_json

BOTH = [rotsync.Scheme.Mcs, rotsync.Scheme.Wcs]
CONTROLLER = ["--accdec", "fir:0.05+exp:0.01", "--axis-accdec", "rotary=exp:0.03", "--servo",
              "kv=40,ff=0.5"]


def reversal_program(tmp_path):
    m = rotsync.builtin_machine("paper-bc")
    test = rotsync.ReversalConfig(feed_mm_min=9180, blocks_per_half=2)
    opt = rotsync.WriteOptions(machine=m, comments=[rotsync.reversal_marker(test)])
    program = tmp_path / "rev.nc"
    program.write_text(rotsync.write_program(rotsync.reversal_path(test, m), "fanuc", opt))
    return m, program


def test_simulate_file_equals_the_cli_summary_key_by_key(cli, tmp_path):
    m, program = reversal_program(tmp_path)
    out = tmp_path / "cli"
    proc = subprocess.run([cli, "simulate", str(program), *CONTROLLER, "--worst", "3", "--out",
                           str(out)], check=True, capture_output=True, text=True)
    expected = json.loads((out / "summary.json").read_text())
    spec = rotsync.ControllerSpec(accdec="fir:0.05+exp:0.01", axis_accdec=["rotary=exp:0.03"],
                                  servo="kv=40,ff=0.5")
    sim = rotsync.resolve_sim_config(spec, m)
    py_out = tmp_path / "py"
    rep = rotsync.simulate_file(str(program), m, sim, BOTH, worst_blocks=3, out=str(py_out))
    got = rep.to_dict()
    assert_same(got, expected, rel=0, abs_tol=0)
    for run, record in zip(rep.runs, expected):
        for key in ("axis_loads", "limit_violations", "worst_blocks"):
            assert key in record, key
        assert run.stats.max_abs_error_mm == record["max_abs_contour_error_mm"]
        assert run.stats.max_abs_error_line == record["max_abs_contour_error_line"]
        assert run.loads.to_dict() == record["axis_loads"]
        assert run.worst_block_count == len(record["worst_blocks"]) == 3
        assert run.series_file == record["series_csv"]
        assert (py_out / run.series_file).read_bytes() == (out / run.series_file).read_bytes()
    assert json.loads((py_out / "summary.json").read_text()) == expected
    assert rep.lines == expected[0]["lines"] and rep.dialect == expected[0]["dialect"]
    assert rep.table() and rep.table() in proc.stdout  # the table the CLI prints


def test_simulate_file_without_out_writes_nothing_and_reports_the_same(cli, tmp_path):
    m, program = reversal_program(tmp_path)
    out = tmp_path / "cli"
    expected = run_json(cli, ["simulate", str(program), "--scheme", "mcs", "--series", "none",
                              "--out", str(out)], out / "summary.json")
    rep = rotsync.simulate_file(str(program), m, schemes=[rotsync.Scheme.Mcs], series="none")
    assert_same(rep.to_dict(), expected, rel=0, abs_tol=0)
    assert rep.runs[0].series_file == ""


def test_controller_spec_errors_name_the_setting_the_cli_names_as_its_flag(cli, tmp_path):
    m, program = reversal_program(tmp_path)
    cases = [(dict(axis_accdec=["C=exp:0.03", "B=exp:0"]), "axis_accdec[1]",
              ["--axis-accdec", "C=exp:0.03", "--axis-accdec", "B=exp:0"],
              "--axis-accdec B=exp:0: "),
             (dict(servo="kv=0"), "servo", ["--servo", "kv=0"], "--servo: "),
             (dict(accdec="zz:1"), "accdec", ["--accdec", "zz:1"], "--accdec: ")]
    for kw, field, flags, lead in cases:
        with pytest.raises(rotsync.Error) as e:
            rotsync.resolve_sim_config(rotsync.ControllerSpec(**kw), m)
        assert e.value.field == field
        proc = subprocess.run([cli, "simulate", str(program), *flags, "--out",
                                             str(tmp_path / "x")], capture_output=True, text=True)
        assert proc.returncode == 2
        # The CLI's message is the library's, led by the flag (and entry) that gave the text.
        assert proc.stderr.strip() == f"rotsync: error: {lead}{e.value.message}"
