"""Study 1 (§3.3.1): learn to bring the object into the gripper (goal ``haptic``) from an empty EN.

Until the goal is reached ``runs`` times; the experimenter places the object in view at the start of
every run and whenever it leaves the view. Networks are kept after runs 1, 5 and the last (Figure 5).
"""

from __future__ import annotations

from typing import Any

from expnet.core.goals import goal
from expnet.core.network import ExperienceNetwork
from expnet.core.state import FIELDS, StateError
from expnet.io.network_file import network_from_dict, network_to_dict
from expnet.robot.control import EnController
from expnet.studies.diagnostics import diagnostics
from expnet.studies.engine import Call
from expnet.studies.protocol import RunRecord, run_dict, runs_to_goal
from expnet.studies.results import check_run
from expnet.studies.setup import Setup, network_of

GOAL = goal(haptic=True)
SNAPSHOT_RUNS = (1, 5, 20)


def run_study1(
    call: Call, network: ExperienceNetwork | None = None
) -> tuple[dict[str, Any], ExperienceNetwork, dict[int, dict[str, Any]]]:
    """Study 1 under ``call``'s seed, parameters and budget, from ``network`` (default: an empty
    one). Returns (its results.json section without the random control, the network, network
    snapshots by run number).

    ``call.state`` resumes from a checkpoint; ``call.save(state)`` is called after every run.
    """
    seed, params, budget, state = call.seed, call.params, call.budget, call.state
    setup = Setup(seed, "study1", params, observer=call.observer)
    net = network_of(state, network if network is not None else ExperienceNetwork.pioneer(params))
    agent = setup.agent(net, GOAL)
    snapshots: dict[int, dict[str, Any]] = {}
    if state is not None:
        for k, pair in enumerate(FIELDS.list(FIELDS.get(state, "snapshots", "state"), "snapshots")):
            run, data = FIELDS.list(pair, f"snapshots[{k}]", 2)
            snapshots[FIELDS.integer(run, f"snapshots[{k}][0]", 1)] = data
            network_from_dict(data, where=f"snapshots[{k}][1]")  # validated now, not when drawn
    snapshot_at = {min(r, budget.runs) for r in SNAPSHOT_RUNS}
    if state is not None:
        expected = {
            r for r in snapshot_at if r <= len(FIELDS.list(FIELDS.get(state, "runs", "state"), "runs"))
        }
        if set(snapshots) != expected:
            raise StateError(
                f"snapshots: of runs {sorted(snapshots)}, but the runs done need {sorted(expected)}"
            )

    def entry(run: int, record: RunRecord) -> dict[str, Any]:
        if run in snapshot_at:
            snapshots[run] = network_to_dict(net)
        return run_dict(run, record, net, params.frame_rate_hz)

    runs = runs_to_goal(
        setup, agent, EnController(agent, GOAL), GOAL, budget, entry, check=check_run, state=state,
        checkpoint=call.save, progress=call.progress,
        extra=lambda: {"snapshots": [[r, d] for r, d in snapshots.items()]},
    )  # fmt: skip
    last = runs[-5:]
    section = {
        "runs": runs,
        "grounded_time_s": sum(r["time_s"] for r in last) / len(last),
        "diagnostics": diagnostics(agent.health, net),
    }
    return section, net, snapshots
