"""Period detection, n-p-q labels and attractor deduplication.

Labels follow seeds 000 and 003: a periodic motion of period n (in forcing
periods) is ``n-p-q`` where p counts the points per n periods on the section
X = +D taken while leaving drive-side contact and q those on X = -D taken
while entering back-side contact (the model's ``npq_surfaces``). Members
that are not periodic are never forced into a period: they are classed
chaotic (largest Lyapunov exponent above ``lle_tol``), quasi-periodic (LLE
within ``lle_tol`` of zero and no period up to ``max_period``) or
unresolved (anything else, e.g. still in transient, or no LLE recorded).
"""
from __future__ import annotations

import numpy as np

__all__ = ["MOTION_CODES", "MOTION_NAMES", "detect_period", "classify", "npq_counts", "npq_label",
           "find_attractors"]

MOTION_CODES = {"diverged": -1, "unresolved": 0, "periodic": 1, "quasi-periodic": 2, "chaotic": 3}
MOTION_NAMES = {v: k for k, v in MOTION_CODES.items()}


def detect_period(strobe: np.ndarray, tol: float, max_period: int) -> np.ndarray:
    """Smallest n <= max_period with |x_{k+n} - x_k| <= tol (1 + |x_k|) for
    every recorded k and state; 0 where none.

    strobe: (..., M, n_state). Rows containing NaN get 0.
    """
    s = np.asarray(strobe, dtype=float)
    M = s.shape[-2]
    out = np.zeros(s.shape[:-2], dtype=np.int32)
    undecided = np.all(np.isfinite(s), axis=(-1, -2))
    scale = 1.0 + np.abs(s)
    for n in range(1, min(max_period, M // 2) + 1):
        err = np.abs(s[..., n:, :] - s[..., :-n, :]) / scale[..., :-n, :]
        ok = np.all(err <= tol, axis=(-1, -2)) & undecided
        out[ok] = n
        undecided &= ~ok
        if not undecided.any():
            break
    return out


def classify(period, flag, lle=None, lle_tol=2e-3) -> np.ndarray:
    """Motion class codes (see MOTION_CODES)."""
    period = np.asarray(period)
    code = np.zeros(period.shape, dtype=np.int8)
    if lle is not None:
        lle = np.asarray(lle, dtype=float)
        code[np.isfinite(lle) & (lle > lle_tol)] = MOTION_CODES["chaotic"]
        code[np.isfinite(lle) & (np.abs(lle) <= lle_tol)] = MOTION_CODES["quasi-periodic"]
    code[period > 0] = MOTION_CODES["periodic"]
    code[np.asarray(flag) != 0] = MOTION_CODES["diverged"]
    return code


def npq_counts(crossings: np.ndarray, period: np.ndarray, npq_surfaces) -> tuple[np.ndarray, np.ndarray]:
    """p and q: crossings of the model's n-p-q sections over the last n
    recorded periods (-1 where the member has no period).

    crossings: (..., M, n_surfaces, 2) with direction index 0 = g decreasing.
    """
    c = np.asarray(crossings)
    M = c.shape[-3]
    period = np.asarray(period)
    res = []
    for k, direction in npq_surfaces:
        d = 0 if direction < 0 else 1
        cs = np.cumsum(c[..., ::-1, k, d], axis=-1)  # from the end backwards
        n = np.clip(period, 1, M) - 1
        val = np.take_along_axis(cs, n[..., None].astype(np.intp), axis=-1)[..., 0]
        res.append(np.where(period > 0, val, -1).astype(np.int32))
    while len(res) < 2:
        res.append(np.full(period.shape, -1, dtype=np.int32))
    return res[0], res[1]


def npq_label(n, p, q, stable=True) -> str:
    """'1-1-0', 'U2-1-1' (unstable), or the class name for non-periodic."""
    if n <= 0:
        return "non-periodic"
    return f"{'' if stable else 'U'}{int(n)}-{int(p)}-{int(q)}"


def _canonical(strobe, period):
    """One representative strobe point per member: among the last n samples,
    the one with the smallest first state (phase-independent)."""
    M = strobe.shape[-2]
    n = np.clip(period, 1, M)
    idx = np.arange(M)
    window = idx[None, :] >= (M - n)[:, None]
    x0 = np.where(window, strobe[..., 0], np.inf)
    k = np.argmin(x0, axis=-1)
    return strobe[np.arange(strobe.shape[0]), k]


def find_attractors(strobe, period, motion, p, q, max_attractors=8, tol=1e-4):
    """Distinct attractors at each parameter point, deduplicated across
    initial conditions.

    Inputs have leading dims (npts, nic): strobe (npts, nic, M, ns), the rest
    (npts, nic). Two periodic members share an attractor when they have the
    same n-p-q and their canonical strobe points agree within ``tol``
    (relative). All chaotic members of a point form one chaotic entry, and
    likewise quasi-periodic ones (a single section point cannot separate
    coexisting strange attractors). Diverged and unresolved members get -1.

    Returns (member_attractor (npts, nic) int16, table dict of arrays with a
    trailing ``attractor`` dim of length max_attractors: n, p, q, motion,
    count, state (…, ns)); ``overflow`` (npts,) counts members whose
    attractor did not fit.
    """
    strobe = np.asarray(strobe, dtype=float)
    npts, nic, M, ns = strobe.shape
    K = max_attractors
    mem = np.full((npts, nic), -1, dtype=np.int16)
    tab = dict(n=np.zeros((npts, K), np.int32), p=np.full((npts, K), -1, np.int32),
               q=np.full((npts, K), -1, np.int32), motion=np.full((npts, K), MOTION_CODES["unresolved"], np.int8),
               count=np.zeros((npts, K), np.int32), state=np.full((npts, K, ns), np.nan))
    overflow = np.zeros(npts, np.int32)
    canon = _canonical(strobe.reshape(npts * nic, M, ns), np.asarray(period).reshape(-1)).reshape(npts, nic, ns)
    for i in range(npts):
        na = 0
        for j in range(nic):
            mc = motion[i, j]
            if mc not in (MOTION_CODES["periodic"], MOTION_CODES["chaotic"], MOTION_CODES["quasi-periodic"]):
                continue
            x = canon[i, j]
            hit = -1
            for a in range(na):
                if tab["motion"][i, a] != mc:
                    continue
                if mc != MOTION_CODES["periodic"]:
                    hit = a
                    break
                if (tab["n"][i, a] == period[i, j] and tab["p"][i, a] == p[i, j] and tab["q"][i, a] == q[i, j]
                        and np.all(np.abs(tab["state"][i, a] - x) <= tol * (1 + np.abs(x)))):
                    hit = a
                    break
            if hit < 0:
                if na == K:
                    overflow[i] += 1
                    continue
                hit = na
                na += 1
                tab["motion"][i, hit] = mc
                tab["n"][i, hit] = period[i, j] if mc == MOTION_CODES["periodic"] else 0
                tab["p"][i, hit] = p[i, j] if mc == MOTION_CODES["periodic"] else -1
                tab["q"][i, hit] = q[i, j] if mc == MOTION_CODES["periodic"] else -1
                tab["state"][i, hit] = x
            tab["count"][i, hit] += 1
            mem[i, j] = hit
    return mem, tab, overflow
