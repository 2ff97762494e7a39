"""The compile-time measures of the eighth session do not change what they touch.

* ``gearti.kernels._fastpos``: Taichi's source-position messages are memoised; every
  message must be the string Taichi itself builds, and a compile error must still point
  at the line that caused it, whichever call site reached it first.
* ``gearti.kernels.builder._Elements``: the model pieces hand the model lazy element views
  instead of lists; indexing, slices, iteration and concatenation must give the values of
  the vector (checked inside a kernel against numpy).
"""
import ast
import inspect
import textwrap

import numpy as np
import pytest

ti = pytest.importorskip("taichi")

from gearti.kernels import init  # noqa: E402


def _contexts():
    """An ASTTransformerContext for a real gearti ti.func source, and its AST."""
    init()
    from taichi.lang.ast.ast_transformer_utils import ASTTransformerContext
    from gearti.kernels import builder

    fn = builder.pieces.__wrapped__  # the lru_cache-d builder: hundreds of nodes, nested functions
    src, start = inspect.getsourcelines(fn)
    tree = ast.parse(textwrap.dedent("".join(src)))

    class _F:  # what get_pos_info reads of the function: its name
        func = fn

    ctx = ASTTransformerContext(func=_F(), file=inspect.getsourcefile(fn), src=src,
                                start_lineno=start)
    return ctx, tree


def test_memoised_position_messages_equal_taichi_s_own():
    from taichi.lang.ast.ast_transformer_utils import ASTTransformerContext

    ctx, tree = _contexts()
    patched = ASTTransformerContext.get_pos_info
    original = getattr(patched, "__wrapped__", None)
    assert original is not None, "gearti.kernels.init() did not install the position-message memo"
    nodes = [n for n in ast.walk(tree) if isinstance(n, (ast.stmt, ast.expr))]
    assert len(nodes) > 1000
    for _round in range(2):  # the second round is answered from the memo
        for n in nodes:
            assert patched(ctx, n) == original(ctx, n)
    # a key that merged two nodes would hand one of them the other's message in round two


def test_compile_error_still_names_its_line():
    init()

    @ti.func
    def bad(x):
        return x + undefined_name_here  # noqa: F821  (line reported below)

    @ti.kernel
    def k1(a: ti.f64) -> ti.f64:
        return bad(a)

    @ti.kernel
    def k2(a: ti.f64) -> ti.f64:
        y = a * 2.0
        return bad(y)

    line = inspect.getsourcelines(bad)[1] + 2
    for k in (k1, k2):  # the same ti.func reached from two kernels: both errors name its line
        with pytest.raises(Exception) as e:
            k(1.0)
        msg = str(e.value)
        assert f"line {line}" in msg and "undefined_name_here" in msg


def test_element_views_inside_a_kernel():
    init()
    from gearti.kernels.builder import _el

    n = 7
    v_np = np.arange(1.0, n + 1.0) ** 2
    out = ti.field(ti.f64, shape=8)

    def reads(e):
        """Python at trace time, as a model's code is: index, negative index, slice, iterate, concatenate."""
        first_last = e[0] + e[-1]
        sl = e[2:5]
        tail = e[n - 2:]
        both = e + [100.0]
        pre = [10.0] + e
        return (first_last, sl[0] + sl[1] + sl[2], tail[0] * tail[1], sum(x for x in e), len(e) * 1.0,
                both[-1] + both[0], pre[0] + pre[n], e[3])

    @ti.kernel
    def k(a: ti.types.ndarray()):
        v = ti.Vector([a[i] for i in ti.static(range(n))], dt=ti.f64)
        r = reads(_el(v, n))
        for i in ti.static(range(8)):
            out[i] = r[i]

    k(v_np)
    expect = reads(list(v_np))
    np.testing.assert_array_equal(out.to_numpy(), np.array(expect))
    with pytest.raises(IndexError):
        _el(np.zeros(3), 3)[3]


_COLUMN_LOOP = r"""
import json, sys, numpy as np
import gearti.kernels.builder as b
b.TANGENT_UNROLL, b.DEFER_SMOOTH_STATES = json.loads(sys.argv[1])  # columns above it: deferred tangents
case = json.loads(sys.argv[3])
from gearti.integrate import Scheme
from gearti.models import get_model
from gearti.kernels.ensemble import run_ensemble
m = get_model(case["model"])
P = m.pack(dict(m.defaults(), **case["params"]))
x0 = np.array(case["x0"])
nt = case.get("tangent", m.n_state)
r = run_ensemble(m, np.repeat(P[None], len(x0), 0), x0,
                 Scheme(steps_per_period=case["N"], transient=case["transient"], record=case["record"],
                        tangent=nt), monodromies=nt == m.n_state)
np.savez(sys.argv[2], **{k: v for k, v in r.items() if isinstance(v, np.ndarray)})
"""

# (case, (TANGENT_UNROLL, DEFER_SMOOTH_STATES) for the deferred columns, the same for the unrolled ones
# beside the stages, least crossings)
_MS003 = dict(model="multistate003", N=256, transient=0, record=10,
              params=dict(w=0.76, xi=0.05, kappa=0.25, E=0.12, D=1.0, R=0.9, friction=1, sepdamp=0.0, F=0.02),
              x0=[[1.02, 0.0], [1.0, 0.1], [0.9, -0.2]])
_H002 = dict(model="helical002", N=128, transient=2, record=6, params=dict(w=1.5, E=0.4, xi=0.02), tangent=1,
             x0=[[0.3, 0.1] + [0.0] * 8, [0.1, -0.2] + [0.0] * 7 + [0.1]])
_DEFERRED_CASES = {
    # impacts: a reset with its own Jacobian in the saltation (the only models with a reset have 2 states);
    # the crossing path deferred, then the smooth step too (its step maps: affine_state, affine_tangent)
    "multistate003": (_MS003, (0, 16), (2, 16), 20),
    "multistate003-smooth": (_MS003, (0, 0), (2, 16), 20),
    # 4 states, 4 surfaces: the meshes separate and hit back sides every period (seed 001's study point)
    "planetary001": (dict(model="planetary001", N=192, transient=20, record=6,
                          params=dict(Fs=0.4, Es=0.2, Er=0.2, bs=0.2, br=0.2, w=1.3),
                          x0=[[0.2, 0.1, 0.0, 0.0], [0.0, 0.3, 0.1, -0.1]]), (2, 16), (4, 16), 20),
    # 10 states: the stage loop (STAGE_LOOP_STATES); one column, deferred only with TANGENT_UNROLL = 0;
    # then the smooth step's stage loop deferred too (rk4_stages, tangent_along)
    "helical002": (_H002, (0, 16), (2, 16), 10),
    "helical002-smooth": (_H002, (0, 0), (2, 16), 10),
}


@pytest.mark.parametrize("name", sorted(_DEFERRED_CASES))
def test_deferred_tangent_columns_equal_unrolled_columns(tmp_path, name):
    """Deferred tangents (more than TANGENT_UNROLL columns: the crossing path's sub-steps move the
    state, the columns follow each accepted sub-step from its stage states, column by column in a
    runtime loop, the saltation too; from DEFER_SMOOTH_STATES states also the smooth step's) give
    the monodromies of the unrolled columns, which are integrated beside the state at every trial
    and Newton sub-step, through the same crossings. Two fresh processes with different
    TANGENT_UNROLL and DEFER_SMOOTH_STATES: the same algorithm written two ways."""
    import json
    import os
    import subprocess
    import sys

    case, deferred, unrolled, least = _DEFERRED_CASES[name]
    out = {}
    for settings in (deferred, unrolled):
        f = tmp_path / f"u{settings[0]}_{settings[1]}.npz"
        env = dict(os.environ, GEARTI_TI_CACHE="0")
        r = subprocess.run([sys.executable, "-c", _COLUMN_LOOP, json.dumps(settings), str(f), json.dumps(case)],
                           env=env, cwd=tmp_path, capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stderr[-2000:]
        out[settings] = np.load(f)
    a, b = out[deferred], out[unrolled]
    assert a["crossings"].sum() > least and (a["crossings"] == b["crossings"]).all()  # the same crossings
    assert (a["flag"] == 0).all()
    for k in ("monodromy", "monodromy_periods") if "monodromy" in a else ("lle",):
        np.testing.assert_allclose(a[k], b[k], rtol=0, atol=1e-9 * np.abs(b[k]).max())
    # (the impact orbit amplifies rounding: 1e-15 at its first crossings, 3e-13 after 10 periods)
    np.testing.assert_allclose(a["strobe"], b["strobe"], rtol=0, atol=1e-11)


def test_memo_sees_every_line_of_a_multi_line_node():
    """Two sources of the same file, first line and name (an edited module reloaded, or IPython's
    cells, all named alike) that differ only inside a multi-line statement must not share a
    message: the key holds every source line the message prints."""
    init()
    from taichi.lang.ast.ast_transformer_utils import ASTTransformerContext

    def f():
        pass

    class _F:
        func = f

    msgs = []
    for middle in ("1.0", "undefined_thing"):
        src = f"def f(x):\n    y = g(x,\n          {middle},\n          x)\n    return y\n"
        ctx = ASTTransformerContext(func=_F(), file="/same/file.py", src=src.splitlines(True), start_lineno=10)
        node = ast.parse(src).body[0].body[0]
        msg = ctx.get_pos_info(node)
        assert msg == ASTTransformerContext.get_pos_info.__wrapped__(ctx, node)
        msgs.append(msg)
    assert "undefined_thing" in msgs[1] and "undefined_thing" not in msgs[0]
