"""run_reversal from Python gives the same summary.json records as `rotsync reversal`."""
import json
import subprocess

import pytest

import rotsync
from compare import assert_same


def run_cli(cli, tmp_path, args):
    out = tmp_path / "out"
    subprocess.run([cli, "reversal", *args, "--out", str(out)], check=True, capture_output=True)
    return json.loads((out / "summary.json").read_text())


def python_records(feeds, schemes, test_kw, fir, cycle, machine_name="paper-bc", feed_limit=False):
    """The records `rotsync reversal` writes, with the axis loads of every run (and, for WCS
    with feed_limit, the feed search) as the CLI computes them."""
    machine = rotsync.builtin_machine(machine_name)
    filt = rotsync.moving_average_chain(fir, cycle)
    records = []
    for f in feeds:
        cfg = rotsync.ReversalConfig(feed_mm_min=f, **test_kw)
        for scheme in schemes:
            sim = rotsync.SimConfig(scheme=scheme, filter=filt)
            loads = rotsync.AxisLoadAccumulator(machine, cycle)
            summary = rotsync.run_reversal(cfg, machine, sim, sink=loads.add)
            series = f"reversal_{cfg.axis}_F{f:g}_{rotsync.to_string(scheme)}.csv"
            run = rotsync.ReversalRun(test=cfg, scheme=scheme, filter=filt, machine=machine.name,
                                      summary=summary, series_file=series, loads=loads.finish())
            if feed_limit and scheme == rotsync.Scheme.Wcs:
                def path_at(k):
                    c = rotsync.ReversalConfig(feed_mm_min=f * k, **test_kw)
                    return rotsync.reversal_path(c, machine)
                run.feed_limit = rotsync.feed_within_limits(
                    path_at, machine, rotsync.reversal_sim_config(cfg, sim), run.loads,
                    cfg.length_mm / (f / 60.0))
            records.append(run.to_dict())
    return records


BOTH = [rotsync.Scheme.Mcs, rotsync.Scheme.Wcs]


def test_default_settings_equal_the_cli_summary(cli, tmp_path):
    expected = run_cli(cli, tmp_path, ["--feed", "9180,7120,3060"])
    got = python_records([9180, 7120, 3060], BOTH, {}, [0.1, 0.064], 0.001)
    assert_same(got, expected)


def test_non_default_settings_equal_the_cli_summary(cli, tmp_path):
    args = ["--feed", "5000", "--x0", "80", "--length", "160", "--y-start", "-70", "--peak", "-30",
            "--blocks", "3", "--fir", "0.05,0.0125", "--cycle", "0.0005"]
    expected = run_cli(cli, tmp_path, args)
    got = python_records([5000], BOTH,
                         dict(offset_mm=80, length_mm=160, y_start_mm=-70, peak_deg=-30,
                              blocks_per_half=3), [0.05, 0.0125], 0.0005)
    assert_same(got, expected)


def test_b_axis_variant_equals_the_cli_summary(cli, tmp_path):
    expected = run_cli(cli, tmp_path, ["--axis", "B", "--feed", "7120", "--scheme", "mcs",
                                       "--y-start", "-91.8"])
    got = python_records([7120], [rotsync.Scheme.Mcs], dict(axis="B"), [0.1, 0.064], 0.001)
    assert_same(got, expected)


def test_feed_limit_equals_the_cli_summary(cli, tmp_path):
    expected = run_cli(cli, tmp_path, ["--feed", "3060", "--scheme", "wcs", "--feed-limit"])
    got = python_records([3060], [rotsync.Scheme.Wcs], {}, [0.1, 0.064], 0.001, feed_limit=True)
    assert "feed_limit" in expected[0] and "axis_loads" in expected[0]
    assert_same(got, expected)


def test_summary_json_text_matches_the_cli_file(cli, tmp_path):
    expected = run_cli(cli, tmp_path, ["--feed", "7120", "--scheme", "wcs"])
    m = rotsync.builtin_machine("paper-bc")
    cfg = rotsync.ReversalConfig(feed_mm_min=7120)
    sim = rotsync.SimConfig(scheme=rotsync.Scheme.Wcs)
    loads = rotsync.AxisLoadAccumulator(m, 0.001)
    run = rotsync.ReversalRun(cfg, rotsync.Scheme.Wcs, sim.filter, m.name,
                              rotsync.run_reversal(cfg, m, sim, loads.add), "reversal_C_F7120_wcs.csv",
                              loads=loads.finish())
    assert_same(json.loads(rotsync.reversal_summary_json([run])), expected)


def test_bad_feed_raises_the_cli_message(cli, tmp_path):
    proc = subprocess.run([cli, "reversal", "--feed=-5", "--out", str(tmp_path / "o")],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    cli_line = proc.stderr.strip()
    assert not (tmp_path / "o").exists()
    with pytest.raises(rotsync.Error) as info:
        rotsync.run_reversal(rotsync.ReversalConfig(feed_mm_min=-5), rotsync.builtin_machine("paper-bc"))
    err = info.value
    # The library names its field; the CLI the flag that set it (same range, same value).
    assert err.message == "feed_mm_min must be in [0.001, 1e+06] mm/min (got -5)"
    assert cli_line == "rotsync: error: " + str(err).replace("feed_mm_min", "--feed")
    assert err.exit_status == proc.returncode
    assert err.code_name == "InvalidArgument" and err.code == 100
