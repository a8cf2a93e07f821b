"""Everything that determines a run's result: what a run database is keyed on.

Two configurations are the same run iff their `to_dict()` forms are equal; `differences` names the
fields that are not, for the run database's mismatch error.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
import re
from typing import Any, Mapping, Sequence

from nao_evo.controllers import ControllerTarget, check_controller
from nao_evo.ga_params import GAParams
from nao_evo.genome_space import GenomeSpace
from nao_evo.presets import get_preset
from nao_evo.trial_params import TrialParams
from nao_evo.try_plan import TryPlan

_FLOOR_NAME = re.compile(r"^[A-Za-z0-9_-]+$")  # it becomes a directory of the material library


@dataclass(frozen=True)
class RunConfig:
    preset: str
    controller: str
    floor: str
    seed: int
    ga: GAParams
    trials: TrialParams
    genome_space: GenomeSpace
    initial_genomes: tuple[Mapping[str, float], ...] = field(default=())  # seeds of generation 0

    def __post_init__(self):
        check_controller(self.controller)
        if not isinstance(self.floor, str) or not _FLOOR_NAME.match(self.floor):
            raise ValueError(f"floor must be a name of letters, digits, '_' or '-', got {self.floor!r}")
        TryPlan.for_run(self.seed, self.trials.tries)  # validates the seed
        if len(self.initial_genomes) > self.ga.mu:
            raise ValueError(f"initial_genomes holds {len(self.initial_genomes)} genomes, "
                             f"more than mu = {self.ga.mu}")
        object.__setattr__(self, "initial_genomes", tuple(
            self.genome_space.to_dict(self.genome_space.to_vector(g)) for g in self.initial_genomes))

    @classmethod
    def create(cls, preset: str, controller: str, floor: str, seed: int,
               genome_space: GenomeSpace | None = None,
               initial_genomes: Sequence[Mapping[str, float]] = (),
               ga_overrides: Mapping[str, Any] | None = None,
               trial_overrides: Mapping[str, Any] | None = None) -> "RunConfig":
        """A run from a named preset, optionally with some GA or trial constants replaced."""
        chosen = get_preset(preset)
        ga = GAParams.from_dict({**chosen.ga.to_dict(), **(ga_overrides or {})})
        trials = TrialParams.from_dict({**chosen.trials.to_dict(), **(trial_overrides or {})})
        return cls(preset, controller, floor, seed, ga, trials,
                   genome_space if genome_space is not None else GenomeSpace.from_table(),
                   tuple(initial_genomes))

    @property
    def target(self) -> ControllerTarget:
        return self.trials.target(self.controller)

    @property
    def try_plan(self) -> TryPlan:
        return TryPlan.for_run(self.seed, self.trials.tries)

    def to_dict(self) -> dict[str, Any]:
        return {
            "preset": self.preset,
            "controller": self.controller,
            "floor": self.floor,
            "seed": self.seed,
            "ga": self.ga.to_dict(),
            "trials": self.trials.to_dict(),
            "genome_space": [list(r) for r in self.genome_space.to_records()],
            "initial_genomes": [dict(g) for g in self.initial_genomes],
            "try_seeds": list(self.try_plan.seeds),
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "RunConfig":
        return cls(data["preset"], data["controller"], data["floor"], data["seed"],
                   GAParams.from_dict(data["ga"]), TrialParams.from_dict(data["trials"]),
                   GenomeSpace(tuple(r) for r in data["genome_space"]),
                   tuple(data.get("initial_genomes", ())))

    def with_seed(self, seed: int) -> "RunConfig":
        return replace(self, seed=seed)

    def differences(self, other: "RunConfig") -> list[str]:
        return config_differences(self.to_dict(), other.to_dict())


def config_differences(first: Mapping[str, Any], second: Mapping[str, Any]) -> list[str]:
    """'field: first vs second' for every differing leaf field of two to_dict() forms (dotted paths,
    genome_space by locus name)."""
    mine, theirs = _flatten(dict(first)), _flatten(dict(second))
    return [f"{key}: {mine.get(key, '<absent>')!r} vs {theirs.get(key, '<absent>')!r}"
            for key in sorted(set(mine) | set(theirs)) if mine.get(key) != theirs.get(key)]


def _flatten(value: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(value, dict):
        items = value.items()
    elif isinstance(value, list) and prefix == "genome_space":
        items = [("order", [row[0] for row in value])] + [
            (row[0], {"low": row[1], "high": row[2], "is_int": row[3]}) for row in value]
    else:
        return {prefix: value}
    flat: dict[str, Any] = {}
    for key, item in items:
        flat.update(_flatten(item, f"{prefix}.{key}" if prefix else str(key)))
    return flat
