"""rotsync.Simulator, the workspace driven cycle by cycle, and the errors of NC programs: the
samples stepped equal the series simulate() records; every located error of a program is
reported. Expected lines and columns are counted by hand in the texts below."""
import numpy as np
import pytest

import rotsync


def _reversal():
    m = rotsync.paper_machine()
    cfg = rotsync.ReversalConfig(blocks_per_half=10)
    return rotsync.reversal_path(cfg, m), m


@pytest.mark.parametrize("scheme", [rotsync.Scheme.Mcs, rotsync.Scheme.Wcs])
def test_stepping_yields_the_series_simulate_records(scheme):
    path, m = _reversal()
    cfg = rotsync.SimConfig(scheme=scheme)
    rec = rotsync.simulate(path, m, cfg)
    sim = rotsync.Simulator(path, m, cfg)
    n = sim.cycle_count
    samples = list(sim)
    assert len(samples) == n == len(rec["t"])
    assert sim.step() is None  # the end stays the end
    assert np.array_equal(np.array([s.t_s for s in samples]), rec["t"])
    assert np.array_equal(np.array([s.error_mm for s in samples]), rec["error"])
    assert sim.stats.max_abs_error_mm == rec.stats.max_abs_error_mm
    assert sim.stats.cycles == n


def test_step_then_run_finishes_the_same_run():
    path, m = _reversal()
    cfg = rotsync.SimConfig()
    whole = rotsync.simulate(path, m, cfg, record=False).stats
    sim = rotsync.Simulator(path, m, cfg)
    for _ in range(100):
        assert sim.step() is not None
    st = sim.run()
    assert st.cycles == whole.cycles
    assert st.max_abs_error_mm == whole.max_abs_error_mm


def test_every_error_of_a_program_is_reported():
    text = "G0 X0 Y0 F600\nG1 X1 G12.3\nG1 X2\nG1 X3 Y1 X4\nG1 @1=5\n"
    with pytest.raises(rotsync.Error) as e:
        rotsync.read_program(text, "p.nc", rotsync.ReadOptions(dialect="fanuc"))
    got = [(d["line"], d["column"]) for d in e.value.errors]
    assert got == [(2, 7), (4, 10), (5, 4)]
    assert str(e.value).count("\n") == 2
    assert (e.value.line, e.value.column) == (2, 7)
    with pytest.raises(rotsync.Error) as one:
        rotsync.read_program(text, "p.nc", rotsync.ReadOptions(dialect="fanuc", max_errors=1))
    assert len(one.value.errors) == 2  # the first error and the note that reading stopped
    assert "stopped after 1 error" in one.value.errors[1]["message"]
