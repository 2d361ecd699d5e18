"""Paths from numpy arrays: validation, cumulative length, evaluate round trip."""
import numpy as np
import pytest

import rotsync


def random_path_arrays(n=12, seed=1):
    rng = np.random.default_rng(seed)
    tips = np.cumsum(rng.uniform(-10, 10, (n, 3)), axis=0)
    ori = rng.normal(size=(n, 3))
    ori /= np.linalg.norm(ori, axis=1, keepdims=True)
    rot = rng.uniform(-1, 1, (n, 2))
    feed = rng.uniform(10, 200, n)
    return tips, ori, rot, feed


def test_make_path_from_arrays_keeps_the_vertices():
    tips, ori, rot, feed = random_path_arrays()
    p = rotsync.make_path(tips, ori, rot, feed)
    assert len(p) == len(tips) and p.size() == len(tips)
    np.testing.assert_array_equal(p.tips, tips)
    np.testing.assert_allclose(p.orientations, ori, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(p.rotary, rot)
    np.testing.assert_array_equal(p.feed_mm_s, feed)


def test_cumulative_length_is_the_sum_of_segment_lengths():
    tips, ori, rot, feed = random_path_arrays()
    p = rotsync.make_path(tips, ori, rot, feed)
    expected = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(tips, axis=0), axis=1))])
    np.testing.assert_allclose(p.s_mm, expected, rtol=1e-14, atol=1e-12)
    assert p.length_mm() == pytest.approx(expected[-1], rel=1e-14)


def test_evaluate_at_the_vertices_returns_them():
    tips, ori, rot, feed = random_path_arrays()
    p = rotsync.make_path(tips, ori, rot, feed)
    e = rotsync.evaluate(p, p.s_mm)
    np.testing.assert_allclose(e["tip"], tips, rtol=0, atol=1e-9)
    np.testing.assert_allclose(e["orientation"], ori, rtol=0, atol=1e-12)
    np.testing.assert_allclose(e["rotary"], rot, rtol=0, atol=1e-12)
    for i in (0, 5, len(tips) - 1):
        q = rotsync.evaluate(p, float(p.s_mm[i]))
        np.testing.assert_allclose(q.tip, tips[i], rtol=0, atol=1e-9)


def test_evaluate_midway_is_linear_in_path_length():
    tips = np.array([[0.0, 0, 0], [10, 0, 0], [10, 20, 0]])
    ori = np.tile([0.0, 0, 1], (3, 1))
    p = rotsync.make_path(tips, ori, feed_mm_s=50.0)
    e = rotsync.evaluate(p, np.array([5.0, 20.0, -1.0, 99.0]))
    np.testing.assert_allclose(e["tip"], [[5, 0, 0], [10, 10, 0], [0, 0, 0], [10, 20, 0]], atol=1e-12)
    assert e["rotary"] is None


def test_path_points_list_gives_the_same_path_as_arrays():
    tips, ori, rot, feed = random_path_arrays(5)
    pts = [rotsync.PathPoint(tip=t, orientation=o, rotary=r, feed_mm_s=f)
           for t, o, r, f in zip(tips, ori, rot, feed)]
    a = rotsync.make_path(pts)
    b = rotsync.make_path(tips, ori, rot, feed)
    np.testing.assert_array_equal(a.s_mm, b.s_mm)


def test_non_positive_feed_raises_naming_the_point_and_the_feed():
    tips, ori, rot, feed = random_path_arrays()
    feed[3] = 0.0
    with pytest.raises(rotsync.Error, match=r"feed must be > 0 mm/min \(got 0 mm/min\)") as info:
        rotsync.make_path(tips, ori, rot, feed)
    assert "path point 3" in info.value.message
    assert isinstance(info.value, ValueError)


def test_non_unit_orientation_raises():
    tips, ori, rot, feed = random_path_arrays()
    ori[2] *= 2.0
    with pytest.raises(rotsync.Error, match="unit vector"):
        rotsync.make_path(tips, ori, rot, feed)


def test_wrong_array_shapes_raise_naming_the_parameter():
    tips, ori, rot, feed = random_path_arrays()
    with pytest.raises(rotsync.Error, match=r"tips: expected an array of shape \(N, 3\), got shape \(12, 2\)"):
        rotsync.make_path(tips[:, :2], ori, rot, feed)
    with pytest.raises(rotsync.Error, match="orientations: expected 12 rows"):
        rotsync.make_path(tips, ori[:5], rot, feed)
    with pytest.raises(rotsync.Error, match="rotary"):
        rotsync.make_path(tips, ori, rot[:, :1], feed)
    with pytest.raises(rotsync.Error, match="feed_mm_s"):
        rotsync.make_path(tips, ori, rot, feed[:3])


def test_interpolator_reaches_the_end_at_length_over_feed():
    tips = np.array([[0.0, 0, 0], [30, 40, 0]])
    p = rotsync.make_path(tips, np.tile([0.0, 0, 1], (2, 1)), feed_mm_s=25.0)
    it = rotsync.Interpolator(p, rotsync.InterpConfig(cycle_s=0.001))
    assert it.motion_time_s() == pytest.approx(50.0 / 25.0, rel=1e-12)
    samples = list(it)
    assert len(samples) == it.cycle_count()
    assert samples[-1].s_mm == pytest.approx(50.0)
