"""Filters from Python against direct convolution and the moments' closed forms."""
import numpy as np
import pytest

import rotsync


def box_kernel(taps):
    k = np.array([1.0])
    for n in taps:
        k = np.convolve(k, np.full(n, 1.0 / n))
    return k


def test_kernel_is_the_convolution_of_the_boxes():
    f = rotsync.moving_average_chain([0.1, 0.064], 0.001)
    assert rotsync.taps(f) == [100, 64]
    np.testing.assert_allclose(rotsync.kernel(f), box_kernel([100, 64]), rtol=0, atol=1e-15)
    assert rotsync.span_cycles(f) == 99 + 63
    assert rotsync.effective_time_constants(rotsync.moving_average_chain([0.0104], 0.001)) == pytest.approx([0.010])


def test_moments_are_the_sums_of_the_stage_moments():
    dt = 0.001
    f = rotsync.moving_average_chain([0.1, 0.064, 0.02], dt)
    mo = rotsync.moments(list(rotsync.kernel(f)), dt)
    ns = np.array([100, 64, 20])
    assert mo.mean_delay_s == pytest.approx(np.sum((ns - 1) * dt / 2), rel=1e-12)
    assert mo.variance_s2 == pytest.approx(np.sum((ns ** 2 - 1) * dt ** 2 / 12), rel=1e-10)


def test_filter_chain_run_equals_direct_convolution():
    f = rotsync.moving_average_chain([0.01, 0.004], 0.001)
    rng = np.random.default_rng(7)
    x = np.cumsum(rng.normal(size=(300, 5)), axis=0)
    y = rotsync.FilterChain(f, 5).run(x)
    k = box_kernel([10, 4])
    padded = np.vstack([np.tile(x[0], (len(k) - 1, 1)), x])  # standstill before the start
    for c in range(5):
        expected = np.convolve(padded[:, c], k)[len(k) - 1: len(k) - 1 + len(x)]
        np.testing.assert_allclose(y[:, c], expected, rtol=0, atol=1e-9)
    one = rotsync.FilterChain(f, channels=1)
    np.testing.assert_allclose(one.run(x[:, 0]), y[:, 0], atol=1e-12)


def test_filter_chain_step_follows_run():
    f = rotsync.moving_average_chain([0.005], 0.001)
    ch = rotsync.FilterChain(f, 1)
    ch.reset([0.0])
    outs = [ch.step([1.0])[0] for _ in range(6)]
    np.testing.assert_allclose(outs, [0.2, 0.4, 0.6, 0.8, 1.0, 1.0], atol=1e-15)


def test_bad_filter_raises_naming_the_value():
    with pytest.raises(rotsync.Error, match="cycle"):
        rotsync.validate(rotsync.moving_average_chain([0.1], 0.5))
    with pytest.raises(rotsync.Error):
        rotsync.kernel(rotsync.moving_average_chain([], 0.001))
    with pytest.raises(rotsync.Error, match="channels must be 1 or 5"):
        rotsync.FilterChain(rotsync.paper_filter(), 3)


def test_scheme_names():
    assert rotsync.to_string(rotsync.Scheme.Wcs) == "wcs"
    assert rotsync.parse_scheme("mcs") == rotsync.Scheme.Mcs
    assert rotsync.parse_scheme("xyz") is None
