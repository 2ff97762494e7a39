"""Light and full kernels (gearti.kernels.builder.compile_light): the rule,
its override, the sweep's whole-sweep decision, and equal results."""
import numpy as np
import pytest

import gearti.kernels.builder as B
from gearti.integrate import Scheme
from gearti.kernels.ensemble import run_ensemble
from gearti.models import get_model
from gearti.spec import parse_spec
from gearti.sweep import run_sweep


def test_rule_and_overrides(monkeypatch):
    spur, p16 = get_model("spur000"), get_model("planetary001p")
    monkeypatch.delenv("GEARTI_COMPILE", raising=False)
    assert B.compile_light(spur, B.LIGHT_RUN_STEPS - 1)
    assert not B.compile_light(spur, B.LIGHT_RUN_STEPS)
    assert B.compile_light(p16, 10 * B.LIGHT_RUN_STEPS)  # n_state * n_surfaces = 256 > 64: always
    assert not B.compile_light(spur, 1, light=False) and B.compile_light(spur, 10**12, light=True)
    monkeypatch.setenv("GEARTI_COMPILE", "full")
    assert not B.compile_light(spur, 1)
    monkeypatch.setenv("GEARTI_COMPILE", "light")
    assert B.compile_light(spur, 10**12)
    assert not B.compile_light(spur, 1, light=False)  # the argument wins over the environment
    monkeypatch.setenv("GEARTI_COMPILE", "fast")
    with pytest.raises(ValueError, match="GEARTI_COMPILE = 'fast' must be one of auto, light, full"):
        B.compile_light(spur, 1)


def test_light_and_full_kernels_agree_and_are_separate():
    """The same run on the light and the full kernel: the same algorithm, so the
    same results to rounding (Taichi's whole-kernel passes only reorder and
    merge arithmetic); two kernels, not one compiled under the first option."""
    m = get_model("spur000")
    rng = np.random.default_rng(5)
    x0 = np.c_[rng.uniform(-0.6, 0.6, 6), rng.uniform(-0.3, 0.3, 6)]
    P = np.repeat(m.pack(dict(m.defaults(), w=0.8))[None], 6, axis=0)
    sch = Scheme(steps_per_period=64, transient=4, record=8, tangent=1)
    a = run_ensemble(m, P, x0, sch, lanes=0, light=True)
    b = run_ensemble(m, P, x0, sch, lanes=0, light=False)
    np.testing.assert_allclose(a["strobe"], b["strobe"], atol=1e-11)
    np.testing.assert_array_equal(a["crossings"], b["crossings"])
    np.testing.assert_allclose(a["lle"], b["lle"], atol=1e-9)
    from gearti.kernels.ensemble import _build

    args = (m, 64, 1, True, sch.max_events, float(sch.diverge_at), False, False, False, True)
    assert _build(*args, True) is not _build(*args, False)


def test_sweep_decides_by_the_whole_sweep(monkeypatch):
    """Follow mode runs one point at a time; the kernel is chosen by the sweep's
    work, so a sweep above the threshold runs full kernels though every call
    is below it."""
    from .test_sweep import SMALL

    spec = parse_spec(SMALL.replace('mode = "grid"\nX = [-0.5, 0.5, 2]\nV = [0.0, 0.0, 1]',
                                    'mode = "follow"\nstart = [[0.3, 0.0]]'))
    per_call = 1 * 32 * (40 + 16)   # one member, one point
    whole = 6 * 2 * per_call        # 6 points, up and down
    monkeypatch.delenv("GEARTI_COMPILE", raising=False)
    monkeypatch.setattr(B, "LIGHT_RUN_STEPS", (per_call + whole) // 2)
    seen = []
    import gearti.kernels.ensemble as E

    real = E.run_ensemble

    def spy(*a, **k):
        seen.append(k.get("light"))
        return real(*a, **k)

    monkeypatch.setattr(E, "run_ensemble", spy)
    run_sweep(spec, None, progress=False)
    assert seen == [False] * 12


@pytest.mark.parametrize("var, value, msg", [("GEARTI_COMPILE", "fast", "must be one of auto, light, full"),
                                             ("GEARTI_ARCH", "tpu", "valid values: cpu, cuda")])
def test_bad_engine_setting_refused_before_any_archive(var, value, msg, tmp_path, monkeypatch, capsys):
    from gearti.cli import main

    from .test_sweep import SMALL

    spec = tmp_path / "s.toml"
    spec.write_text(SMALL)
    out = tmp_path / "out.zarr"
    monkeypatch.setenv(var, value)
    assert main(["run", str(spec), "-o", str(out), "--no-progress"]) == 2
    assert msg in capsys.readouterr().err
    assert not out.exists()
