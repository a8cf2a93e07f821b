"""Ready-made evaluate_map callables for nao_evo.algorithm.evolve.

A parallel map (e.g. over ROS workers) should do what `sequential_map` does per candidate: hand each
evaluation to `record` (typically RunDB.record_evaluation) the moment it completes, so an
interruption loses at most the tries that were still running.
"""
from __future__ import annotations

from typing import Callable, Sequence

from nao_evo.algorithm import Candidate, EvaluateMap
from nao_evo.fitness import Evaluation

Record = Callable[[Candidate, Evaluation], None]


def sequential_map(evaluate_one: Callable[[Candidate], Evaluation],
                   record: Record | None = None) -> EvaluateMap:
    """Evaluate candidates one after another in this process, recording each as it completes."""

    def evaluate_map(candidates: Sequence[Candidate]) -> list[Evaluation]:
        results = []
        for candidate in candidates:
            evaluation = evaluate_one(candidate)
            if record is not None:
                record(candidate, evaluation)
            results.append(evaluation)
        return results

    return evaluate_map
