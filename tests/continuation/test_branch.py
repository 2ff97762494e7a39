"""Pseudo-arclength continuation and special points (acceptance items:
kappa = 0 grazing parameter, Liouville on every point, SN / PD multipliers
and brackets, period doubling, fold round and back)."""
import math

import numpy as np
import pytest

from gearti.continuation import continue_orbit, pd_branch, resume, shoot

from .conftest import KAPPA_SEED, NSTEPS, XI, grazing_root


def _liouville(branch, steps):
    """det M = exp(-2 xi n T) at every point, to the RK4 truncation: the
    stability function's error z^5/120 per step and eigenvalue gives a
    relative det error of about n T h^4 / 240 (bound used: 4 times that)."""
    w = np.asarray(branch.lam)
    T = 2 * math.pi / w
    expected = np.exp(-2 * XI * branch.n * T)
    tol = np.maximum(1e-11, branch.n * T * (T / steps) ** 4 / 60)
    assert np.all(np.abs(branch.det / expected - 1) < tol)


def _check_special(branch):
    s = np.asarray(branch.s)
    lam = np.asarray(branch.lam)
    for sp in branch.special:
        i = sp.segment
        # located inside its bracket, which lies inside the detection segment
        assert sp.s_bracket[0] - 1e-12 <= sp.s <= sp.s_bracket[1] + 1e-12
        assert s[i] - 1e-12 <= sp.s_bracket[0] and sp.s_bracket[1] <= s[i + 1] + 1e-12
        assert sp.param_bracket[1] - sp.param_bracket[0] < 1e-8
        assert sp.param_bracket[0] - 1e-9 <= sp.param <= sp.param_bracket[1] + 1e-9
        if sp.kind in ("PD", "GR"):  # transversal in the parameter: inside [lam_i, lam_i+1]
            lo, hi = sorted(lam[i:i + 2])
            assert lo - 1e-12 <= sp.param <= hi + 1e-12
        if sp.kind == "SN":
            assert abs(sp.lam - 1.0) < 1e-6
            # a fold: the parameter turns back on the segment or the next
            assert (lam[i + 1] - lam[i]) * (lam[min(i + 2, len(lam) - 1)] - lam[i + 1]) <= 0 or \
                (lam[i] - lam[max(i - 1, 0)]) * (lam[i + 1] - lam[i]) <= 0
        if sp.kind == "PD":
            assert abs(sp.lam + 1.0) < 1e-6
        if sp.kind == "GR":
            assert abs(sp.test) < 1e-6  # the orbit touches the surface there
            assert sp.label_before != sp.label_after


def test_grazing_kappa0_matches_linear_amplitude(branch_k0):
    """kappa = 0: the first grazing point is where E w^2/sqrt(...) = Fm."""
    gr = [sp for sp in branch_k0.special if sp.kind == "GR"]
    assert gr, "no grazing found"
    first = gr[0]
    assert first.label_before == "1-0-0" and first.label_after == "1-1-0"
    assert abs(first.param - grazing_root()) < 1e-8


def test_branch_k0_structure(branch_k0):
    kinds = [sp.kind for sp in branch_k0.special]
    assert kinds.count("SN") >= 2 and kinds.count("PD") >= 2
    assert "NS" not in kinds  # det M = exp(-2 xi T) < 1: no complex pair on the unit circle
    labels = branch_k0.labels
    assert labels[0] == "1-0-0" and labels[-1] == "1-1-1"
    assert any(l.startswith("U") for l in labels)  # the unstable part is followed
    _check_special(branch_k0)


def test_liouville_every_point(branch_k0, branch_k02):
    for br in (branch_k0, branch_k02):
        _liouville(br, NSTEPS)


def test_pd_branch_has_twice_the_period(tflow, branch_k0):
    pd = [sp for sp in branch_k0.special if sp.kind == "PD"][0]
    b2 = pd_branch(tflow, branch_k0, pd, (0.3, 0.75), ds=0.004, ds_max=0.01, max_points=120)
    assert b2.n == 2 * branch_k0.n and len(b2) > 10
    _liouville(b2, NSTEPS)
    _check_special(b2)
    # away from the PD point the orbits are not of period 1
    far = [i for i in range(len(b2)) if np.linalg.norm(np.asarray(b2.x[i]) - pd.x0) > 1e-2]
    assert far
    for i in far[:: max(1, len(far) // 5)]:
        r = tflow.evolve(b2.x[i], None, b2.P_at(b2.lam[i]), n_periods=1, extrema=False)
        assert np.linalg.norm(r.x - b2.x[i]) > 1e-3
        r2 = tflow.evolve(b2.x[i], None, b2.P_at(b2.lam[i]), n_periods=2, extrema=False)
        assert np.linalg.norm(r2.x - b2.x[i]) < 1e-9
    assert all(l.split("-")[0].lstrip("U") == "2" for l in b2.labels)


def test_fold_round_and_back(tflow, branch_k02):
    """From the stable orbit at w = 0.62, round SN1 onto the unstable branch,
    then reversed round the fold again: back at w = 0.62 the same orbit, the
    fold located twice at the same parameter."""
    pr = {"w": 0.62, "kappa": KAPPA_SEED}
    o = shoot(tflow, [0.3, 0.0], pr, extrema=False)
    # stop on the unstable branch once it is back below w = 0.645
    fwd = continue_orbit(tflow, o, "w", (0.6, 0.7), ds=0.005, ds_max=0.01, max_points=200,
                         detect=("SN",), until=lambda b: b.lam[-1] < 0.645 and not b.stable[-1])
    assert fwd.stop_reason == "until" and fwd.lam[-1] < 0.645
    back = resume(tflow, fwd, (0.62, 0.7), reverse=True, ds=0.005, ds_max=0.01, max_points=200,
                  detect=("SN",))
    assert back.stop_reason == "bounds" and back.lam[-1] < 0.62 and back.stable[-1]
    ret = shoot(tflow, back.x[-1], pr, tol=1e-12, extrema=False)
    assert np.linalg.norm(ret.x0 - o.x0) < 1e-9
    sn_f = [sp for sp in fwd.special if sp.kind == "SN"]
    sn_b = [sp for sp in back.special if sp.kind == "SN"]
    assert len(sn_f) == 1 and len(sn_b) == 1
    assert abs(sn_f[0].param - sn_b[0].param) < 1e-8
    sn_main = [sp for sp in branch_k02.special if sp.kind == "SN"][0]
    assert abs(sn_main.param - sn_f[0].param) < 1e-8


# seed 000, Table 4 (lubricated, D = 0.2, Fm = 0.1, E = 0.2, xi = 0.05)
SEED_TABLE4 = [("GR", 0.63353412, "1-0-0", "1-1-0"), ("SN", 0.65557596, "1-1-0", "U1-1-0"),
               ("GR", 0.56952955, "U1-1-0", "U1-1-1"), ("SN", 0.56940263, "U1-1-1", "1-1-1"),
               ("SN", 0.93419943, "1-1-1", "U1-1-1"), ("SN", 0.86923587, "U1-1-1", "1-1-1")]


def test_seed000_table4(branch_k02):
    """With kappa = 0.18 the branch through seed 000's hysteresis region has
    the special points of seed 000's Table 4 (GR1, SN1, GR2, SN2, SN3, SN4)
    in the same order and with the same transitions, at the published
    frequencies to 5e-7 (the table's GR entries are ~1e-7 off ours; the SN
    entries agree to ~1e-8)."""
    got = [(p.kind, p.param, p.label_before, p.label_after) for p in branch_k02.special]
    assert len(got) >= len(SEED_TABLE4)
    for (k, w, a, b), (k2, w2, a2, b2) in zip(SEED_TABLE4, got):
        assert (k, a, b) == (k2, a2, b2)
        assert abs(w - w2) < 5e-7, (k, w, w2)
    _check_special(branch_k02)


def test_liouville_scipy_flow(sflow, branch_k02):
    """The independent flow gives det M = exp(-2 xi T) to 1e-10 at branch points."""
    for i in (0, len(branch_k02) // 2, len(branch_k02) - 1):
        w = branch_k02.lam[i]
        r = sflow.evolve(branch_k02.x[i], None, branch_k02.P_at(w), 1, extrema=False)
        assert abs(np.linalg.det(r.monodromy) / math.exp(-2 * XI * 2 * math.pi / w) - 1) < 1e-10


@pytest.mark.parametrize("param", ["E", "Fm"])
def test_grazing_in_other_parameters(tflow, param):
    """kappa = 0, w = 0.5: continued in E (upwards) or Fm (downwards) the
    1-0-0 orbit grazes X = +D where the linear amplitude equals Fm:
    E = Fm sqrt((1 - w^2)^2 + (2 xi w)^2) / w^2, or Fm = A(w, E)."""
    from .conftest import E, FM

    w = 0.5
    den = math.sqrt((1 - w**2) ** 2 + (2 * XI * w) ** 2)
    if param == "E":
        start, bounds, direction, exact = {"E": 0.1}, (0.1, 0.3), 1, FM * den / w**2
    else:
        start, bounds, direction, exact = {"Fm": 0.2}, (0.0, 0.2), -1, E * w**2 / den
    o = shoot(tflow, [0.4, 0.0], {"w": w, "kappa": 0.0, **start}, extrema=False)
    br = continue_orbit(tflow, o, param, bounds, ds=0.01, ds_max=0.02, direction=direction,
                        max_points=60, until=lambda b: "GR" in [s.kind for s in b.special])
    gr = [sp for sp in br.special if sp.kind == "GR"]
    assert gr and gr[0].label_before == "1-0-0"
    assert abs(gr[0].param - exact) < 1e-8


def test_grazing_point_same_with_scipy_flow(tflow, sflow, branch_k02):
    """The grazing GR1 located with the scipy reference flow (its own event
    location, variational equations, finite-difference dG/dw) on a short
    branch equals the Taichi-flow location."""
    gr_t = [sp for sp in branch_k02.special if sp.kind == "GR"][0]
    o = shoot(sflow, gr_t.x0, {"w": 0.6329, "kappa": KAPPA_SEED}, tol=1e-11, extrema=False)
    br = continue_orbit(sflow, o, "w", (0.6329, 0.6341), ds=0.0008, ds_max=0.0008, detect=("GR",))
    gr = [sp for sp in br.special if sp.kind == "GR"]
    assert len(gr) == 1 and (gr[0].label_before, gr[0].label_after) == ("1-0-0", "1-1-0")
    assert abs(gr[0].param - gr_t.param) < 1e-9
    assert abs(gr[0].test) < 1e-8
