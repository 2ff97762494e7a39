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
import sys, numpy as np
import gearti.kernels.builder as b
b.TANGENT_UNROLL = int(sys.argv[1])    # 0: every tangent column in the runtime loop
from gearti.integrate import Scheme
from gearti.models import get_model
from gearti.kernels.ensemble import run_ensemble
m = get_model("multistate003")          # impacts: a reset with its own Jacobian in the saltation
P = m.pack(dict(w=0.76, xi=0.05, kappa=0.25, E=0.12, D=1.0, R=0.9, friction=1, sepdamp=0.0, F=0.02))
x0 = np.array([[1.02, 0.0], [1.0, 0.1], [0.9, -0.2]])
r = run_ensemble(m, np.repeat(P[None], 3, 0), x0, Scheme(steps_per_period=256, transient=100, record=12, tangent=2),
                 monodromies=True)
np.savez(sys.argv[2], **{k: v for k, v in r.items() if isinstance(v, np.ndarray)})
"""


def test_tangent_column_loop_equals_unrolled_columns(tmp_path):
    """The column loop (more than TANGENT_UNROLL tangent columns: the RK4 of the columns and the
    saltation, reset Jacobian included, column by column) gives the unrolled columns' monodromies
    through impacts. Models with a reset have two states, so only this test runs that loop with a
    reset: a fresh process with TANGENT_UNROLL = 0 against one with the default."""
    import os
    import subprocess
    import sys

    out = {}
    for unroll in (0, 2):
        f = tmp_path / f"u{unroll}.npz"
        env = dict(os.environ, GEARTI_TI_CACHE="0")
        r = subprocess.run([sys.executable, "-c", _COLUMN_LOOP, str(unroll), str(f)], env=env, cwd=tmp_path,
                           capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stderr[-2000:]
        out[unroll] = np.load(f)
    a, b = out[0], out[2]
    assert a["crossings"].sum() > 20 and (a["crossings"] == b["crossings"]).all()  # impacts, the same ones
    assert (a["flag"] == 0).all()
    np.testing.assert_allclose(a["monodromy"], b["monodromy"], rtol=0, atol=1e-9 * np.abs(b["monodromy"]).max())
    np.testing.assert_allclose(a["strobe"], b["strobe"], rtol=0, atol=1e-12)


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
