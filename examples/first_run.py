"""A study of ten lines: how long study 1's first run takes, and how big the network is after it."""

from dataclasses import dataclass

from expnet.studies.engine import Call, Part
from expnet.studies.setup import Budget
from expnet.studies.study1 import run_study1


def first_runs(call: Call) -> dict:
    section, net, _ = run_study1(call)
    return {"first_s": section["runs"][0]["time_s"], "experiences": net.n_experiences}


@dataclass(frozen=True)
class FirstRun:
    budget: Budget

    def parts(self) -> list[Part]:
        return [Part("first runs", first_runs, steps=self.budget.runs)]

    def headlines(self, outputs: dict) -> dict[str, float]:
        return {
            "first run (s)": outputs["first runs"]["first_s"],
            "experiences": outputs["first runs"]["experiences"],
        }
