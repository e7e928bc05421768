import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from qkinlib.encoding import Axis, Grid


def test_resolutions_eq_2_wrapping_and_qiskit_bit_order():
    angle, length = Axis("theta", 0.0, 2 * np.pi, 9, periodic=True), Axis("l", 0.1, 2.0, 9)
    assert angle.levels == 512 and angle.resolution == pytest.approx(2 * np.pi / 512)
    assert np.degrees(angle.resolution) == pytest.approx(0.703125)
    assert round(angle.resolution, 5) == 0.01227 and round(length.resolution, 5) == 0.00372
    assert length.resolution == pytest.approx(1.9 / 511)
    # a bounded axis follows Eq. (2), a periodic one wraps
    a = Axis("l", 0.1, 2.0, 3)
    assert a.values[0] == 0.1 and a.values[-1] == pytest.approx(2.0)  # both bounds are levels
    z = np.array([0.1, 0.3, 0.37, 1.0, 2.0])
    np.testing.assert_array_equal(a.index(z), np.floor((z - 0.1) / 1.9 * 7).astype(int))
    assert a.index(a.values[5] - 1e-6) == 4  # just below a level floors to the one before
    assert a.index(a.values[5] - 1e-6, rounding="nearest") == 5
    p = Axis("q", 0.0, 2 * np.pi, 4, periodic=True)
    assert len(p.values) == 16 and p.values[-1] < 2 * np.pi
    assert p.index(2 * np.pi) == 0 and p.index(-p.resolution) == 15
    assert p.index(2 * np.pi + 3 * p.resolution) == 3
    grid = Grid([Axis("a", 0, 1, 2), Axis("b", 0, 1, 3)])
    k = grid.join(np.array([2, 5]))  # axis a holds qubits 0-1 (rightmost), b qubits 2-4
    assert k == 2 + 5 * 4 and grid.bitstring(int(k)) == "101" + "10"
    assert list(grid.qubit_indices("b")) == [2, 3, 4] and grid.from_bitstring("101 10") == k
    np.testing.assert_array_equal(grid.split(k), [2, 5])
    assert grid.decode(np.arange(16).reshape(4, 4)).shape == (4, 4, 2)
    ranges = list(grid.chunks(7))
    covered = np.concatenate([np.arange(r.start, r.stop) for r in ranges])
    np.testing.assert_array_equal(covered, np.arange(grid.size))
    assert max(len(r) for r in ranges) <= 7


AXIS_SPEC = st.tuples(st.floats(-10, 10), st.floats(0.01, 10), st.integers(1, 6), st.booleans())


@settings(max_examples=60, deadline=None)
@given(st.lists(AXIS_SPEC, min_size=1, max_size=4), st.data())
def test_round_trip_index_value_index(specs, data):
    axes = [Axis(f"a{i}", lo, lo + span, n, periodic=p) for i, (lo, span, n, p) in enumerate(specs)]
    grid = Grid(axes)
    k = np.array(data.draw(st.lists(st.integers(0, grid.size - 1), min_size=1, max_size=20)))
    values = grid.decode(k)
    assert values.shape == (len(k), len(axes))
    np.testing.assert_array_equal(grid.encode(values), k)
    np.testing.assert_array_equal(grid.encode(values, rounding="nearest"), k)
    np.testing.assert_array_equal(grid.join(grid.split(k)), k)
    for i in k[:3]:
        assert grid.from_bitstring(grid.bitstring(int(i))) == i
        assert axes[0].value(grid.split(int(i))[0]) == values[list(k).index(i), 0]


GRID = Grid([Axis("a", 0, 1, 2), Axis("b", 0, 1, 2)])


def _axis(**kwargs):
    return Axis(**(dict(name="x", low=0.0, high=1.0, qubits=2) | kwargs))


@pytest.mark.parametrize(
    "call, error, match",
    [
        (lambda: _axis(low=1.0, high=1.0), ValueError, "low must be < high"),
        (lambda: _axis(low=2.0, high=1.0), ValueError, "low must be < high"),
        (lambda: _axis(qubits=0), ValueError, r"qubits must be an integer in \[1, 30\]"),
        (lambda: _axis(low=float("nan")), ValueError, "low must be finite"),
        (lambda: _axis(low=-1e308, high=1e308), ValueError, "span high - low = inf"),
        (lambda: _axis(qubits=2.5), TypeError, "qubits must be an integer"),
        (lambda: _axis(low="0"), TypeError, "low must be a real"),
        (lambda: _axis(unit=3), TypeError, "unit must be a string"),
        (lambda: _axis(unit=np.array("")), TypeError, "unit must be a string"),
        (lambda: GRID.decode(16), ValueError, r"index must hold indices in \[0, 15\]"),
        (lambda: GRID.decode(np.array([-1])), ValueError, "index"),
        (lambda: GRID.decode([1.5, 2.7]), TypeError, "index must be an array of integers"),
        (lambda: Grid(Axis("a", 0, 1, 1)), TypeError, "axes must be a sequence of Axis"),
        (lambda: GRID.encode([[1.5, 0.0]]), ValueError, r"value must be in \[0.0, 1.0\]"),
        (lambda: GRID.encode([[np.nan, 0.0]]), ValueError, "finite"),
        (lambda: GRID.from_bitstring("10"), ValueError, "bitstring"),
        (lambda: GRID.axis("c"), ValueError, "no axis"),
        (lambda: Grid([Axis("a", 0, 1, 1), Axis("a", 0, 1, 1)]), ValueError, "unique"),
        (lambda: Grid([Axis(f"a{i}", 0, 1, 9) for i in range(4)]).all_values(), ValueError, "GiB"),
    ],
)
def test_bad_axes_indices_values_and_grids_beyond_memory(call, error, match):
    with pytest.raises(error, match=match):
        call()
    assert Axis("x", 0.0, 1.0, 2, unit="").unit == "" and Axis("x", 0, 1, 2, unit="m").unit == "m"
