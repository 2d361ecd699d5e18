"""rotsync.tradeoff on executors: a process pool and a Dask LocalCluster (2 worker processes)
return the local run's tradeoff.json, run by run; the MCS run at scale 1 has the contour error
rotsync.run_reversal finds for the same test (the single-run path)."""
import concurrent.futures
import math
import pickle

import pytest

import rotsync


def _args():
    test = rotsync.ReversalConfig(feed_mm_min=9180.0)
    spec = rotsync.TradeoffSpec(filter_scales=[0.5, 1.0], tolerances_mm=[0.1], rotary_tolerances_rad=[0.0175])
    return test, rotsync.paper_machine(), rotsync.SimConfig(), spec


def test_local_runs_and_the_single_run_path():
    test, machine, base, spec = _args()
    rep = rotsync.tradeoff(test, machine, base, spec)
    runs = rep["runs"]
    assert len(runs) == spec.jobs() == 4
    assert [r["scheme"] for r in runs] == ["mcs", "mcs", "wcs", "planned"]
    direct = rotsync.run_reversal(test, machine, rotsync.SimConfig(scheme=rotsync.Scheme.Mcs))
    assert math.isclose(runs[1]["max_abs_contour_error_mm"], direct.max_abs_error_mm, rel_tol=1e-12)
    assert any(r["pareto"] for r in runs)


def test_spec_pickles_and_a_bad_spec_names_its_field():
    _, _, _, spec = _args()
    back = pickle.loads(pickle.dumps(spec))
    assert back.filter_scales == spec.filter_scales and back.tolerances_mm == spec.tolerances_mm
    with pytest.raises(rotsync.Error, match="filter_scales"):
        rotsync.tradeoff(rotsync.ReversalConfig(), rotsync.paper_machine(), spec=rotsync.TradeoffSpec(filter_scales=[]))


def test_a_process_pool_gives_the_local_runs():
    test, machine, base, spec = _args()
    local = rotsync.tradeoff(test, machine, base, spec)
    with concurrent.futures.ProcessPoolExecutor(max_workers=2) as ex:
        remote = rotsync.tradeoff(test, machine, base, spec, executor=ex)
    assert remote == local


def test_a_dask_local_cluster_gives_the_local_runs():
    distributed = pytest.importorskip("distributed")
    test, machine, base, spec = _args()
    local = rotsync.tradeoff(test, machine, base, spec)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        remote = rotsync.tradeoff(test, machine, base, spec, executor=client)
    assert remote == local
