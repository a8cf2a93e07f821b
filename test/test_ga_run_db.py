import hashlib
import json
import math
import sqlite3

import pytest

from nao_evo.algorithm import Candidate
from nao_evo.fitness import TryResult, evaluate_tries
from nao_evo.run_config import RunConfig
from nao_evo.run_db import RunConfigMismatch, RunDB, RunDBError
from test_ga_synthetic import OPTIMUM, SPACE, SPEC, noisy_quadratic


def config(**changes):
    base = dict(preset="quick", controller="walk_forward", floor="carpet", seed=7, genome_space=SPACE)
    ga = changes.pop("ga", None)
    return RunConfig.create(**{**base, **changes}, ga_overrides=ga)


def candidate(generation=0, index=0, genome=None):
    return Candidate(generation, index, genome or SPACE.to_dict(OPTIMUM))


def digest(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_a_database_made_with_another_configuration_is_refused_untouched(tmp_path):
    path = tmp_path / "run.sqlite"
    with RunDB.open(path, config()) as db:
        db.record_evaluation(candidate(), noisy_quadratic(candidate()))
    before = digest(path)
    with pytest.raises(RunConfigMismatch) as error:
        RunDB.open(path, config(seed=8, floor="tiles", ga={"mu": 5}))
    message = str(error.value)
    assert "seed: 7 vs 8" in message and "floor: 'carpet' vs 'tiles'" in message
    assert "ga.mu: 6 vs 5" in message and "controller" not in message
    assert digest(path) == before
    with RunDB.open(path, config()) as db:  # the same configuration reopens and still holds the data
        assert len(db.individuals()) == 1


def test_a_different_genome_space_is_a_named_mismatch(tmp_path):
    path = tmp_path / "run.sqlite"
    RunDB.open(path, config()).close()
    records = SPACE.to_records()
    records[0] = (records[0][0], records[0][1], 0.08, records[0][3])
    from nao_evo.genome_space import GenomeSpace
    with pytest.raises(RunConfigMismatch, match="genome_space.MaxStepLength.high: 0.09 vs 0.08"):
        RunDB.open(path, config(genome_space=GenomeSpace(records)))


def test_a_file_that_is_no_run_database_raises(tmp_path):
    junk = tmp_path / "junk.sqlite"
    junk.write_text("not sqlite at all " * 100)
    with pytest.raises(RunDBError, match="cannot open"):
        RunDB.open(junk, config())
    other = tmp_path / "other.sqlite"
    with sqlite3.connect(other) as conn:
        conn.execute("CREATE TABLE t (x)")
    with pytest.raises(RunDBError, match="not a nao_evo run database"):
        RunDB.open(other, config())
    with pytest.raises(RunDBError, match="no run database"):
        RunDB.open_existing(tmp_path / "missing.sqlite")


def test_evaluations_and_tries_round_trip_exactly(tmp_path):
    tries = [TryResult(1.25, 4.5, False, False, True, worker="sim_0", seed=123, final_pose=(0.74, 0.01, 0.02)),
             TryResult(math.nan, 2.0, True, False, True, worker="sim_1", seed=456),
             TryResult(3.0, 25.0, False, False, True, seed=789)]
    evaluation = evaluate_tries(tries, SPEC)
    with RunDB.open(tmp_path / "run.sqlite", config()) as db:
        db.record_evaluation(candidate(2, 5), evaluation)
        db.record_evaluation(candidate(2, 5), evaluation)  # a map and the algorithm may both record it
        stored = db.cached_evaluation(candidate(2, 5))
        assert db.cached_evaluation(candidate(2, 6)) is None
    assert stored.fitness == evaluation.fitness and stored.moving and not stored.stable
    assert stored.tries[0] == tries[0]
    assert math.isnan(stored.tries[1].delta_d) and stored.tries[1].fell and stored.tries[1].worker == "sim_1"
    assert stored.tries[2].timed_out and stored.tries[2].seed == 789  # 25 s >= 20 s timeout


def test_a_stored_key_with_another_genome_is_an_error(tmp_path):
    other = SPACE.to_dict(SPACE.low)
    with RunDB.open(tmp_path / "run.sqlite", config()) as db:
        db.record_evaluation(candidate(1, 0), noisy_quadratic(candidate(1, 0)))
        with pytest.raises(RunDBError, match="generation 1 index 0 was stored with another genome"):
            db.cached_evaluation(candidate(1, 0, other))
        with pytest.raises(RunDBError, match="another genome"):
            db.record_evaluation(candidate(1, 0, other), noisy_quadratic(candidate(1, 0, other)))


def test_baselines_are_stored_under_their_label(tmp_path):
    genome = SPACE.to_dict(OPTIMUM)
    evaluation = noisy_quadratic(candidate())
    with RunDB.open(tmp_path / "run.sqlite", config()) as db:
        assert db.baseline() is None
        db.record_baseline("default", genome, evaluation)
        db.record_baseline("default", genome, evaluation)  # re-recording replaces
    with RunDB.open_existing(tmp_path / "run.sqlite") as db:
        entry = db.baseline("default")
        assert db.baseline_labels() == ["default"]
    assert entry.genome == genome and entry.evaluation == evaluation


def test_the_schema_holds_the_config_and_uses_wal(tmp_path):
    path = tmp_path / "run.sqlite"
    RunDB.open(path, config()).close()
    with sqlite3.connect(path) as conn:
        tables = {r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        mode = conn.execute("PRAGMA journal_mode").fetchone()[0]
        stored = json.loads(conn.execute("SELECT value FROM meta WHERE key='config'").fetchone()[0])
    assert tables == {"meta", "individuals", "tries", "generations", "baseline", "baseline_tries"}
    assert mode == "wal"
    assert stored == config().to_dict() and stored["try_seeds"] == list(config().try_plan.seeds)
