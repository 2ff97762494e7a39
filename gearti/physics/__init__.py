"""Physics stage (numpy/scipy only): gear geometry, line-contact EHL, mesh / oil-film /
combined stiffness, lubrication regimes, friction, and the mapping to the dimensionless
model parameters. See docs/physics.md.

Modules: geometry, ehl, mesh, stiffness, regime, friction, mapping, plots, cli.
"""
