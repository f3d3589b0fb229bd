"""The wheel-path crossing search (issue 25): the windowed search over q segments sorted by x finds the
points, in the order, of testing every pair of segments (the brute-force reference below)."""

import math

import numpy as np
import pytest

from pawjump.metrics.jump import CLEAR_OF_GROUND_M, _crossings


def every_pair(px, ph, qx, qh, clear):
    """Every (p segment, q segment) pair tested, in that order: the definition the kernel keeps."""
    def airborne(h):
        return [i for i in range(len(h) - 1) if h[i] > clear and h[i + 1] > clear]

    out = []
    for i in airborne(ph):
        rx, ry = px[i + 1] - px[i], ph[i + 1] - ph[i]
        for j in airborne(qh):
            if (max(qx[j], qx[j + 1]) < min(px[i], px[i + 1]) or min(qx[j], qx[j + 1]) > max(px[i], px[i + 1])
                    or max(qh[j], qh[j + 1]) < min(ph[i], ph[i + 1]) or min(qh[j], qh[j + 1]) > max(ph[i], ph[i + 1])):
                continue
            sx, sy = qx[j + 1] - qx[j], qh[j + 1] - qh[j]
            cross = rx * sy - ry * sx
            if abs(cross) <= 1e-15:
                continue
            dx, dy = qx[j] - px[i], qh[j] - ph[i]
            t, u = (dx * sy - dy * sx) / cross, (dx * ry - dy * rx) / cross
            if 0.0 <= t <= 1.0 and 0.0 <= u <= 1.0:
                out.append((px[i] + t * rx, ph[i] + t * ry, float(i), t))
    return np.array(out).reshape(-1, 4)


def _paths(rng, kind, n, m):
    if kind == "forward":      # a rolling robot: x mostly increasing, some steps back
        px, qx = np.cumsum(rng.uniform(-0.01, 0.03, n)), np.cumsum(rng.uniform(-0.01, 0.03, m))
    elif kind == "scattered":  # long segments in every direction
        px, qx = rng.uniform(0, 1, n), rng.uniform(0, 1, m)
    else:                      # shared x values (vertical and collinear segments)
        px, qx = np.round(rng.uniform(0, 1, n), 1), np.round(rng.uniform(0, 1, m), 1)
    return px, rng.uniform(-0.01, 0.1, n), qx, rng.uniform(-0.01, 0.1, m)


@pytest.mark.parametrize("kind", ["forward", "scattered", "gridded"])
def test_the_window_finds_what_every_pair_finds(kind):
    rng = np.random.default_rng(7)
    found = 0
    for _ in range(300):
        n, m = (int(v) for v in rng.integers(2, 50, size=2))
        px, ph, qx, qh = _paths(rng, kind, n, m)
        for clear in (CLEAR_OF_GROUND_M, 0.0, -math.inf):
            got, want = _crossings(px, ph, qx, qh, clear), every_pair(px, ph, qx, qh, clear)
            np.testing.assert_array_equal(got, want)
            found += len(want)
    assert found > 100     # the cases cross often enough to mean something


def test_a_non_finite_point_breaks_no_segment_but_its_own():
    rng = np.random.default_rng(3)
    px, ph, qx, qh = _paths(rng, "forward", 40, 40)
    ph[10] = np.nan
    qx[20] = np.nan
    for clear in (CLEAR_OF_GROUND_M, -math.inf):
        np.testing.assert_array_equal(_crossings(px, ph, qx, qh, clear), every_pair(px, ph, qx, qh, clear))


def test_first_only_is_the_first_point_of_the_whole_search():
    rng = np.random.default_rng(11)
    for _ in range(200):
        px, ph, qx, qh = _paths(rng, "scattered", 30, 30)
        for clear in (CLEAR_OF_GROUND_M, -math.inf):
            whole = _crossings(px, ph, qx, qh, clear)
            first = _crossings(px, ph, qx, qh, clear, True)
            np.testing.assert_array_equal(first, whole[:1])
