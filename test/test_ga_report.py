import math

import pytest

from nao_evo.algorithm import Candidate
from nao_evo.fitness import TryResult, evaluate_tries
from nao_evo.report import compare, main, render_report
from nao_evo.run_config import RunConfig
from nao_evo.run_db import RunDB
from nao_evo.run_evolution import run_evolution
from test_ga_synthetic import SPACE, SPEC, evaluate_all, noisy_quadratic

PNG = b"\x89PNG\r\n\x1a\n"


def tries(pairs, seeds=(1, 2)):
    return evaluate_tries([TryResult(d, t, False, False, True, seed=s) for (d, t), s in zip(pairs, seeds)], SPEC)


def test_gains_follow_section_5_3():
    best = tries([(0.5, 9.0), (0.6, 9.0)])
    default = tries([(1.0, 10.0), (1.08, 10.0)])
    c = compare(best, default)
    assert c.speed_gain_percent == pytest.approx((10.0 / 9.0 - 1) * 100)
    assert c.precision_gain_percent == pytest.approx((1.04 - 0.55) / 1.04 * 100)  # the paper's 0.55 vs 1.04 cm
    assert c.same_seeds
    assert not compare(best, tries([(1.0, 10.0), (1.0, 10.0)], seeds=(3, 4))).same_seeds
    failed = evaluate_tries([TryResult(math.nan, 1.0, True, False, True)], SPEC)
    assert math.isnan(compare(failed, default).speed_gain_percent)


def test_report_renders_both_figures_and_the_comparison_table(tmp_path):
    config = RunConfig.create("quick", "walk_forward", "carpet", 5, genome_space=SPACE)
    db_path = tmp_path / "run.sqlite"
    with RunDB.open(db_path, config) as db:
        run_evolution(config, evaluate_all, db=db)
        default = SPACE.to_dict(SPACE.low)
        db.record_baseline("default", default, noisy_quadratic(Candidate(-1, 0, default)))
    assert main([str(db_path), "--out", str(tmp_path / "out")]) == 0
    for name in ("figure3.png", "figure4.png"):
        data = (tmp_path / "out" / name).read_bytes()
        assert data.startswith(PNG) and len(data) > 10_000
    text = (tmp_path / "out" / "report.md").read_text()
    assert "| 4 | 12 |" in text  # the last generation row: 12 offspring evaluated
    assert "speed gain" in text and "precision gain" in text and "default set" in text


def test_report_of_a_run_without_baseline_says_so(tmp_path):
    config = RunConfig.create("quick", "turn_left", "carpet", 5, genome_space=SPACE)
    with RunDB.open(tmp_path / "run.sqlite", config) as db:
        run_evolution(config, evaluate_all, db=db)
    files = render_report(tmp_path / "run.sqlite", tmp_path / "out")
    text = files.summary.read_text()
    assert "No baseline 'default'" in text and "average precision [deg]" in text


def test_report_command_fails_cleanly_on_a_missing_database(tmp_path, capsys):
    assert main([str(tmp_path / "none.sqlite"), "--out", str(tmp_path / "out")]) == 1
    assert "no run database" in capsys.readouterr().err
