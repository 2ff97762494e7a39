"""gearti: nonlinear dynamics of lubricated gear transmissions.

Stages (see ``docs`` in README): physics (numpy/scipy preprocessing) ->
models (one file per gear model) -> kernels (Taichi ensembles, the only
package that imports taichi) -> analysis -> store (zarr) -> plot / CLI.
"""
__version__ = "0.1.0"
