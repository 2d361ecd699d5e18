"""LinuxCNC 2.9's motion from its INI (rotsync.simulate_linuxcnc) against a log LinuxCNC itself
sampled for the same program and configuration (tests/data/linuxcnc-harness/README.md)."""
import os

import numpy as np
import pytest

import rotsync

SRC = os.path.join(os.path.dirname(__file__), "..", "..")
INI = os.path.join(SRC, "tests", "linuxcnc", "xyzbc-trt.ini")


def motion_start(j):
    moved = np.any(j != j[0], axis=1)
    return int(np.argmax(moved))


def test_the_model_reproduces_linuxcncs_log_cycle_by_cycle():
    prog = os.path.join(SRC, "tests", "linuxcnc", "programs", "c_reversal.ngc")
    r = rotsync.simulate_linuxcnc(prog, INI)
    assert r["joint"].shape[1] == 5 and r["world"].shape[1] == 6
    assert r["segments"] == 3 and r["warnings"] == []
    log = np.loadtxt(os.path.join(SRC, "tests", "data", "linuxcnc-harness", "c_reversal.csv"),
                     delimiter=",", skiprows=1)[:, 1:6]
    a, b = motion_start(log), motion_start(r["joint"])
    n = min(len(log) - a, len(r["joint"]) - b)
    assert n > 2300
    d = np.abs(log[a - 1:a + n - 1] - r["joint"][b - 1:b + n - 1])
    assert d[:, :3].max() <= 1e-6  # mm: the log's 6 decimals
    assert d[:, 3:].max() <= 1e-3  # deg
    assert rotsync.sim.simulate_linuxcnc is rotsync.simulate_linuxcnc


def test_what_the_model_cannot_reproduce_raises_naming_the_line(tmp_path):
    p = tmp_path / "arc.ngc"
    p.write_text("G21\nG1 X1 F100\nG3 X2 Y1 R1\nM2\n")
    with pytest.raises(rotsync.Error) as info:
        rotsync.simulate_linuxcnc(str(p), INI)
    assert (info.value.line, info.value.column) == (3, 1)
    assert "arc" in info.value.message
