"""Sensitivity studies: local one-at-a-time (the seed's ±20 %) and global (SALib: Sobol,
Morris), computed through :mod:`geardyn.sweeps`. See docs/sensitivity.md."""
