"""The contact states of the mesh law, as small integers.

They are stored in the compiled loops, in a run's ``contact_state`` and ``switch_to``
channels and in its file, and read by the results' contact figures
(:func:`geardyn.dynamics.results.contact_summary`) and by the contact solvers
(:mod:`geardyn.dynamics.nonlinear`). Their one definition sits here, below both.
"""

from __future__ import annotations

__all__ = ["COAST", "DRIVE", "SEPARATED"]

# drive-flank contact, teeth apart, coast-flank contact
DRIVE, SEPARATED, COAST = 0, 1, 2
