"""Evaluation throughput over ROS with 1 and with 2 worker stacks, side by side in one run.

The same batch of individuals (a mix like a real run: mutants of the default set, as late generations
are, and random viable genomes, as generation 0 is) is evaluated with the paper's m = 3 tries by a
RosEvaluationPool of 1 stack, then of 2 stacks (sim + ak_motion + ak_vision each, lock-step). Prints
evaluations (individuals of m tries) per hour for each, their ratio (target >= 1.8), and the projected
wall time of a `paper`-preset evolution (mu + Omega x lambda = 3015 individuals; target <= 30 min; the
paper took 32 h 36 min for Walk Forward), and what the physics alone would need for it on 2 cores.

    python bench/evolve.py [--individuals 8] [--controller walk_forward] [--floor carpet]
"""
from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import bench_env  # (source tree on the path, isolated ROS graph)

import numpy as np  # noqa: E402
import rclpy  # noqa: E402

from ak_motion.default_genome import default_genome  # noqa: E402
from ak_motion.footsteps import planned_duration  # noqa: E402
from nao_evo.algorithm import Candidate  # noqa: E402
from nao_evo.genome_space import GenomeSpace  # noqa: E402
from nao_evo.operators import mutate  # noqa: E402
from nao_evo.presets import get_preset  # noqa: E402
from nao_evo.ros_evaluation import EvaluationSettings, RosEvaluationPool  # noqa: E402
from nao_evo.try_plan import TryPlan  # noqa: E402
from nao_evo.viability import duration_viability  # noqa: E402
from nao_evo.worker_stack import StackConfig, WorkerStack  # noqa: E402
from nao_evo.trial_params import MEASURE_DELAY_S, START_SETTLE_S  # noqa: E402
from nao_sim_node.world import NaoWorld  # noqa: E402
from sim_speed import CONTROL_DT, raw_ticks_per_second  # noqa: E402


def batch(controller: str, count: int, seed: int) -> list[dict]:
    """Half mutants of the default set (phi 0.1, p_l 0.3), half random viable genomes."""
    space, rng = GenomeSpace.from_table(), np.random.default_rng(seed)
    target = get_preset("paper").target(controller)
    viable = duration_viability(planned_duration, target, 20.0)
    default = space.to_vector(default_genome())
    genomes = []
    while len(genomes) < count:
        g = mutate(default.copy(), space, rng, 0.3, 0.1) if len(genomes) % 2 == 0 else space.sample(rng)
        if viable(space.to_dict(g)):
            genomes.append(space.to_dict(g))
    return genomes


def evaluations_per_hour(workers: int, genomes: list[dict], settings: EvaluationSettings, floor: str,
                         log_dir: Path) -> tuple[float, float]:
    stacks = [WorkerStack(f"be{workers}_{i}", StackConfig(floor=floor), log_dir) for i in range(workers)]
    with RosEvaluationPool(settings, stacks, log=lambda text: print(f"    {text}", flush=True)) as pool:
        warm = pool([Candidate(-1, i, default_genome()) for i in range(workers)])  # start-up and warm-up, not timed
        start = time.perf_counter()
        evaluations = pool([Candidate(0, i, g) for i, g in enumerate(genomes)])
        wall = time.perf_counter() - start
    fell = sum(t.fell for e in evaluations for t in e.tries)
    print(f"  {workers} worker(s): {len(genomes)} individuals x {len(settings.try_seeds)} tries in {wall:.1f} s "
          f"({fell} tries fell)", flush=True)
    return len(genomes) / wall * 3600.0, warm[0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--individuals", type=int, default=8)
    parser.add_argument("--controller", default="walk_forward")
    parser.add_argument("--floor", default="carpet")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    paper = get_preset("paper")
    target = paper.target(args.controller)
    settings = EvaluationSettings(target, TryPlan.for_run(args.seed, paper.trials.tries).seeds,
                                  paper.trials.timeout_s)
    genomes = batch(args.controller, args.individuals, args.seed)
    log_dir = Path(bench_env.TMP) / "logs"
    rclpy.init()
    try:
        one, default_eval = evaluations_per_hour(1, genomes, settings, args.floor, log_dir)
        two, _ = evaluations_per_hour(2, genomes, settings, args.floor, log_dir)
    finally:
        rclpy.shutdown()
    raw = statistics.median(raw_ticks_per_second(NaoWorld(floor=args.floor), 3.0) for _ in range(3))
    individuals = paper.ga.mu + paper.ga.omega * paper.ga.lam
    print(f"evaluations per hour, 1 worker:  {one:8.0f}  ({args.controller}, {paper.trials.tries} tries each)")
    print(f"evaluations per hour, 2 workers: {two:8.0f}")
    print(f"ratio 2 / 1 workers:             {two / one:8.2f}  (target >= 1.8)")
    print(f"projected paper preset ({individuals} individuals) with 2 workers: {individuals / two * 60:.0f} min "
          f"(target <= 30 min; the paper: 32 h 36 min for Walk Forward)")
    # What the physics alone needs, with no ROS, no controller and perfect use of both cores: every try
    # simulates the settle, the walk and the measurement delay.
    per_try = statistics.mean(START_SETTLE_S + t.time_s + MEASURE_DELAY_S for t in default_eval.tries)
    tries = individuals * paper.trials.tries
    bound = tries * per_try / (2 * raw * CONTROL_DT)
    print(f"physics-only lower bound of the paper preset on 2 cores: {bound / 60:.0f} min ({tries} tries x "
          f"{per_try:.2f} s of sim time, a default-set try, at the raw world's {raw:.0f} ticks/s per core, "
          f"real-time factor {raw * CONTROL_DT:.1f})")


if __name__ == "__main__":
    main()
