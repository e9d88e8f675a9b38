"""6-DOF torsional–lateral dynamics of a one-stage spur gearbox.

See :mod:`geardyn.dynamics.model` for the equations, :func:`simulate` for the solvers and
docs/dynamics.md for the sampling rule and the validation.
"""

from geardyn.dynamics.build import model_from_config
from geardyn.dynamics.modal import ModalResult, modal_analysis
from geardyn.dynamics.model import DOF_NAMES, DynamicsParameters, GearDynamicsModel, from_mapping
from geardyn.dynamics.recompute import recompute
from geardyn.dynamics.results import SimulationResult, load_dataset
from geardyn.dynamics.run import Run, open_run
from geardyn.dynamics.sampling import Sampling, choose_sampling
from geardyn.dynamics.simulate import simulate

__all__ = [
    "DOF_NAMES", "DynamicsParameters", "GearDynamicsModel", "ModalResult", "Run", "Sampling",
    "SimulationResult", "choose_sampling", "from_mapping", "load_dataset", "modal_analysis",
    "model_from_config", "open_run", "recompute", "simulate",
]
