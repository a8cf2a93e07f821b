"""How a run's single seed becomes all of its randomness.

The run seed feeds one numpy SeedSequence with two independent child streams:
- stream 0 seeds the GA's Generator (sampling, selection, crossover, mutation);
- stream 1 gives the m try seeds. Try n of *every* individual of the run uses try seed n (common
  random numbers): all individuals meet the same m varied worlds (start-pose jitter, friction,
  motor strength, sensor noise: nao_sim_node's variation), so their fitness differences come from
  their genomes, not from luckier worlds, and the default set can be evaluated on exactly the same
  worlds for the report. Because the streams are separate, changing m does not change the GA's
  random draws, and evaluating never consumes GA randomness (needed for exact resume).
A try with seed s runs in the world `try_variation(s)` (start jitter, friction and motor scales
drawn by nao_sim_node.variation.TryVariation.sample from a Generator on SeedSequence(s, spawn_key=(0,)))
and resets the world with `NaoWorld.reset(seed=s, variation=...)`, whose own Generator on s draws
the sensor noise; the two streams are independent.
The price of common random numbers is that evolution may fit these m worlds; the report's
comparison uses the same worlds, so it measures that fit too (docs/ga.md).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from nao_sim_node.variation import TryVariation

GA_STREAM = 0
TRY_STREAM = 1


def _check_seed(seed: int) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"run seed must be an integer >= 0, got {seed!r}")
    return int(seed)


def ga_generator(run_seed: int) -> np.random.Generator:
    """The GA's one Generator for a run."""
    sequence = np.random.SeedSequence(_check_seed(run_seed), spawn_key=(GA_STREAM,))
    return np.random.Generator(np.random.PCG64(sequence))


@dataclass(frozen=True)
class TryPlan:
    """The variation seed of each of the m tries of every individual in one run."""
    run_seed: int
    seeds: tuple[int, ...]

    @classmethod
    def for_run(cls, run_seed: int, tries: int) -> "TryPlan":
        if isinstance(tries, bool) or not isinstance(tries, int) or tries < 1:
            raise ValueError(f"tries must be an integer >= 1, got {tries!r}")
        sequence = np.random.SeedSequence(_check_seed(run_seed), spawn_key=(TRY_STREAM,))
        # uint32 seeds: accepted by every numpy/pybullet seeding call and fit SQLite's INTEGER.
        return cls(run_seed, tuple(int(s) for s in sequence.generate_state(tries, dtype=np.uint32)))

    @property
    def tries(self) -> int:
        return len(self.seeds)

    def variations(self) -> tuple["TryVariation", ...]:
        return tuple(try_variation(s) for s in self.seeds)


def try_variation(seed: int) -> "TryVariation":
    """The world variation of the try with this seed (same seed, same world)."""
    from nao_sim_node.variation import TryVariation  # pure numpy; imported late to keep the GA core light
    return TryVariation.from_seed(_check_seed(seed))
