"""A user's script, type-checked by mypy --strict against the installed stubs and then run:
the reversal test at F9180 under both schemes, and FK of IK along the path."""

import numpy as np
import numpy.typing as npt

import rotsync

machine: rotsync.Machine = rotsync.paper_machine()
test = rotsync.ReversalConfig(feed_mm_min=9180)
steps: dict[str, float] = {}
for scheme in (rotsync.Scheme.Mcs, rotsync.Scheme.Wcs):
    summary = rotsync.run_reversal(test, machine, rotsync.SimConfig(scheme=scheme))
    assert summary.step_mm is not None
    steps[str(scheme)] = summary.step_mm
mcs, wcs = steps[str(rotsync.Scheme.Mcs)], steps[str(rotsync.Scheme.Wcs)]
assert abs(mcs) > 0.3 and abs(wcs) < 1e-6, steps   # the paper's §4.5: > 0.3 mm at F9180

path = rotsync.reversal_path(test, machine)
tips: npt.NDArray[np.float64] = np.array([p.tip for p in path.points])
axes = rotsync.inverse(machine, tips, np.array([p.orientation for p in path.points]))
back = rotsync.forward(machine, axes)["tip"]
assert float(np.max(np.abs(back - tips))) < 1e-9
try:
    rotsync.run_reversal(rotsync.ReversalConfig(feed_mm_min=-5), machine)
    raise SystemExit("a negative feed was accepted")
except rotsync.Error as e:
    assert e.exit_status == 2
print(f"step: mcs {mcs:+.4f} mm, wcs {wcs:+.2e} mm")
