"""expnet: Experience Networks that ground action in visuo-haptic space (Glover et al., ACRA 2010).

The public API of the EN core (``expnet.core``: numpy only) and its files (``expnet.io``). The robot
seam (``expnet.robot``), the simulator (``expnet.sim``), the studies, figures and the CLI import their
optional dependencies when they are used.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

from expnet.core.behaviour import Behaviour, Decision, Mode, exploration_weights
from expnet.core.errors import ExpnetError
from expnet.core.goals import Goal, GoalError, goal, goal_box, parse_goal
from expnet.core.network import ExperienceNetwork
from expnet.core.params import Params, ParamsError
from expnet.core.planning import Plan, plan
from expnet.core.replan import Planner
from expnet.core.similarity import link_similarity, recognition_radius, recognition_score
from expnet.core.spec import Continuous, MotorSpec, SensorSpec, SpecError, pioneer_specs
from expnet.core.views import Experience, Link
from expnet.io.fingerprint import tree_version
from expnet.io.graph import to_networkx, write_graphml
from expnet.io.network_file import NetworkFileError, load, save

try:  # the running code's own: its source tree's, else the installed package's
    __version__ = tree_version(Path(__file__).parent) or version("expnet")
except PackageNotFoundError:  # pragma: no cover - running from a source tree that is not installed
    __version__ = "0.0.0+unknown"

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
    "Planner",
    "SensorSpec",
    "SpecError",
    "__version__",
    "exploration_weights",
    "goal",
    "goal_box",
    "link_similarity",
    "load",
    "parse_goal",
    "pioneer_specs",
    "plan",
    "recognition_radius",
    "recognition_score",
    "save",
    "to_networkx",
    "write_graphml",
]
