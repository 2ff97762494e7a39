"""The lane-grouped kernel reproduces the one-member-per-thread kernel."""
import numpy as np
import pytest

from gearti.integrate import Scheme
from gearti.models import get_model

pytest.importorskip("taichi")


def test_group_members_pads_within_a_point():
    from gearti.kernels.lanes import group_members

    pi = np.array([2, 0, 2, 2, 0, 1, 2, 2])
    gpt, gmem, gact = group_members(pi, 4)
    assert gpt.tolist() == [0, 1, 2, 2]
    for g, q in enumerate(gpt):
        assert np.all(pi[gmem[g]] == q)  # padding repeats a member of the same point
    active = gmem[gact.astype(bool)]
    assert sorted(active.tolist()) == list(range(len(pi)))  # each member exactly once


@pytest.mark.slow
def test_lanes_match_run_ensemble_with_crossings():
    from gearti.kernels.ensemble import run_ensemble
    from gearti.kernels.lanes import run_ensemble_lanes

    m = get_model("spur000")
    rng = np.random.default_rng(1)
    # w with and without contact loss (and back-side impacts), 7 members a
    # point so that the groups of 4 lanes are padded
    w = np.array([0.5, 0.8, 1.5, 0.3, 1.1])
    P = m.pack(dict(w=w, kc1=0.1, D=0.2, Fm=0.1, E=0.2, xi=0.05))
    pi = np.repeat(np.arange(len(w)), 7)
    rng.shuffle(pi)
    x0 = rng.uniform(-1, 1, (len(pi), 2))
    s = Scheme(steps_per_period=64, transient=5, record=6)
    a = run_ensemble(m, P, x0, s, point_index=pi)
    b = run_ensemble_lanes(m, P, x0, s, point_index=pi, lanes=4, diagnostics=True)
    assert b["lane_steps_located"] > 0
    assert a["crossings"].sum() > 50
    assert set(a) <= set(b)
    for k in a:
        assert np.shape(a[k]) == np.shape(b[k]), k
    np.testing.assert_array_equal(a["flag"], b["flag"])
    np.testing.assert_array_equal(a["crossings"], b["crossings"])
    np.testing.assert_array_equal(a["side_final"], b["side_final"])
    for k in ("strobe", "xmin", "xmax", "x_final"):
        np.testing.assert_allclose(b[k], a[k], rtol=0, atol=1e-10, err_msg=k)
    # the unchanged scalar crossing path of the ensemble kernel inside the lane layout
    c = run_ensemble_lanes(m, P, x0, s, point_index=pi, lanes=4, exact=True)
    np.testing.assert_array_equal(a["crossings"], c["crossings"])
    np.testing.assert_allclose(c["strobe"], a["strobe"], rtol=0, atol=1e-10)


@pytest.mark.slow
def test_lanes_tangent_and_unlocated():
    from gearti.kernels.ensemble import run_ensemble
    from gearti.kernels.lanes import run_ensemble_lanes

    m = get_model("spur000")
    rng = np.random.default_rng(2)
    P = m.pack(dict(w=np.array([0.5, 0.8, 1.5]), kc1=0.1))
    pi = np.repeat(np.arange(3), 5)
    x0 = rng.uniform(-1, 1, (len(pi), 2))
    for s in (Scheme(steps_per_period=64, transient=5, record=6, tangent=1),
              Scheme(steps_per_period=64, transient=5, record=6, locate=False)):
        a = run_ensemble(m, P, x0, s, point_index=pi)
        b = run_ensemble_lanes(m, P, x0, s, point_index=pi, lanes=4)
        assert sorted(a) == sorted(b)
        np.testing.assert_array_equal(a["crossings"], b["crossings"])
        for k in a:
            np.testing.assert_allclose(np.asarray(b[k], float), np.asarray(a[k], float), rtol=0, atol=1e-10,
                                       err_msg=k)


def test_lanes_lle_with_full_tangent_matrix():
    """tangent = n_state: the lane kernel's LLE follows the product of
    monodromies, equal to the one-vector LLE of the ensemble kernel."""
    from gearti.integrate import Scheme
    from gearti.kernels.ensemble import run_ensemble
    from gearti.kernels.lanes import run_ensemble_lanes
    from gearti.models import get_model

    m = get_model("spur000")
    P = np.stack([m.pack(dict(w=w, kc1=0.18)) for w in (0.6, 1.05)])
    x0 = np.array([[0.3, 0.0]] * 8 + [[0.1, 0.2]] * 8)
    pi = np.repeat(np.arange(2, dtype=np.int32), 8)
    a = run_ensemble(m, P, x0, Scheme(steps_per_period=64, transient=2, record=6, tangent=1), point_index=pi,
                     lanes=0)
    b = run_ensemble_lanes(m, P, x0, Scheme(steps_per_period=64, transient=2, record=6, tangent=2),
                           point_index=pi, lanes=8)
    np.testing.assert_allclose(a["lle"], b["lle"], atol=1e-9)
