"""The run database: one SQLite file per run (stdlib sqlite3, WAL journal, one transaction per write).

It holds the run's configuration, every evaluated individual and its tries (written as each
evaluation arrives, so a crash loses only unfinished tries), every completed generation's
statistics, survivors and GA Generator state (for exact resume), and baseline evaluations (the
default set, evaluated by the orchestrator on the run's try seeds) for the report.
Schema: docs/ga.md. Safe to share between threads of one process (one lock around the connection).
"""
from __future__ import annotations

from dataclasses import dataclass
import datetime
import json
import math
import os
import pathlib
import sqlite3
import threading
from typing import Any, Mapping
import uuid

from nao_evo.algorithm import Candidate, GenerationRecord, Individual, ResumePoint
from nao_evo.fitness import Evaluation, TryResult
from nao_evo.generation_stats import GenerationStats
from nao_evo.run_config import RunConfig, config_differences

SCHEMA_VERSION = "1"

_SCHEMA = """
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE individuals (
    generation INTEGER NOT NULL, idx INTEGER NOT NULL, genome TEXT NOT NULL,
    fitness REAL NOT NULL, moving INTEGER NOT NULL, stable INTEGER NOT NULL,
    PRIMARY KEY (generation, idx));
CREATE TABLE tries (
    generation INTEGER NOT NULL, idx INTEGER NOT NULL, try_index INTEGER NOT NULL,
    delta_d REAL, time_s REAL, fell INTEGER NOT NULL, timed_out INTEGER NOT NULL,
    moved INTEGER NOT NULL, worker TEXT, seed INTEGER, final_pose TEXT,
    PRIMARY KEY (generation, idx, try_index),
    FOREIGN KEY (generation, idx) REFERENCES individuals (generation, idx));
CREATE TABLE generations (
    generation INTEGER PRIMARY KEY, evaluated INTEGER NOT NULL, best_fitness REAL NOT NULL,
    mean_fitness REAL NOT NULL, population_best REAL NOT NULL, mean_time_s REAL,
    mean_precision REAL, moving INTEGER NOT NULL, stable INTEGER NOT NULL,
    population TEXT NOT NULL, rng_state TEXT NOT NULL);
CREATE TABLE baseline (
    label TEXT PRIMARY KEY, genome TEXT NOT NULL, fitness REAL NOT NULL,
    moving INTEGER NOT NULL, stable INTEGER NOT NULL);
CREATE TABLE baseline_tries (
    label TEXT NOT NULL, try_index INTEGER NOT NULL,
    delta_d REAL, time_s REAL, fell INTEGER NOT NULL, timed_out INTEGER NOT NULL,
    moved INTEGER NOT NULL, worker TEXT, seed INTEGER, final_pose TEXT,
    PRIMARY KEY (label, try_index), FOREIGN KEY (label) REFERENCES baseline (label));
"""

_TRY_COLUMNS = "delta_d, time_s, fell, timed_out, moved, worker, seed, final_pose"
_STATS_COLUMNS = ("evaluated", "best_fitness", "mean_fitness", "population_best", "mean_time_s",
                  "mean_precision", "moving", "stable")

DEFAULT_BASELINE = "default"  # label of the manufacturer default set's evaluation


class RunDBError(RuntimeError):
    """The file is not a usable run database, or a write contradicts what it holds."""


class RunConfigMismatch(RunDBError):
    """The database belongs to a run with another configuration; nothing was changed."""


@dataclass(frozen=True)
class BaselineEntry:
    label: str
    genome: dict[str, float | int]
    evaluation: Evaluation


class RunDB:
    """Use RunDB.open(path, config) for a run, RunDB.open_existing(path) to read one back."""

    def __init__(self, connection: sqlite3.Connection, config: RunConfig, run_id: str, path: str):
        self._conn, self.config, self.run_id, self.path = connection, config, run_id, path
        self._lock = threading.Lock()
        self._space = config.genome_space

    # -- opening -------------------------------------------------------------------------------

    @classmethod
    def open(cls, path: str | os.PathLike, config: RunConfig) -> "RunDB":
        """Create the database for `config`, or reopen it to resume. A database made with another
        configuration raises RunConfigMismatch naming the differing fields, without writing."""
        path = os.fspath(path)
        try:
            conn = sqlite3.connect(path, check_same_thread=False)
            tables = _tables(conn)
        except sqlite3.Error as error:
            raise RunDBError(f"cannot open {path} as a run database ({error})") from None
        try:
            if tables:
                stored, run_id = _read_meta(conn, path)
                differences = config_differences(stored, config.to_dict())
                if differences:
                    raise RunConfigMismatch(
                        f"{path} holds a run with another configuration (stored vs requested): "
                        + "; ".join(differences))
                _configure(conn)
            else:
                _configure(conn)
                run_id = uuid.uuid4().hex[:12]
                with conn:
                    conn.executescript("BEGIN;" + _SCHEMA + "COMMIT;")
                with conn:
                    conn.executemany("INSERT INTO meta VALUES (?, ?)", [
                        ("schema_version", SCHEMA_VERSION), ("run_id", run_id),
                        ("config", json.dumps(config.to_dict())),
                        ("created_utc", datetime.datetime.now(datetime.timezone.utc).isoformat())])
        except BaseException:
            conn.close()
            raise
        return cls(conn, config, run_id, path)

    @classmethod
    def open_existing(cls, path: str | os.PathLike, readonly: bool = True) -> "RunDB":
        """Open a database with whatever configuration it holds (for reports and tools)."""
        path = os.fspath(path)
        if not os.path.exists(path):
            raise RunDBError(f"no run database at {path}")
        uri = pathlib.Path(path).resolve().as_uri() + ("?mode=ro" if readonly else "")
        try:
            conn = sqlite3.connect(uri, uri=True, check_same_thread=False)
        except sqlite3.Error as error:
            raise RunDBError(f"cannot open {path} as a run database ({error})") from None
        try:
            stored, run_id = _read_meta(conn, path)
            config = RunConfig.from_dict(stored)
        except BaseException:
            conn.close()
            raise
        return cls(conn, config, run_id, path)

    def close(self) -> None:
        with self._lock:
            self._conn.close()

    def __enter__(self) -> "RunDB":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- EvolutionStore ------------------------------------------------------------------------

    def cached_evaluation(self, candidate: Candidate) -> Evaluation | None:
        """The stored evaluation of this (generation, index), if its genome is the candidate's."""
        with self._lock:
            row = self._conn.execute(
                "SELECT genome, fitness, moving, stable FROM individuals WHERE generation=? AND idx=?",
                (candidate.generation, candidate.index)).fetchone()
            if row is None:
                return None
            self._check_same_genome(candidate, row[0])
            return self._evaluation(row[1:], self._tries("tries", "generation=? AND idx=?",
                                                         (candidate.generation, candidate.index)))

    def record_evaluation(self, candidate: Candidate, evaluation: Evaluation) -> None:
        """Store one evaluation in one transaction; storing the same candidate again is a no-op."""
        with self._lock:
            row = self._conn.execute("SELECT genome FROM individuals WHERE generation=? AND idx=?",
                                     (candidate.generation, candidate.index)).fetchone()
            if row is not None:
                self._check_same_genome(candidate, row[0])
                return
            with self._conn:
                self._conn.execute(
                    "INSERT INTO individuals VALUES (?, ?, ?, ?, ?, ?)",
                    (candidate.generation, candidate.index, json.dumps(candidate.genome),
                     float(evaluation.fitness), int(bool(evaluation.moving)), int(bool(evaluation.stable))))
                self._conn.executemany(
                    f"INSERT INTO tries (generation, idx, try_index, {_TRY_COLUMNS}) "
                    f"VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                    [(candidate.generation, candidate.index, n, *_try_row(t))
                     for n, t in enumerate(evaluation.tries)])

    def record_generation(self, record: GenerationRecord) -> None:
        s = record.stats
        population = [[p.generation, p.index] for p in record.population]
        with self._lock:
            try:
                with self._conn:
                    self._conn.execute(
                        "INSERT INTO generations VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                        (record.generation, s.evaluated, s.best_fitness, s.mean_fitness,
                         s.population_best, _real(s.mean_time_s), _real(s.mean_precision),
                         s.moving, s.stable, json.dumps(population), json.dumps(record.rng_state)))
            except sqlite3.IntegrityError:
                raise RunDBError(f"generation {record.generation} is already recorded in {self.path}") from None

    def resume_point(self) -> ResumePoint | None:
        with self._lock:
            row = self._conn.execute("SELECT generation, population, rng_state FROM generations "
                                     "ORDER BY generation DESC LIMIT 1").fetchone()
            if row is None:
                return None
            population = tuple(self._individual(g, i) for g, i in json.loads(row[1]))
            return ResumePoint(row[0], population, json.loads(row[2]))

    def history(self) -> list[GenerationStats]:
        with self._lock:
            rows = self._conn.execute(f"SELECT generation, {', '.join(_STATS_COLUMNS)} FROM generations "
                                      "ORDER BY generation").fetchall()
        return [GenerationStats(r[0], r[1], r[2], r[3], r[4], _float(r[5]), _float(r[6]), r[7], r[8])
                for r in rows]

    # -- queries -------------------------------------------------------------------------------

    def individuals(self, generation: int | None = None) -> list[Individual]:
        """Every evaluated individual (of one generation, if given), by generation then index."""
        with self._lock:
            where, args = ("WHERE generation=?", (generation,)) if generation is not None else ("", ())
            keys = self._conn.execute(f"SELECT generation, idx FROM individuals {where} "
                                      "ORDER BY generation, idx", args).fetchall()
            return [self._individual(g, i) for g, i in keys]

    def best_individual(self) -> Individual | None:
        """The best survivor of the last completed generation (evolve's result), else the best
        evaluated individual so far (earliest on ties), else None."""
        resumed = self.resume_point()
        if resumed is not None:
            return min(resumed.population, key=lambda p: p.fitness)
        with self._lock:
            row = self._conn.execute("SELECT generation, idx FROM individuals "
                                     "ORDER BY fitness, generation, idx LIMIT 1").fetchone()
            return None if row is None else self._individual(*row)

    def record_baseline(self, label: str, genome: Mapping[str, float], evaluation: Evaluation) -> None:
        """Store a reference evaluation (label 'default': the manufacturer default set on the run's
        try seeds). Recording a label again replaces it."""
        if not isinstance(label, str) or not label:
            raise ValueError(f"baseline label must be a non-empty string, got {label!r}")
        values = self._space.to_dict(self._space.to_vector(genome))
        with self._lock, self._conn:
            self._conn.execute("DELETE FROM baseline_tries WHERE label=?", (label,))
            self._conn.execute("DELETE FROM baseline WHERE label=?", (label,))
            self._conn.execute("INSERT INTO baseline VALUES (?, ?, ?, ?, ?)",
                               (label, json.dumps(values), float(evaluation.fitness),
                                int(bool(evaluation.moving)), int(bool(evaluation.stable))))
            self._conn.executemany(
                f"INSERT INTO baseline_tries (label, try_index, {_TRY_COLUMNS}) "
                f"VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                [(label, n, *_try_row(t)) for n, t in enumerate(evaluation.tries)])

    def baseline(self, label: str = DEFAULT_BASELINE) -> BaselineEntry | None:
        with self._lock:
            row = self._conn.execute("SELECT genome, fitness, moving, stable FROM baseline WHERE label=?",
                                     (label,)).fetchone()
            if row is None:
                return None
            tries = self._tries("baseline_tries", "label=?", (label,))
            return BaselineEntry(label, json.loads(row[0]), self._evaluation(row[1:], tries))

    def baseline_labels(self) -> list[str]:
        with self._lock:
            return [r[0] for r in self._conn.execute("SELECT label FROM baseline ORDER BY label")]

    # -- internals -----------------------------------------------------------------------------

    def _check_same_genome(self, candidate: Candidate, stored_json: str) -> None:
        if json.loads(stored_json) != candidate.genome:
            raise RunDBError(
                f"{self.path}: generation {candidate.generation} index {candidate.index} was stored with "
                f"another genome; the run is not reproducing its own history (changed code or a "
                f"non-deterministic viable()/evaluation?)")

    def _individual(self, generation: int, index: int) -> Individual:
        row = self._conn.execute("SELECT genome, fitness, moving, stable FROM individuals "
                                 "WHERE generation=? AND idx=?", (generation, index)).fetchone()
        if row is None:
            raise RunDBError(f"{self.path}: individual ({generation}, {index}) is referenced but not stored")
        tries = self._tries("tries", "generation=? AND idx=?", (generation, index))
        genome = self._space.to_vector(json.loads(row[0]))
        return Individual(generation, index, genome, self._evaluation(row[1:], tries))

    def _tries(self, table: str, where: str, args: tuple) -> tuple[TryResult, ...]:
        rows = self._conn.execute(f"SELECT {_TRY_COLUMNS} FROM {table} WHERE {where} ORDER BY try_index",
                                  args).fetchall()
        return tuple(TryResult(delta_d=_float(r[0]), time_s=_float(r[1]), fell=bool(r[2]),
                               timed_out=bool(r[3]), moved=bool(r[4]), worker=r[5], seed=r[6],
                               final_pose=None if r[7] is None else tuple(json.loads(r[7])))
                     for r in rows)

    @staticmethod
    def _evaluation(row: tuple, tries: tuple[TryResult, ...]) -> Evaluation:
        return Evaluation(tries=tries, fitness=row[0], moving=bool(row[1]), stable=bool(row[2]))


def _tables(conn: sqlite3.Connection) -> set[str]:
    return {r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type='table'")}


def _read_meta(conn: sqlite3.Connection, path: str) -> tuple[dict[str, Any], str]:
    try:
        meta = dict(conn.execute("SELECT key, value FROM meta").fetchall())
    except sqlite3.DatabaseError as error:
        raise RunDBError(f"{path} is not a nao_evo run database ({error})") from None
    if meta.get("schema_version") != SCHEMA_VERSION or "config" not in meta or "run_id" not in meta:
        raise RunDBError(f"{path} is not a nao_evo run database of schema version {SCHEMA_VERSION} "
                         f"(found version {meta.get('schema_version')!r})")
    return json.loads(meta["config"]), meta["run_id"]


def _configure(conn: sqlite3.Connection) -> None:
    conn.execute("PRAGMA journal_mode=WAL")
    conn.execute("PRAGMA synchronous=FULL")  # a committed evaluation survives a crash
    conn.execute("PRAGMA foreign_keys=ON")


def _try_row(t: TryResult) -> tuple:
    pose = None if t.final_pose is None else json.dumps([float(v) for v in t.final_pose])
    return (_real(t.delta_d), _real(t.time_s), int(bool(t.fell)), int(bool(t.timed_out)),
            int(bool(t.moved)), None if t.worker is None else str(t.worker),
            None if t.seed is None else int(t.seed), pose)


def _real(value: float) -> float | None:
    """SQLite has no NaN: store it as NULL."""
    value = float(value)
    return None if math.isnan(value) else value


def _float(value: float | None) -> float:
    return math.nan if value is None else float(value)
