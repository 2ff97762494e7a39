"""Continuation of periodic orbits (seed 000's continuation shooting method).

* :mod:`.flow`: the :class:`Flow` protocol, :class:`TaichiFlow` (batch, the
  ensemble kernel) and :class:`ScipyFlow` (reference);
* :mod:`.shooting`: Newton on the stroboscopic map, :class:`Orbit`, n-p-q labels;
* :mod:`.branch`: pseudo-arclength continuation with SN / PD / NS / GR
  detection and location, period-doubling branch switching;
* :mod:`.coexist`: coexisting orbits at one parameter point;
* :mod:`.seeding`: branches from a set of orbits (a sweep's attractors);
* :mod:`.tables`: branches as an xarray Dataset and the bifurcation table.

See docs/continuation.md.
"""
from .flow import Flow, FlowResult, ScipyFlow, TaichiFlow, rk4_extrema, section_side
from .shooting import Orbit, ShootingError, minimal_period, npq, npq_label, shoot, shoot_many
from .branch import Branch, ContinuationError, SpecialPoint, continue_orbit, pd_branch, resume
from .coexist import coexisting_orbits, describe_orbits
from .seeding import continue_from_orbits, on_branch
from .tables import bifurcation_table, branch_segments, branches_to_dataset, name_special_points, special_points

__all__ = ["Flow", "FlowResult", "ScipyFlow", "TaichiFlow", "rk4_extrema", "section_side",
           "Orbit", "ShootingError", "minimal_period", "npq", "npq_label", "shoot", "shoot_many",
           "Branch", "ContinuationError", "SpecialPoint", "continue_orbit", "pd_branch", "resume",
           "coexisting_orbits", "describe_orbits", "continue_from_orbits", "on_branch", "branch_segments",
           "bifurcation_table", "branches_to_dataset", "name_special_points", "special_points"]
