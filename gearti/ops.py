"""The ``ops`` namespace that model functions are written against.

``np_ops`` binds it to numpy (reference path, analysis); the Taichi binding
lives in :mod:`gearti.kernels` (the only taichi importer).
"""
import types

import numpy as np

np_ops = types.SimpleNamespace(
    name="numpy",
    where=np.where,
    cos=np.cos,
    sin=np.sin,
    exp=np.exp,
    sqrt=np.sqrt,
    abs=np.abs,
    tanh=np.tanh,
    sign=np.sign,
    minimum=np.minimum,
    maximum=np.maximum,
    let=lambda v: v,
)
