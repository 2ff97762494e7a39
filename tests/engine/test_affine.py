"""The piecewise-affine step map (gearti.kernels.builder, "Piecewise-affine
models"): the step maps against the analytic RK4 polynomial, the kernels
with the maps against the kernels with RK4 stages, and the refusals."""
import math

import numpy as np
import pytest

from gearti.integrate import Scheme
from gearti.kernels.builder import AFFINE_MAX_BYTES, affine_tables, tabulate_terms, use_affine
from gearti.kernels.ensemble import run_ensemble
from gearti.kernels.lanes import run_ensemble_lanes
from gearti.models import get_model


def test_step_map_is_the_rk4_polynomial_of_a_constant_linear_system():
    """Constant stiffness and force (all harmonics and E zero): on each side RK4 is
    x -> T(hA) x + h phi(hA) b with T(z) = 1 + z + z^2/2 + z^3/6 + z^4/24 (the
    degree-4 Taylor polynomial of exp) and phi(z) = (T(z) - 1) / z, for the
    contact matrix A = [[0, 1], [-1, -2 xi]] and the free-flight one
    [[0, 1], [0, -2 xi]]; written out with numpy, not with the kernel's RK4."""
    m = get_model("spur000")
    xi, D, Fm = 0.07, 0.2, 0.3
    P = m.pack(dict(w=0.9, kc1=0.0, E=0.0, xi=xi, D=D, Fm=Fm))[None]
    N = 32
    tab, H = tabulate_terms(m, P, N)
    aff = affine_tables(m, P, tab, H, N)
    h = H[0]

    def rk4_map(A, b):
        z = h * A
        T = np.eye(2) + z + z @ z / 2 + z @ z @ z / 6 + z @ z @ z @ z / 24
        # h phi(hA) b = h (1 + z/2 + z^2/6 + z^3/24) b: the constant-force part of RK4
        v = h * (np.eye(2) + z / 2 + z @ z / 6 + z @ z @ z / 24) @ b
        return T, v

    cases = {3: (np.array([[0, 1], [-1, -2 * xi]]), np.array([0, Fm + D])),     # X > D: f = X - D
             2: (np.array([[0, 1], [0, -2 * xi]]), np.array([0, Fm])),          # |X| < D: f = 0
             0: (np.array([[0, 1], [-1, -2 * xi]]), np.array([0, Fm - D]))}     # X < -D: f = X + D
    for cb, (A, b) in cases.items():
        T, v = rk4_map(A, b)
        for j in (0, 7, N - 1):  # the same map at every step (constant coefficients)
            np.testing.assert_allclose(aff[0, j, cb, :4].reshape(2, 2), T, rtol=0, atol=1e-15)
            np.testing.assert_allclose(aff[0, j, cb, 4:], v, rtol=0, atol=1e-15)


@pytest.mark.parametrize("name,ntan", [("spur000", 0), ("spur000", 2), ("multistate003", 2)])
def test_kernels_with_step_maps_equal_rk4_stages(name, ntan):
    """Orbits that cross the gap (and, for seed 003, impact): strobes, crossing counts,
    tangents and LLE with the step maps equal those of the four RK4 stages to
    rounding, in the one-member-per-thread kernel and the lane kernel."""
    m = get_model(name)
    P = m.pack(dict(w=np.linspace(0.4, 2.0, 6)))
    rng = np.random.default_rng(1)
    x0 = rng.uniform(-0.5, 0.5, (24, 2))
    pi = np.repeat(np.arange(6), 4)
    sch = Scheme(steps_per_period=128, transient=0, record=5, tangent=ntan)
    ref = run_ensemble(m, P, x0, sch, point_index=pi, lanes=0, affine=False)
    assert ref["crossings"].sum() > 50 and not ref["flag"].any()
    for out in (run_ensemble(m, P, x0, sch, point_index=pi, lanes=0, affine=True),
                run_ensemble_lanes(m, P, x0, sch, point_index=pi, lanes=8, affine=True)):
        np.testing.assert_allclose(out["strobe"], ref["strobe"], rtol=0, atol=1e-11)
        np.testing.assert_array_equal(out["crossings"], ref["crossings"])
        if ntan:
            np.testing.assert_allclose(out["lle"], ref["lle"], rtol=0, atol=1e-11)
        if ntan == 2:
            np.testing.assert_allclose(out["monodromy"], ref["monodromy"], rtol=1e-9,
                                       atol=1e-9 * np.abs(ref["monodromy"]).max())


def test_order_four_is_kept_with_step_maps():
    """Poincare points of an orbit that crosses the gap converge at order 4 with the
    step maps (errors against N = 1024, for N = 64, 128, 256)."""
    m = get_model("spur000")
    P = m.pack(dict(w=0.8, kc1=0.1))[None]
    x0 = np.array([[0.05, 0.0]])
    pts = {}
    for N in (64, 128, 256, 1024):
        out = run_ensemble(m, P, x0, Scheme(steps_per_period=N, transient=0, record=6), affine=True)
        assert out["crossings"].sum() >= 6
        pts[N] = out["strobe"][0]
    e = [np.abs(pts[N] - pts[1024]).max() for N in (64, 128, 256)]
    orders = [math.log2(e[i] / e[i + 1]) for i in range(2)]
    assert all(3.6 < o < 4.6 for o in orders), (e, orders)


def test_refusals_name_the_reason():
    spur, planet = get_model("spur000"), get_model("planetary001")
    assert use_affine(spur, 10, 128) and not use_affine(spur, 10, 128, affine=False)
    assert not use_affine(spur, 10, 128, exact=True)
    with pytest.raises(ValueError, match="does not declare affine_state"):
        use_affine(planet, 10, 128, affine=True)
    with pytest.raises(ValueError, match="exact"):
        use_affine(spur, 10, 128, exact=True, affine=True)
    too_many = AFFINE_MAX_BYTES // (128 * 24 * 8) + 1
    assert not use_affine(spur, too_many, 128)
    with pytest.raises(ValueError, match="MiB"):
        use_affine(spur, too_many, 128, affine=True)
    with pytest.raises(ValueError, match="does not declare affine_state"):
        run_ensemble(planet, planet.pack(planet.defaults())[None], np.zeros((1, planet.n_state)),
                     Scheme(steps_per_period=32, transient=0, record=1), affine=True)
