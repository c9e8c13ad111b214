"""Arrays: layouts, the least-squares map to (W, s), observability errors."""
import numpy as np
import pytest

from errbudget import Array, W_matrix
from errbudget.model.sources import rotation_about


def _random_W_s(rng):
    return W_matrix(rng.normal(size=3), rng.normal(size=3)), rng.normal(size=3)


@pytest.mark.parametrize(
    "arr, S, E, mode",
    [
        (Array.paper(1.0), 4, 12, "full"),
        (Array.tetrahedron(1.0), 4, 12, "full"),
        (Array.octahedron(1.0), 6, 18, "full"),
        (Array.cube(1.0), 8, 24, "full"),
        (Array.nine_single_axis(1.0), 4, 9, "offdiag"),
    ],
)
def test_standard_layouts(arr, S, E, mode):
    assert (arr.n_sensors, arr.n_elements, arr.mode) == (S, E, mode)
    np.testing.assert_allclose(np.linalg.norm(arr.directions, axis=1), 1.0)


@pytest.mark.parametrize("radius", [0.5, 2.0])
def test_regular_polyhedra_have_their_radius(radius):
    for arr in (Array.tetrahedron(radius), Array.octahedron(radius), Array.cube(radius)):
        np.testing.assert_allclose(np.linalg.norm(arr.sensor_positions, axis=1), radius)
        np.testing.assert_allclose(arr.sensor_positions.mean(axis=0), 0, atol=1e-15)


def test_paper_layout_columns_are_differences():
    """Paper layout: column k of W = (a_k - a_0) / l (DESIGN, 'The paper's model')."""
    rng = np.random.default_rng(0)
    l = 0.7
    arr = Array.paper(l)
    W, s = _random_W_s(rng)
    y = arr.readings(W, s).reshape(4, 3)  # sensor k, component i
    W_cols = np.stack([(y[k + 1] - y[0]) / l for k in range(3)], axis=1)
    np.testing.assert_allclose(W_cols, W, atol=1e-14)
    W_hat, s_hat = arr.fit_W(arr.readings(W, s))
    np.testing.assert_allclose(W_hat, W, atol=1e-13)
    np.testing.assert_allclose(s_hat, s, atol=1e-13)


def test_triads_least_squares_equals_design_formula():
    """DESIGN: T = Y Rb^T (Rb Rb^T)^-1 = [W | s], Rb = [r_1..r_N; 1..1]."""
    rng = np.random.default_rng(1)
    r = rng.normal(size=(7, 3))
    arr = Array.triads(r)
    W, s = _random_W_s(rng)
    y = arr.readings(W, s) + 1e-3 * rng.normal(size=21)  # noisy: least squares, not interpolation
    Y = y.reshape(7, 3).T
    Rb = np.vstack([r.T, np.ones(7)])
    T = Y @ Rb.T @ np.linalg.inv(Rb @ Rb.T)
    W_hat, s_hat = arr.fit_W(y)
    np.testing.assert_allclose(W_hat, T[:, :3], atol=1e-12)
    np.testing.assert_allclose(s_hat, T[:, 3], atol=1e-12)


@pytest.mark.parametrize("seed", range(5))
def test_single_axis_array_with_random_directions(seed):
    rng = np.random.default_rng(seed)
    E = 15
    arr = Array(rng.normal(size=(E, 3)), rng.normal(size=(E, 3)))
    assert arr.mode == "full" and arr.n_sensors == E
    W, s = _random_W_s(rng)
    W_hat, s_hat = arr.fit_W(arr.readings(W, s))
    np.testing.assert_allclose(W_hat, W, atol=1e-10)
    np.testing.assert_allclose(s_hat, s, atol=1e-10)


def test_rotated_triads_are_observable():
    rng = np.random.default_rng(2)
    base = Array.tetrahedron(1.0)
    R = rotation_about(rng.normal(size=(4, 3)), rng.uniform(0, np.pi, 4))
    dirs = np.einsum("kij,kej->kei", R, base.directions.reshape(4, 3, 3)).reshape(12, 3)
    arr = Array(base.positions, dirs, base.sensor)
    W, s = _random_W_s(rng)
    np.testing.assert_allclose(arr.fit_W(arr.readings(W, s))[0], W, atol=1e-12)


def test_nine_single_axis_observes_off_diagonals_only():
    rng = np.random.default_rng(3)
    arr = Array.nine_single_axis(1.0)
    W, s = _random_W_s(rng)
    W_hat, s_hat = arr.fit_W(arr.readings(W, s))
    off = ~np.eye(3, dtype=bool)
    np.testing.assert_allclose(W_hat[off], W[off], atol=1e-13)
    np.testing.assert_allclose(np.diag(W_hat), 0.0)
    np.testing.assert_allclose(s_hat, s, atol=1e-13)


def test_coplanar_triads_name_the_rank():
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.0]])
    with pytest.raises(ValueError, match=r"array: the readings determine rank 9 of the 12.*coplanar"):
        Array.triads(pos)


def test_too_few_elements_name_the_rank():
    rng = np.random.default_rng(4)
    with pytest.raises(ValueError, match=r"rank 8 of the 12 unknowns.*needs rank 12"):
        Array(rng.normal(size=(8, 3)), rng.normal(size=(8, 3)))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(positions=[[0, 0, np.nan]] * 12, directions=np.eye(3).tolist() * 4), "positions"),
        (dict(positions=np.zeros((12, 2)), directions=np.zeros((12, 3))), "positions"),
        (dict(positions=np.ones((12, 3)), directions=np.zeros((12, 3))), "directions"),
        (dict(positions=np.ones((12, 3)), directions=np.ones((11, 3))), "directions"),
        (dict(positions=np.random.default_rng(0).normal(size=(12, 3)), directions=np.ones((12, 3)),
              sensor=np.zeros(12, int)), "sensor"),
    ],
)
def test_bad_array_input_names_parameter(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Array(**kwargs)


def test_bad_layout_sizes():
    with pytest.raises(ValueError, match="l: expected a value > 0"):
        Array.paper(-1.0)
    with pytest.raises(ValueError, match="radius"):
        Array.cube(0.0)
    with pytest.raises(ValueError, match="readings"):
        Array.paper(1.0).fit_W(np.ones(11))


def test_dict_round_trip():
    arr = Array.nine_single_axis(0.5)
    back = Array.from_dict(arr.to_dict())
    np.testing.assert_array_equal(back.positions, arr.positions)
    np.testing.assert_array_equal(back.sensor, arr.sensor)
    assert back.mode == "offdiag"


@pytest.mark.parametrize("layout, name, value, si", [
    ("cube", "radius", "8.66 cm", 0.0866), ("tetrahedron", "radius", "50 mm", 0.05),
    ("octahedron", "radius", "2 ft", 0.6096), ("paper", "l", "1 m", 1.0), ("nine_single_axis", "l", "10 cm", 0.1)])
def test_every_layout_takes_a_length_with_its_unit(layout, name, value, si):
    """As the configuration does (errbudget.units.to_si): a string with a unit, or a pint Quantity, is the same
    array as its SI number; a quantity of another dimension or not > 0 is refused naming the parameter."""
    from errbudget.units import unit_registry

    make = getattr(Array, layout)
    ref = make(si)
    for given in (value, unit_registry().Quantity(value)):
        a = make(given)
        np.testing.assert_allclose(a.positions, ref.positions, rtol=1e-14, atol=0)
        assert a.name == ref.name
    with pytest.raises(ValueError, match=f"^{name}: expected a quantity of dimension length"):
        make("3 s")
    with pytest.raises(ValueError, match=f"^{name}: expected a value > 0"):
        make("-1 cm")
    with pytest.raises(TypeError, match=f"^{name}:"):
        make(True)
