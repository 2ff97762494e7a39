"""Ensemble kernel against analytic solutions, the numpy reference path and
the scipy reference flow; measured convergence order."""
import math

import numpy as np
import pytest

from gearti.integrate import Scheme, reference_run, scipy_flow
from gearti.kernels.ensemble import run_ensemble
from gearti.models import get_model

M = get_model("spur000")
BASE = dict(D=0.2, Fm=0.1, E=0.2, xi=0.05, kc1=0.0)


def linear_response(w, xi, E, Fm, D, t):
    """Steady state in permanent drive-side contact, kappa = 0:
    X = Fm + D + Re[E w^2 e^{i w t} / (1 - w^2 + 2 i xi w)]."""
    z = E * w**2 / (1 - w**2 + 2j * xi * w)
    X = Fm + D + (z * np.exp(1j * w * t)).real
    V = (1j * w * z * np.exp(1j * w * t)).real
    return X, V


@pytest.mark.parametrize("w", [0.3, 0.5, 2.5])
def test_linear_steady_amplitude(w):
    """kappa = 0, no contact loss: amplitude E w^2/sqrt((1-w^2)^2+(2 xi w)^2) about Fm + D to 1e-8."""
    A = M.linear_amplitude(w, 0.05, 0.2)
    assert A < 0.1 + 1e-12 or w == 2.5  # no contact loss for the first two
    p = dict(BASE, w=w)
    if w == 2.5:
        p["E"] = 0.08  # A = 0.0926 < Fm: still in contact
        A = M.linear_amplitude(w, 0.05, 0.08)
    assert A < p["Fm"]
    sch = Scheme(steps_per_period=2048, transient=400, record=4)
    # start on the steady orbit's neighbourhood; 400 periods of decay exp(-xi*400*T) kill the transient
    X0, V0 = linear_response(w, 0.05, p["E"], 0.1, 0.2, 0.0)
    r = run_ensemble(M, M.pack(p)[None], np.array([[X0 + 0.01, V0]]), sch)
    assert r["flag"][0] == 0
    Xs, Vs = r["strobe"][0, -1]
    amp = math.hypot(Xs - 0.3, Vs / w)
    assert abs(amp - A) < 1e-8
    Xa, Va = linear_response(w, 0.05, p["E"], 0.1, 0.2, 0.0)
    assert abs(Xs - Xa) < 1e-8 and abs(Vs - Va) < 1e-8
    assert r["crossings"].sum() == 0


# short horizon: two of the cases are chaotic, and round-off differences
# between the implementations grow like exp(LLE t)
SCH = Scheme(steps_per_period=64, transient=2, record=8, tangent=1)
CASES = [dict(BASE, w=0.5, kc1=0.1), dict(BASE, w=0.8, kc1=0.1), dict(BASE, w=1.5, kc1=0.2),
         dict(BASE, w=1.05, kc1=0.1), dict(BASE, w=0.9, kc1=0.1, D=0.5, E=0.5)]
X0S = [[0.5, 0.0], [0.0, 0.0], [-0.4, 0.3], [1.0, -1.0], [0.2, 0.0]]


def test_numpy_reference_equals_taichi():
    """Same members, same algorithm, two implementations: strobe, crossings,
    min/max and LLE agree (tabulated vs directly evaluated terms)."""
    P = np.stack([M.pack(c) for c in CASES])
    k = run_ensemble(M, P, np.array(X0S), SCH)
    total_cross = 0
    for i, (c, x0) in enumerate(zip(CASES, X0S)):
        r = reference_run(M, c, x0, SCH)
        np.testing.assert_allclose(k["strobe"][i], r["strobe"], rtol=0, atol=1e-10)
        np.testing.assert_array_equal(k["crossings"][i], r["crossings"])
        assert abs(k["xmin"][i] - r["xmin"]) < 1e-10 and abs(k["xmax"][i] - r["xmax"]) < 1e-10
        assert abs(k["lle"][i] - r["lle"]) < 1e-9
        total_cross += r["crossings"].sum()
    assert total_cross > 20  # the cases do cross the gap


def _flow_error(N, locate, p, x0, periods=6):
    T = 2 * math.pi / p["w"]
    sch = Scheme(steps_per_period=N, transient=0, record=periods, locate=locate)
    k = run_ensemble(M, M.pack(p)[None], np.array([x0]), sch)
    _, ref, _, cr = scipy_flow(M, p, x0, (0, periods * T), t_eval=T * np.arange(1, periods + 1),
                               rtol=1e-13, atol=1e-14)
    return np.abs(k["strobe"][0] - ref).max(), len(cr)


def test_convergence_order_with_and_without_location():
    """Global error against a tight scipy reference on an orbit crossing the
    gap: order ~4 with event location, ~2 to 3 without (kinks inside steps;
    the value scatters with where the kinks fall on the grid)."""
    p = dict(BASE, w=0.8, kc1=0.1)
    x0 = [0.5, 0.0]
    Ns = [50, 100, 200, 400, 800]
    e_on = [_flow_error(N, True, p, x0)[0] for N in Ns]
    e_off = [_flow_error(N, False, p, x0)[0] for N in Ns]
    assert _flow_error(64, True, p, x0)[1] >= 6  # several crossings
    o_on = np.polyfit(np.log(Ns), np.log(e_on), 1)[0]
    o_off = np.polyfit(np.log(Ns), np.log(e_off), 1)[0]
    assert -4.3 < o_on < -3.7, (o_on, e_on)
    assert -3.0 < o_off < -1.6, (o_off, e_off)
    assert e_on[-1] < 1e-3 * e_off[-1]


def test_excursion_inside_one_step_is_found():
    """A grazing excursion much shorter than a step (8 steps per period):
    kappa = 0 and amplitude A = 1.002 Fm, so X dips 2e-4 below D once per
    period for about 0.25 time units while a step is 1.57. Both step ends
    are in contact; only the interior-extremum check of the Hermite cubic
    can see the excursion. Expected: one crossing each way per period, as
    the analytic orbit and the adaptive reference say."""
    w = 0.5
    E = 0.1 * 1.002 * math.sqrt((1 - w**2) ** 2 + (2 * 0.05 * w) ** 2) / w**2
    p = dict(BASE, w=w, E=E)
    assert abs(M.linear_amplitude(w, 0.05, E) - 0.1002) < 1e-12
    T = 2 * math.pi / w
    X0, V0 = linear_response(w, 0.05, E, 0.1, 0.2, 0.0)
    sch = Scheme(steps_per_period=8, transient=50, record=10)
    k = run_ensemble(M, M.pack(p)[None], np.array([[X0, V0]]), sch)
    np.testing.assert_array_equal(k["crossings"][0, :, 0, :], np.ones((10, 2)))
    np.testing.assert_array_equal(k["crossings"][0, :, 1, :], np.zeros((10, 2)))
    _, _, _, cr = scipy_flow(M, p, [X0, V0], (50 * T, 60 * T), rtol=1e-12, atol=1e-13)
    assert len(cr) == 20 and {c[1] for c in cr} == {0}


def test_liouville_monodromy_det():
    """det of the monodromy over one period = exp(-2 xi T) (trace of the
    Jacobian is -2 xi in every region; saltation is the identity)."""
    sch = Scheme(steps_per_period=256, transient=20, record=1, tangent=2)
    P = np.stack([M.pack(c) for c in CASES])
    k = run_ensemble(M, P, np.array(X0S), sch)
    for i, c in enumerate(CASES):
        T = 2 * math.pi / c["w"]
        assert abs(np.linalg.det(k["monodromy"][i]) - math.exp(-2 * c["xi"] * T)) < 1e-7


def test_divergence_flag():
    """Negative damping makes the state grow without bound: flagged, no samples."""
    p = dict(BASE, w=0.5, xi=0.0, kc1=0.9, D=0.0, E=0.0, Fm=0.0)
    # parametric resonance of K = 1 + 0.9 cos(w t) at w = 2 (principal tongue)
    p["w"] = 2.0
    sch = Scheme(steps_per_period=64, transient=2000, record=2, diverge_at=1e3)
    k = run_ensemble(M, M.pack(p)[None], np.array([[0.1, 0.0]]), sch)
    assert k["flag"][0] == 1
    assert np.isnan(k["strobe"][0]).all()


def test_lle_same_with_one_tangent_or_full_matrix():
    """The LLE from one renormalised tangent vector equals the LLE from the
    product of per-period monodromies (tangent = n_state), kernel and
    numpy reference alike, periodic and chaotic members."""
    P = np.stack([M.pack(c) for c in CASES])
    a = run_ensemble(M, P, np.array(X0S), Scheme(steps_per_period=64, transient=2, record=8, tangent=1))
    b = run_ensemble(M, P, np.array(X0S), Scheme(steps_per_period=64, transient=2, record=8, tangent=2))
    np.testing.assert_allclose(a["lle"], b["lle"], atol=1e-9)
    r = reference_run(M, CASES[3], X0S[3], Scheme(steps_per_period=64, transient=2, record=8, tangent=2))
    assert abs(r["lle"] - b["lle"][3]) < 1e-9


def test_init_refuses_taichi_options_once_started():
    """gearti.kernels.init takes further ti.init options only for the first
    start; after it (any kernel run starts Taichi) they are refused by name,
    not silently ignored."""
    import gearti.kernels as K

    K.init()
    with pytest.raises(RuntimeError, match="print_kernel_asm"):
        K.init(print_kernel_asm=True)
    assert K.init() is not None  # plain calls stay idempotent
