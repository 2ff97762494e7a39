"""The kernel builder's pieces that can be checked on their own: the term
interpolant, its accuracy switch, the backend setting, crossing location on
an orbit whose kinks are known in closed form, and the compare-select forms
of the hull test and health flag against ti.min / ti.max."""
import math
import os
import subprocess
import sys

import numpy as np

from gearti.integrate import Scheme
from gearti.kernels.builder import (INTERP_TOL, LAGRANGE_NODES, interpolation_error, lagrange_weights,
                                    tabulate_terms, use_direct_terms)
from gearti.models import get_model


def test_lagrange_weights_reproduce_quintics():
    """6 nodes: polynomials up to degree 5 are reproduced exactly, degree 6 is not."""
    u = np.linspace(0.0, 2.0, 17)
    W = lagrange_weights(u)
    nodes = np.array(LAGRANGE_NODES, float)
    np.testing.assert_allclose(W.sum(axis=0), 1.0, atol=1e-14)
    for deg in range(6):
        np.testing.assert_allclose((W * nodes[:, None] ** deg).sum(axis=0), u**deg, atol=1e-12)
    assert np.abs((W * nodes[:, None] ** 6).sum(axis=0) - u**6).max() > 1e-3


def test_interpolation_error_scales_as_h6_and_switches_to_direct_terms():
    """spur000's forcing E w^2 cos(w t): the interpolant's error falls as N^-6
    (the order of a 6-point interpolant); 16 friction harmonics (seed 003)
    at N = 64 are above INTERP_TOL, so the kernel evaluates terms directly."""
    m = get_model("spur000")
    P = m.pack(dict(w=0.8, kc1=0.1))[None]
    errs = []
    for N in (32, 64, 128):
        tab, H = tabulate_terms(m, P, N)
        errs.append(interpolation_error(m, P, N, tab, H))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all((orders > 5.7) & (orders < 6.3)), orders
    tab, H = tabulate_terms(m, P, 128)
    assert not use_direct_terms(m, P, 128, tab, H)
    ms = get_model("multistate003")
    Pm = ms.pack(ms.defaults())[None]
    tab, H = tabulate_terms(ms, Pm, 64)
    assert interpolation_error(ms, Pm, 64, tab, H) > INTERP_TOL and use_direct_terms(ms, Pm, 64, tab, H)


def test_unknown_backend_is_refused_by_name():
    env = dict(os.environ, GEARTI_ARCH="metal")
    r = subprocess.run([sys.executable, "-c", "from gearti.kernels import init; init()"], env=env,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode != 0
    assert "GEARTI_ARCH = 'metal'; valid values: cpu, cuda" in r.stderr


def test_fast_crossing_path_equals_the_reference_algorithm():
    """The crossing path with its cost cuts (fast-path trial, table terms,
    first-order end update) against the exact mode (every sub-step
    recomputed, the model's own terms: gearti.integrate's algorithm) on
    orbits crossing the gap in both directions: the same crossings, states
    equal to 1e-11, and both within RK4 accuracy of the tight scipy flow."""
    from gearti.integrate import scipy_flow
    from gearti.kernels.ensemble import run_ensemble
    from gearti.kernels.lanes import run_ensemble_lanes

    m = get_model("spur000")
    ws = [0.8, 1.5]
    P = m.pack(dict(w=np.array(ws), kc1=0.1, D=0.2, Fm=0.1, E=0.2, xi=0.05))
    x0 = np.array([[0.5, 0.0], [-0.4, 0.3]])
    sch = Scheme(steps_per_period=128, transient=0, record=6)
    fast = run_ensemble(m, P, x0, sch, lanes=0)
    exact = run_ensemble_lanes(m, P, x0, sch, lanes=1, exact=True)
    assert fast["crossings"].sum() >= 12
    np.testing.assert_array_equal(fast["crossings"], exact["crossings"])
    np.testing.assert_allclose(fast["strobe"], exact["strobe"], rtol=0, atol=1e-11)
    for i, w in enumerate(ws):
        T = 2 * math.pi / w
        pd = dict(w=w, kc1=0.1, D=0.2, Fm=0.1, E=0.2, xi=0.05)
        _, ref, _, _ = scipy_flow(m, pd, x0[i], (0, 6 * T), t_eval=T * np.arange(1, 7), rtol=1e-13, atol=1e-14)
        assert np.abs(fast["strobe"][i] - ref).max() < 1e-6


def test_full_tangent_loop_liouville_on_a_many_state_model():
    """Six states, full monodromy (tangent columns in a runtime loop, tangent
    from dual numbers): det M = exp(-2 xi n T) (Liouville: the Jacobian's
    trace is -2 xi per inertia in every region, the saltation is the
    identity for the continuous backlash field), on orbits crossing the gap."""
    from gearti.kernels.builder import TANGENT_UNROLL
    from gearti.kernels.ensemble import run_ensemble

    from gearti.models.synthetic import chain_model

    m = chain_model(6)
    assert m.n_state > TANGENT_UNROLL and not m.has_own("jvp")
    P = m.pack(dict(w=np.array([0.8, 1.3]), ks=0.7))
    x0 = np.array([[0.6, 0.0, 0.0, 0.0, 0.0, 0.0], [-0.5, 0.1, 0.0, 0.3, 0.0, 0.0]])
    errs = []
    for N in (128, 256):
        r = run_ensemble(m, P, x0, Scheme(steps_per_period=N, transient=0, record=3, tangent=6))
        assert r["crossings"].sum() > 0
        errs.append([abs(np.linalg.det(r["monodromy"][i]) / math.exp(-2 * 0.05 * 3 * 2 * math.pi / w) - 1)
                     for i, w in enumerate((0.8, 1.3))])
    errs = np.array(errs)
    assert errs[1].max() < 2e-7, errs
    assert np.all(errs[0] / errs[1] > 10), errs   # RK4 of the variational equations: order ~4


def test_stage_loop_equals_unrolled_stages_and_keeps_liouville(monkeypatch):
    """A 12-state chain (at least STAGE_LOOP_STATES: RK4 stages in a runtime loop,
    the model inlined once): the same strobes and tangent as the unrolled stages
    (the constant patched above 12 for a second model object) to rounding, and the
    full monodromy of a period has Liouville's determinant exp(-2 xi (n/2) T) through the gap."""
    from gearti.kernels import builder
    from gearti.kernels.ensemble import run_ensemble
    from gearti.models.synthetic import chain_model

    assert 12 >= builder.STAGE_LOOP_STATES
    P = chain_model(12).pack(dict(w=np.array([0.8, 1.3]), ks=0.7))
    x0 = np.zeros((2, 12))
    x0[0, 0], x0[1, 0], x0[1, 3] = 0.6, -0.5, 0.3
    sch = Scheme(steps_per_period=128, transient=0, record=3, tangent=1)
    looped = run_ensemble(chain_model(12), P, x0, sch)
    monkeypatch.setattr(builder, "STAGE_LOOP_STATES", 100)
    unrolled = run_ensemble(chain_model(12), P, x0, sch)
    assert looped["crossings"].sum() > 0
    np.testing.assert_array_equal(looped["crossings"], unrolled["crossings"])
    np.testing.assert_allclose(looped["strobe"], unrolled["strobe"], rtol=0, atol=1e-13)
    np.testing.assert_allclose(looped["lle"], unrolled["lle"], rtol=0, atol=1e-13)
    monkeypatch.undo()
    r = run_ensemble(chain_model(12), P, x0, Scheme(steps_per_period=256, transient=0, record=3, tangent=12))
    err = [abs(np.linalg.det(r["monodromy"][i]) / math.exp(-2 * 0.05 * 6 * 2 * math.pi / w) - 1)
           for i, w in enumerate((0.8, 1.3))]
    assert max(err) < 1e-6, err


def test_impact_crossings_keep_order_four():
    """Seed 003 impacts (restitution R = 0.9 at contact onset: the crossing
    resets the state): Poincare error against the tight scipy flow falls at
    order 4 from N = 64 to 512 (direct terms at 64 and 128, the table's
    interpolant above: 16 friction harmonics), same crossings throughout."""
    from gearti.integrate import scipy_flow
    from gearti.kernels.ensemble import run_ensemble

    m = get_model("multistate003")
    pd = dict(m.defaults(), w=0.76, xi=0.05, kappa=0.25, E=0.12, D=1.0, R=0.9, friction=1, sepdamp=0.0, F=0.07)
    T, x0, per = 2 * math.pi / pd["w"], [1.3, 0.0], 4
    _, ref, _, cr = scipy_flow(m, pd, x0, (0, per * T), t_eval=T * np.arange(1, per + 1), rtol=1e-13, atol=1e-14)
    assert sum(1 for _, k, d in cr if k == 0 and d < 0) >= 3   # contact onsets: impacts
    Ns, errs = (64, 128, 256, 512), []
    for N in Ns:
        k = run_ensemble(m, m.pack(pd)[None], np.array([x0]), Scheme(steps_per_period=N, transient=0, record=per))
        assert k["crossings"].sum() == len(cr)
        errs.append(np.abs(k["strobe"][0] - ref).max())
    order = -np.polyfit(np.log(Ns), np.log(errs), 1)[0]
    assert 3.7 < order < 4.3, (order, errs)


def test_compare_select_forms_equal_min_max_on_special_values():
    """The hull test, the health flag and the recorded range use compare-select
    in place of ti.min / ti.max (faster: no NaN ordering). Under the kernels'
    own Taichi settings they must decide the same for every input, NaN, +-inf
    and signed zeros included: both forms on all triples of special and
    ordinary values, compiled by the same Taichi."""
    from gearti.kernels import init

    ti = init()
    vals = np.array([np.nan, np.inf, -np.inf, 0.0, -0.0, 1e-300, -1e-300, 1.5, -2.5, 1e300])
    d1, b1, b2 = (np.ascontiguousarray(a.ravel()) for a in np.meshgrid(vals, vals, vals, indexing="ij"))
    out = np.zeros((d1.size, 6))

    @ti.kernel
    def both(d1: ti.types.ndarray(), b1: ti.types.ndarray(), b2: ti.types.ndarray(), out: ti.types.ndarray()):
        for i in range(d1.shape[0]):
            a, b, c = d1[i], b1[i], b2[i]
            out[i, 0] = ti.select(ti.min(a, ti.min(b, c)) < 0.0, 1.0, 0.0)
            out[i, 1] = ti.select((a < 0.0) | (b < 0.0) | (c < 0.0), 1.0, 0.0)
            out[i, 2] = ti.max(a, 0.0)                       # d0 of the hull test
            out[i, 3] = ti.select(a > 0.0, a, 0.0)
            # health: the running max of |x| over a state (a, b, c), from 0, against the divergence bound
            m0 = 0.0
            m1 = 0.0
            for v in ti.static((a, b, c)):
                m0 = ti.max(m0, ti.abs(v))
                av = ti.abs(v)
                m1 = ti.select(av > m1, av, m1)
            out[i, 4] = ti.select(m0 > 1e299, 1.0, 0.0)
            out[i, 5] = ti.select(m1 > 1e299, 1.0, 0.0)

    both(d1, b1, b2, out)
    np.testing.assert_array_equal(out[:, 0], out[:, 1])
    # d0 = max(g, 0): equal wherever g is not NaN (a NaN state is flagged non-finite by the
    # health check of the same step, whatever the hull test decided)
    np.testing.assert_array_equal(out[~np.isnan(d1), 2], out[~np.isnan(d1), 3])
    np.testing.assert_array_equal(out[:, 4], out[:, 5])
