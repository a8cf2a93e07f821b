import math

import pytest

from nao_evo.controllers import ControllerTarget
from nao_evo.fitness import FitnessSpec, TryResult, evaluate_tries, try_score
from nao_evo.generation_stats import generation_stats

WALK = FitnessSpec(timeout_s=20.0, worst_error=75.0, unit="cm")


def ok(delta_d, time_s, moved=True):
    return TryResult(delta_d=delta_d, time_s=time_s, fell=False, timed_out=False, moved=moved)


def fallen():
    return TryResult(delta_d=math.nan, time_s=3.0, fell=True, timed_out=False, moved=True)


def test_formula_1_sums_deviation_in_cm_and_time_in_seconds():
    # t_n / 1000 with t_n in ms is seconds: (1.5 + 4.2) + (0.5 + 4.0) + (2.0 + 5.0)
    evaluation = evaluate_tries([ok(1.5, 4.2), ok(0.5, 4.0), ok(2.0, 5.0)], WALK)
    assert evaluation.fitness == pytest.approx(17.2, abs=1e-12)
    assert evaluation.moving and evaluation.stable


def test_a_fallen_or_timed_out_try_scores_the_worst_value():
    assert WALK.worst_score == 95.0
    assert try_score(fallen(), WALK) == 95.0
    flagged = TryResult(delta_d=3.0, time_s=12.0, fell=False, timed_out=True, moved=True)
    assert try_score(flagged, WALK) == 95.0
    at_timeout = ok(1.0, 20.0)  # Formula 1: t_n >= t_TIMEOUT is the worst case
    assert try_score(at_timeout, WALK) == 95.0
    evaluation = evaluate_tries([at_timeout], WALK)
    assert evaluation.tries[0].timed_out and not evaluation.tries[0].completed
    fell_late = TryResult(delta_d=math.nan, time_s=20.0, fell=True, timed_out=False, moved=True)
    assert not evaluate_tries([fell_late], WALK).tries[0].timed_out  # a fall is not also a timeout


def test_fewer_failed_tries_rank_better_and_a_completed_try_beats_any_failure():
    one_fall = evaluate_tries([fallen(), ok(1.0, 5.0), ok(1.0, 5.0)], WALK)
    two_falls = evaluate_tries([fallen(), fallen(), ok(1.0, 5.0)], WALK)
    assert one_fall.fitness == pytest.approx(95 + 12) and two_falls.fitness == pytest.approx(190 + 6)
    assert one_fall.fitness < two_falls.fitness
    assert not one_fall.stable and one_fall.moving
    worst_completed = try_score(ok(500.0, 19.999), WALK)  # deviation capped at worst_error
    assert worst_completed == pytest.approx(75.0 + 19.999) and worst_completed < WALK.worst_score


def test_moving_is_any_try_and_stable_is_no_fall():
    still = evaluate_tries([ok(75.0, 1.0, moved=False), ok(75.0, 1.0, moved=False)], WALK)
    assert not still.moving and still.stable
    some = evaluate_tries([ok(75.0, 1.0, moved=False), ok(10.0, 8.0)], WALK)
    assert some.moving


def test_bad_tries_raise_clear_errors():
    with pytest.raises(ValueError, match="delta_d of a completed try"):
        try_score(ok(math.nan, 3.0), WALK)
    with pytest.raises(ValueError, match="time_s of a completed try"):
        try_score(ok(1.0, -1.0), WALK)
    with pytest.raises(ValueError, match="at least one try"):
        evaluate_tries([], WALK)
    with pytest.raises(ValueError, match="unit must be 'cm' or 'deg'"):
        FitnessSpec(20.0, 75.0, "m")


def test_walk_deviation_is_the_distance_from_the_target_point_in_cm():
    forward = ControllerTarget("walk_forward", 0.75)
    assert forward.delta_d(0.75, 0.0, 0.3) == 0.0
    assert forward.delta_d(0.72, 0.04, 0.0) == pytest.approx(5.0)
    assert ControllerTarget("walk_backward", 0.75).delta_d(-0.70, 0.0, 0.0) == pytest.approx(5.0)
    assert ControllerTarget("walk_left", 0.75).target_pose() == (0.0, 0.75, 0.0)
    assert ControllerTarget("walk_right", 0.75).delta_d(0.0, -0.75, 0.0) == 0.0
    assert forward.worst_error == 75.0 and forward.unit == "cm"


def test_turn_deviation_is_the_wrapped_heading_error_in_degrees():
    left = ControllerTarget("turn_left", math.pi / 2)
    assert left.unit == "deg" and left.worst_error == pytest.approx(90.0)
    assert left.delta_d(0.1, 0.0, math.pi / 2 + math.radians(3)) == pytest.approx(3.0)
    assert left.delta_d(0.0, 0.0, math.pi / 2 - 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
    right = ControllerTarget("turn_right", math.pi / 2)
    assert right.delta_d(0.0, 0.0, math.pi / 2) == pytest.approx(180.0)
    assert right.fitness_spec(20.0).worst_score == pytest.approx(110.0)


def test_generation_statistics_average_the_completed_tries():
    evaluations = [evaluate_tries([ok(1.0, 4.0), ok(3.0, 6.0)], WALK),
                   evaluate_tries([fallen(), ok(2.0, 5.0, moved=True)], WALK),
                   evaluate_tries([ok(75.0, 1.0, moved=False)], WALK)]
    stats = generation_stats(3, evaluations, population_best=10.0)
    assert stats.generation == 3 and stats.evaluated == 3
    assert stats.best_fitness == pytest.approx(14.0)
    assert stats.mean_fitness == pytest.approx((14.0 + 102.0 + 76.0) / 3)
    assert stats.mean_time_s == pytest.approx((4 + 6 + 5 + 1) / 4)
    assert stats.mean_precision == pytest.approx((1 + 3 + 2 + 75) / 4)
    assert (stats.moving, stats.stable, stats.population_best) == (2, 2, 10.0)
    none_done = generation_stats(0, [evaluate_tries([fallen()], WALK)], 95.0)
    assert math.isnan(none_done.mean_time_s) and none_done.stable == 0
