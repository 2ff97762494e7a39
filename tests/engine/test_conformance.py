"""One conformance test over every registered model (the model contract of
gearti.models.base): declarations, defaults in range, periodic terms,
surface rates and tangent maps against finite differences, Taichi == numpy."""
import math

import numpy as np
import pytest

from gearti.integrate import Scheme, reference_run
from gearti.kernels.ensemble import run_ensemble, tabulate_terms
from gearti.models import get_model, list_models
from gearti.ops import np_ops

MODELS = list_models()


def _sample_state(m, rng):
    return rng.uniform(-1.0, 1.0, m.n_state)


@pytest.mark.parametrize("name", MODELS)
def test_declarations(name):
    m = get_model(name)
    assert m.name == name and m.title and m.source
    assert len(m.state_names) == len(m.state_units) == m.n_state > 0
    assert len({p.name for p in m.params}) == m.n_params
    for p in m.params:
        p.check(p.default)  # defaults inside their own ranges
        assert p.unit
    for a, target in m.aliases.items():
        assert target in m.ix
    for k, d in m.npq_surfaces:
        assert 0 <= k < m.n_surfaces and d in (-1, 1)
    T = m.period(m.defaults())
    assert T > 0 and math.isfinite(T)


@pytest.mark.parametrize("name", MODELS)
def test_terms_periodic_and_tabulated(name):
    m = get_model(name)
    pd = m.defaults()
    P = m.pack(pd)[None]
    T = m.period(pd)
    plist = [P[:, i] for i in range(m.n_params)]
    t = np.linspace(0, T, 7)
    a = np.array(m.terms(np_ops, t, plist), dtype=float)
    b = np.array(m.terms(np_ops, t + T, plist), dtype=float)
    np.testing.assert_allclose(a, b, atol=1e-9)
    tab, H = tabulate_terms(m, P, 16)
    direct = np.array(m.terms(np_ops, np.arange(33) * 0.5 * H[0], plist), dtype=float)
    np.testing.assert_allclose(tab[0].T, np.broadcast_to(direct, tab[0].T.shape), atol=1e-14)


@pytest.mark.parametrize("name", MODELS)
def test_jvp_and_surface_rate_match_finite_differences(name):
    m = get_model(name)
    rng = np.random.default_rng(1)
    P = m.pack(m.defaults())
    plist = list(P)
    c = m.terms(np_ops, 0.37, plist)
    for trial in range(5):
        x = _sample_state(m, rng)
        side = m.initial_side(x, plist).reshape(-1)
        dx = rng.normal(size=m.n_state)
        eps = 1e-7
        f = lambda y: np.array(m.rhs(np_ops, y, c, side, plist), dtype=float)
        fd = (f(x + eps * dx) - f(x - eps * dx)) / (2 * eps)
        jv = np.array(m.jvp(np_ops, x, dx, c, side, plist), dtype=float)
        np.testing.assert_allclose(jv, fd, rtol=1e-6, atol=1e-6)
        for k in range(m.n_surfaces):
            fx = f(x)
            g = lambda y: float(m.surface(np_ops, k, y, plist))
            rate_fd = (g(x + eps * fx) - g(x - eps * fx)) / (2 * eps)
            assert abs(float(m.surface_rate(np_ops, k, x, fx, plist)) - rate_fd) < 1e-6
            grad = np.array(m.surface_grad(k, x, plist), dtype=float)
            gfd = np.array([(g(x + eps * e) - g(x - eps * e)) / (2 * eps) for e in np.eye(m.n_state)])
            np.testing.assert_allclose(grad, gfd, atol=1e-6)


@pytest.mark.parametrize("name", MODELS)
def test_field_continuous_across_non_impact_surfaces(name):
    """Where on_cross keeps the state (no impact), the field is continuous
    across the surface: a switch costs no accuracy beyond the kink."""
    m = get_model(name)
    rng = np.random.default_rng(2)
    plist = list(m.pack(m.defaults()))
    c = m.terms(np_ops, 0.1, plist)
    surfaces = range(m.n_surfaces) if m.continuous_surfaces is None else m.continuous_surfaces
    for k in surfaces:
        x = _sample_state(m, rng)
        # project x onto surface k along its gradient (surfaces are affine here)
        for _ in range(20):
            gr = np.array(m.surface_grad(k, x, plist), dtype=float)
            x = x - float(m.surface(np_ops, k, x, plist)) * gr / gr.dot(gr)
        side = m.initial_side(x, plist).reshape(-1)
        xr, s_new = m.on_cross(np_ops, k, -side[k], tuple(x), plist)
        if not np.allclose(xr, x):
            continue  # an impact: the reset, not continuity, is the contract
        s2 = side.copy()
        s2[k] = -side[k]
        f1 = np.array(m.rhs(np_ops, x, c, side, plist), dtype=float)
        f2 = np.array(m.rhs(np_ops, x, c, s2, plist), dtype=float)
        np.testing.assert_allclose(f1, f2, atol=1e-12)


def affine_defect(m, seed=0, trials=3):
    """Largest relative defect of f(a x + (1 - a) y) = a f(x) + (1 - a) f(y) over random
    states x, y, weights a (also outside [0, 1]), three times and the side combinations:
    rounding for a right-hand side affine in the state, O(1) for a nonlinear one."""
    import itertools

    rng = np.random.default_rng(seed)
    plist = list(m.pack(m.defaults()))
    worst = 0.0
    # every side combination up to 4 surfaces, 16 random ones beyond (planetary001p has 2^16)
    combos = (list(itertools.product((-1.0, 1.0), repeat=m.n_surfaces)) if m.n_surfaces <= 4
              else [tuple(rng.choice([-1.0, 1.0], m.n_surfaces)) for _ in range(16)])
    for t in (0.1, 0.37, 1.3):
        c = m.terms(np_ops, t, plist)
        for sd in combos:
            f = lambda y: np.array(m.rhs(np_ops, list(y), c, np.array(sd), plist), dtype=float)
            for _ in range(trials):
                x, y, a = _sample_state(m, rng), _sample_state(m, rng), rng.uniform(-2.0, 2.0)
                d = f(a * x + (1 - a) * y) - (a * f(x) + (1 - a) * f(y))
                worst = max(worst, float(np.abs(d).max() / (1.0 + np.abs(f(x)).max() + np.abs(f(y)).max())))
    return worst


@pytest.mark.parametrize("name", MODELS)
def test_affine_state_claim(name):
    """A model declaring ``affine_state`` (its smooth steps then come from step maps,
    gearti.kernels.builder) is affine in the state on every side combination; the
    same check finds the nonlinearity of a model that does not declare it where it has
    one (planetary001's tooth-separation law: defect ~0.07)."""
    m = get_model(name)
    d = affine_defect(m)
    if m.affine_state:
        assert d < 1e-13, f"{name} declares affine_state but f is not affine in x (defect {d:.1e})"
    elif name.startswith("planetary001") or name == "bearing004":
        assert d > 1e-3


@pytest.mark.parametrize("name", MODELS)
def test_taichi_path_equals_numpy_path(name):
    """The kernel's path equals the numpy reference's to rounding.

    At 64 steps a period, not 32: at 32, planetary001p's first member has two
    surfaces crossing 6e-4 of a step apart in period 5, and the two paths,
    equal to 1e-15 until then, handle that pair differently at rounding level
    and part by 2.4e-4, which is the size of the method's own error there
    (either path against a DOP853 reference at rtol 1e-12: 2.6e-4). Both
    outcomes are as accurate; which one comes out turns on rounding (the
    engine at 1a2476c passed at 32 steps in its CI run and fails there on
    another machine: AMD EPYC without AVX-512, numpy 2.4.6; Taichi compiles
    for the host CPU). At 64 steps the paths agree to 1e-12 and the method's
    error is 1.8e-5."""
    m = get_model(name)
    rng = np.random.default_rng(3)
    sch = Scheme(steps_per_period=64, transient=2, record=4, tangent=1)
    x0 = np.array([_sample_state(m, rng) for _ in range(3)])
    P = np.repeat(m.pack(m.defaults())[None], 3, axis=0)
    k = run_ensemble(m, P, x0, sch)
    for i in range(3):
        r = reference_run(m, m.defaults(), x0[i], sch)
        np.testing.assert_allclose(k["strobe"][i], r["strobe"], atol=1e-10)
        np.testing.assert_array_equal(k["crossings"][i], r["crossings"])
        assert abs(k["lle"][i] - r["lle"]) < 1e-9


@pytest.mark.parametrize("name", MODELS)
def test_derived_tangent_equals_hand_written(name):
    """Contract item 8: the tangent derived from rhs by dual numbers and the
    model's own jvp (where it writes one) agree to rounding on random states
    and sides; where it does not, the derived one is what m.jvp returns."""
    from gearti.ops import derived_jvp

    m = get_model(name)
    rng = np.random.default_rng(11)
    plist = list(m.pack(m.defaults()))
    for trial in range(8):
        c = m.terms(np_ops, rng.uniform(0, m.period(m.defaults())), plist)
        x = _sample_state(m, rng)
        side = rng.choice([-1.0, 1.0], m.n_surfaces) if m.n_surfaces else np.zeros(0)
        dx = rng.normal(size=m.n_state)
        own = np.array(m.jvp(np_ops, x, dx, c, side, plist), dtype=float)
        derived = np.array(derived_jvp(m.rhs, np_ops, x, dx, c, side, plist), dtype=float)
        assert np.all(np.isfinite(derived))
        np.testing.assert_allclose(derived, own, rtol=1e-12, atol=1e-12 * (1 + np.abs(own).max()))


@pytest.mark.parametrize("name", MODELS)
def test_reset_jacobian_matches_on_cross(name):
    """Contract item 9: the reset Jacobian (the model's or the derived one)
    against central differences of on_cross, both directions, every surface."""
    from gearti.ops import derived_reset_jac

    m = get_model(name)
    rng = np.random.default_rng(12)
    plist = list(m.pack(m.defaults()))
    for k in range(m.n_surfaces):
        for direction in (-1.0, 1.0):
            x = _sample_state(m, rng)
            R = np.array(m.reset_jac(k, direction, x, plist), dtype=float)
            D = np.array(derived_reset_jac(m.on_cross, np_ops, k, direction, list(x), plist), dtype=float)
            eps = 1e-6
            fd = np.stack([(np.array(m.on_cross(np_ops, k, direction, tuple(x + eps * e), plist)[0], dtype=float)
                            - np.array(m.on_cross(np_ops, k, direction, tuple(x - eps * e), plist)[0], dtype=float))
                           / (2 * eps) for e in np.eye(m.n_state)], axis=1)
            np.testing.assert_allclose(R, fd, atol=1e-8)
            np.testing.assert_allclose(D, R, atol=1e-14)


def test_kernel_with_derived_tangents_equals_hand_written():
    """The Taichi kernel traced with the dual-number tangent gives the
    monodromy of the hand-written spur000 jvp to rounding (orbits crossing
    the gap, so the saltation path runs too)."""
    from gearti.models.base import GearModel
    from gearti.models.spur000 import Spur000

    class Derived(Spur000):
        jvp = GearModel.jvp

    m, d = get_model("spur000"), Derived()
    assert not d.has_own("jvp") and m.has_own("jvp")
    P = m.pack(dict(w=np.array([0.8, 1.5]), kc1=0.1))
    x0 = np.array([[0.5, 0.0], [-0.4, 0.3]])
    sch = Scheme(steps_per_period=64, transient=3, record=2, tangent=2)
    # affine=False: the RK4 stages call the tangent map (the affine step map would carry the
    # tangents by its own matrix and the two jvps would not be compared)
    a, b = run_ensemble(m, P, x0, sch, affine=False), run_ensemble(d, P, x0, sch, affine=False)
    assert a["crossings"].sum() > 4
    np.testing.assert_allclose(b["monodromy"], a["monodromy"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(b["strobe"], a["strobe"], rtol=0, atol=1e-14)
