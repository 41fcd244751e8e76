"""The scalar table lookup of the compiled models against numpy's own interpolation."""

import numba as nb
import numpy as np

from pendctl.model.formulas import table_value


@nb.njit
def _compiled_lookups(x, xs, ys):
    out = np.empty(x.size)
    for i in range(x.size):
        out[i] = table_value(x[i], xs, ys)
    return out


def test_table_value_equals_numpy_interp_to_the_last_bit():
    rng = np.random.default_rng(7)
    xs = np.cumsum(rng.uniform(0.01, 2.0, 611)) - 300.0  # a non-uniform, increasing grid
    ys = rng.normal(size=xs.size) * 1e-3
    x = np.concatenate(
        [rng.uniform(xs[0] - 50, xs[-1] + 50, 5000), xs, [xs[0], xs[-1], -np.inf, np.inf]]
    )
    expected = np.interp(x, xs, ys)
    np.testing.assert_array_equal(_compiled_lookups(x, xs, ys), expected)
    np.testing.assert_array_equal([table_value(v, xs, ys) for v in x[:50]], expected[:50])
    assert np.isnan(_compiled_lookups(np.array([np.nan]), xs, ys)[0])


def test_table_value_of_a_two_point_table_is_the_straight_line():
    xs, ys = np.array([1.0, 3.0]), np.array([2.0, -2.0])
    np.testing.assert_array_equal(
        _compiled_lookups(np.array([0.0, 1.0, 1.5, 2.0, 3.0, 9.0]), xs, ys),
        [2.0, 2.0, 1.0, 0.0, -2.0, -2.0],
    )
