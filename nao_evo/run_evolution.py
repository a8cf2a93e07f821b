"""One call for the orchestrator: evolve a RunConfig into its run database, then publish the best.

    config = RunConfig.create("quick", "walk_forward", "carpet", seed=7, genome_space=space)
    with RunDB.open("runs/walk_forward_carpet_7.sqlite", config) as db:
        result = run_evolution(config, evaluate_map, db=db, viable=viable)
        publish_best(db, "library")

Running the same lines again after an interruption resumes the run (nao_evo.algorithm.evolve).
"""
from __future__ import annotations

import os
import pathlib
from typing import Callable

from nao_evo.algorithm import EvaluateMap, EvolutionResult, GenerationRecord, Viable, evolve
from nao_evo.library import write_entry
from nao_evo.run_config import RunConfig
from nao_evo.run_db import RunDB, RunDBError


def run_evolution(config: RunConfig, evaluate_map: EvaluateMap, *, db: RunDB | None = None,
                  viable: Viable | None = None,
                  on_generation: Callable[[GenerationRecord], None] | None = None) -> EvolutionResult:
    """Algorithm 1 with every constant from `config`, persisted to (and resumed from) `db`."""
    if db is not None and db.config.differences(config):
        raise RunDBError(f"{db.path} was opened for another configuration: "
                         + "; ".join(db.config.differences(config)))
    return evolve(config.genome_space, config.ga, evaluate_map, config.seed, viable=viable,
                  initial_genomes=config.initial_genomes, store=db, on_generation=on_generation)


def publish_best(db: RunDB, library: str | os.PathLike) -> pathlib.Path:
    """Write the run's best individual to `<library>/<floor>/<controller>.yaml`."""
    best = db.best_individual()
    if best is None:
        raise RunDBError(f"{db.path} has no evaluated individual to publish")
    genome = db.config.genome_space.to_dict(best.genome)
    return write_entry(library, db.config.floor, db.config.controller, genome, db.run_id, best.fitness)
