"""The space the GA searches: one bounded (optionally integer) coordinate per locus.

In process it is built from Table 1 (`ak_motion.loci.LOCI`); over ROS the orchestrator builds it from
the ak_motion node's describe_parameters answer as (name, low, high, is_int) tuples, so the GA never
needs to import the walk engine. Genomes are float64 vectors in the space's locus order; integer loci
hold integral floats in a vector and Python ints in a dict.
"""
from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Iterable, Mapping, Sequence

import numpy as np


class GenomeSpaceError(ValueError):
    """A genome or locus definition the space does not allow; the message names the locus."""


@dataclass(frozen=True)
class LocusBounds:
    name: str
    low: float
    high: float
    is_int: bool = False


class GenomeSpace:
    """Names, inclusive bounds and integer flags of the loci, in genome order."""

    def __init__(self, loci: Iterable[LocusBounds | tuple[str, float, float, bool]]):
        bounds = [b if isinstance(b, LocusBounds) else LocusBounds(*b) for b in loci]
        if not bounds:
            raise GenomeSpaceError("a genome space needs at least one locus")
        seen: set[str] = set()
        for b in bounds:
            if not isinstance(b.name, str) or not b.name:
                raise GenomeSpaceError(f"locus name must be a non-empty string, got {b.name!r}")
            if b.name in seen:
                raise GenomeSpaceError(f"locus '{b.name}' is defined twice")
            seen.add(b.name)
            if not (math.isfinite(b.low) and math.isfinite(b.high) and b.low < b.high):
                raise GenomeSpaceError(
                    f"locus '{b.name}' needs finite bounds with low < high, got [{b.low!r}, {b.high!r}]")
            if b.is_int and not (float(b.low).is_integer() and float(b.high).is_integer()):
                raise GenomeSpaceError(
                    f"integer locus '{b.name}' needs integer bounds, got [{b.low!r}, {b.high!r}]")
        self.loci: tuple[LocusBounds, ...] = tuple(
            LocusBounds(b.name, float(b.low), float(b.high), bool(b.is_int)) for b in bounds)
        self.names: tuple[str, ...] = tuple(b.name for b in self.loci)
        self.low = np.array([b.low for b in self.loci])
        self.high = np.array([b.high for b in self.loci])
        self.is_int = np.array([b.is_int for b in self.loci])
        self.span = self.high - self.low
        for array in (self.low, self.high, self.is_int, self.span):
            array.setflags(write=False)

    @classmethod
    def from_table(cls) -> "GenomeSpace":
        """The 36-locus space of Table 1."""
        from ak_motion.loci import LOCI
        return cls((locus.name, locus.low, locus.high, locus.is_int) for locus in LOCI)

    @property
    def size(self) -> int:
        return len(self.loci)

    def __len__(self) -> int:
        return len(self.loci)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, GenomeSpace) and self.loci == other.loci

    def __hash__(self) -> int:
        return hash(self.loci)

    def __repr__(self) -> str:
        return f"GenomeSpace({len(self)} loci: {', '.join(self.names[:3])}, ...)"

    def to_records(self) -> list[tuple[str, float, float, bool]]:
        """(name, low, high, is_int) per locus: the form stored in run databases."""
        return [(b.name, b.low, b.high, b.is_int) for b in self.loci]

    def sample(self, rng: np.random.Generator) -> np.ndarray:
        """One genome drawn uniformly from the box (integer loci uniformly from their integers)."""
        genome = rng.uniform(self.low, self.high)
        genome[self.is_int] = rng.integers(self.low[self.is_int].astype(np.int64),
                                           self.high[self.is_int].astype(np.int64), endpoint=True)
        return genome

    def validate(self, genome: np.ndarray) -> np.ndarray:
        """Return the genome as a float64 vector; raise GenomeSpaceError naming the first bad locus."""
        vector = np.asarray(genome, dtype=float)
        if vector.shape != (len(self),):
            raise GenomeSpaceError(f"genome must have {len(self)} loci, got shape {vector.shape}")
        for i, b in enumerate(self.loci):
            value = float(vector[i])
            if not (math.isfinite(value) and b.low <= value <= b.high):
                raise GenomeSpaceError(f"{b.name} must be in [{b.low:g}, {b.high:g}], got {value!r}")
            if b.is_int and not value.is_integer():
                raise GenomeSpaceError(
                    f"{b.name} must be an integer in [{b.low:g}, {b.high:g}], got {value!r}")
        return vector

    def to_dict(self, genome: np.ndarray) -> dict[str, float | int]:
        """Locus name -> value (Python float, or int for integer loci), validated."""
        vector = self.validate(genome)
        return {b.name: int(v) if b.is_int else float(v) for b, v in zip(self.loci, vector)}

    def to_vector(self, values: Mapping[str, float]) -> np.ndarray:
        """A genome vector from a complete mapping of locus values (extra keys are an error)."""
        missing = [n for n in self.names if n not in values]
        if missing:
            raise GenomeSpaceError(f"genome lacks loci: {', '.join(missing)}")
        extra = sorted(set(values) - set(self.names))
        if extra:
            raise GenomeSpaceError(
                f"genome has unknown loci: {', '.join(extra)}; valid loci: {', '.join(self.names)}")
        for name in self.names:
            value = values[name]
            if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
                raise GenomeSpaceError(f"{name} must be a number, got {value!r}")
        return self.validate(np.array([float(values[n]) for n in self.names]))

    def vectors(self, genomes: Sequence[Mapping[str, float]]) -> list[np.ndarray]:
        return [self.to_vector(g) for g in genomes]
