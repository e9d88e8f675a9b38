"""Independent checks of geardyn's models that need heavier tools (optional extras).

:mod:`geardyn.validation.fe` cross-checks the potential energy method against finite
elements (``pip install geardyn[fe]``: gmsh, scikit-fem, pyamg).
"""
