"""expnet: Experience Networks that ground action in visuo-haptic space (Glover et al., ACRA 2010).

The core (this namespace) needs numpy only. The simulator (``expnet.sim``), perception, figures and
the CLI import their optional dependencies when they are used.
"""

from __future__ import annotations

from expnet.behaviour import Behaviour, Decision, Mode, exploration_weights
from expnet.errors import ExpnetError
from expnet.network import Experience, ExperienceNetwork, Link
from expnet.params import Params, ParamsError
from expnet.persist import NetworkFileError, load, save, to_networkx, write_graphml
from expnet.planning import Goal, GoalError, Plan, goal, goal_box
from expnet.similarity import link_similarity, recognition_radius, recognition_score
from expnet.spec import Continuous, MotorSpec, SensorSpec, SpecError, pioneer_specs

__version__ = "0.1.0"

__all__ = [
    "Behaviour",
    "Continuous",
    "Decision",
    "Experience",
    "ExperienceNetwork",
    "ExpnetError",
    "Goal",
    "GoalError",
    "Link",
    "Mode",
    "MotorSpec",
    "NetworkFileError",
    "Params",
    "ParamsError",
    "Plan",
    "SensorSpec",
    "SpecError",
    "__version__",
    "exploration_weights",
    "goal",
    "goal_box",
    "link_similarity",
    "load",
    "pioneer_specs",
    "recognition_radius",
    "recognition_score",
    "save",
    "to_networkx",
    "write_graphml",
]
