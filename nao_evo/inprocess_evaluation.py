"""Evaluate candidates in this process (no ROS): the m tries of nao_evo.inprocess_trial.run_trial on
the run's try seeds, turned into a Formula 1 Evaluation. The fast path for benches and checks, and
the reference the ROS workers' evaluation should agree with.
"""
from __future__ import annotations

from typing import Callable, Mapping

from nao_evo.algorithm import Candidate
from nao_evo.fitness import Evaluation, TryResult, evaluate_tries
from nao_evo.run_config import RunConfig
from nao_evo.try_plan import try_variation


def evaluate_genome(genome: Mapping[str, float], config: RunConfig, worker: str = "inprocess") -> Evaluation:
    """Run the m tries of one genome on the run's floor and try seeds."""
    from nao_evo.inprocess_trial import run_trial  # PyBullet: only loaded when evaluating in process
    target = config.target
    tries = []
    for seed in config.try_plan.seeds:
        r = run_trial(genome, target.controller, target.target, floor=config.floor, seed=seed,
                      variation=try_variation(seed), timeout_s=config.trials.timeout_s)
        tries.append(TryResult(delta_d=r.delta_d, time_s=r.time_to_finish, fell=r.fell,
                               timed_out=r.timed_out, moved=r.moved, worker=worker, seed=seed,
                               final_pose=tuple(float(v) for v in r.final_pose)))
    return evaluate_tries(tries, target.fitness_spec(config.trials.timeout_s))


def inprocess_evaluate_one(config: RunConfig, worker: str = "inprocess") -> Callable[[Candidate], Evaluation]:
    """evaluate_one for nao_evo.evaluation_maps.sequential_map."""
    return lambda candidate: evaluate_genome(candidate.genome, config, worker)
