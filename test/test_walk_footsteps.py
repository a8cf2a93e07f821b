"""Footstep planner: step counts, bounds and timing per primitive."""
import math

import pytest

from ak_motion.default_genome import default_genome
from ak_motion.footsteps import (END_DOUBLE_SUPPORT, FOOT_SEPARATION, MAX_TURN_PER_STEP,
                                 START_DOUBLE_SUPPORT, PlanError, plan, planned_duration,
                                 rotate_remaining, step_count)


@pytest.fixture
def genome():
    g = dict(default_genome())
    g.update(MaxStepLength=0.04, MaxSideStepLength=0.03, MaxTurnAngle=0.3, SampleRate=25)
    return g


def test_forward_equal_steps_within_max_then_closing_step(genome):
    p = plan(genome, "walk_forward", 0.75)
    assert len(p.steps) == 19 + 1                       # ceil(0.75 / 0.04) = 19, plus closing
    for prev, step in zip(p.steps, p.steps[1:]):
        assert step.swing_side == -prev.swing_side      # alternating feet
    for step in p.steps:
        lead = step.swing_to.x - step.support.x
        assert abs(lead) <= 0.04 + 1e-12
        assert step.swing_to.y == pytest.approx(step.swing_side * FOOT_SEPARATION / 2)
    assert p.steps[0].swing_side == 1
    assert p.end_left.x == pytest.approx(0.75) and p.end_right.x == pytest.approx(0.75)


def test_backward_mirrors_forward(genome):
    p = plan(genome, "walk_backward", 0.3)
    assert len(p.steps) == 8 + 1
    assert p.end_left.x == pytest.approx(-0.3) and p.end_right.x == pytest.approx(-0.3)
    assert p.forward_step == pytest.approx(-0.3 / 8)


@pytest.mark.parametrize("primitive,sign", [("walk_left", 1), ("walk_right", -1)])
def test_sideways_pairs_lead_with_the_outer_foot(genome, primitive, sign):
    p = plan(genome, primitive, 0.3)
    assert len(p.steps) == 2 * 10
    assert p.steps[0].swing_side == sign
    for step in p.steps:
        assert abs(step.swing_to.y - step.swing_from.y) <= 0.03 + 1e-12
        gap = (step.swing_to.y - step.support.y) * step.swing_side
        assert gap >= FOOT_SEPARATION - 1e-12           # feet never closer than StandInit
    mid = 0.5 * (p.end_left.y + p.end_right.y)
    assert mid == pytest.approx(sign * 0.3)


@pytest.mark.parametrize("primitive,sign", [("turn_left", 1), ("turn_right", -1)])
def test_turns_open_and_close_about_the_midpoint(genome, primitive, sign):
    p = plan(genome, primitive, math.pi / 2)
    assert len(p.steps) == 2 * 6                        # ceil(1.571 / 0.3) = 6 pairs
    assert p.steps[0].swing_side == sign
    for step in p.steps:
        assert abs(step.swing_to.yaw - step.swing_from.yaw) <= 0.3 + 1e-12
    assert p.end_left.yaw == pytest.approx(sign * math.pi / 2)
    assert p.end_right.yaw == pytest.approx(sign * math.pi / 2)
    assert math.hypot(0.5 * (p.end_left.x + p.end_right.x), 0.5 * (p.end_left.y + p.end_right.y)) < 1e-12


def test_turn_per_step_is_capped_at_the_hip_reach(genome):
    genome["MaxTurnAngle"] = 1.0
    assert step_count(genome, "turn_left", math.pi / 2) == 2 * math.ceil(math.pi / 2 / MAX_TURN_PER_STEP)


def test_timing_and_planned_duration(genome):
    p = plan(genome, "walk_forward", 0.75)
    assert p.step_period == pytest.approx(25 * 0.02)
    assert p.single_support + p.double_support == pytest.approx(p.step_period)
    expected = START_DOUBLE_SUPPORT + 20 * 0.5 + END_DOUBLE_SUPPORT
    assert planned_duration(genome, "walk_forward", 0.75) == pytest.approx(expected)
    assert p.duration == pytest.approx(expected)
    genome["MaxStepLength"] = 0.001                      # dead by construction at a 20 s timeout
    assert planned_duration(genome, "walk_forward", 0.75) > 300.0


def test_bad_primitive_and_target_are_refused(genome):
    with pytest.raises(PlanError, match="walk_forward, walk_backward"):
        plan(genome, "moonwalk", 0.5)
    with pytest.raises(PlanError, match="target"):
        plan(genome, "walk_left", -0.1)
    with pytest.raises(PlanError, match="target"):
        plan(genome, "turn_left", 10.0)
    genome["SampleRate"] = 17
    with pytest.raises(ValueError, match="SampleRate"):
        planned_duration(genome, "walk_forward", 0.75)


def test_rotate_remaining_keeps_placed_feet_and_turns_the_rest(genome):
    p = plan(genome, "walk_forward", 0.4)
    q = rotate_remaining(p, 3, 0.05)
    assert q.steps[:3] == p.steps[:3]
    assert q.steps[3].swing_from == p.steps[3].swing_from and q.steps[3].support == p.steps[3].support
    assert q.end_left.yaw == pytest.approx(0.05) and q.end_right.yaw == pytest.approx(0.05)
    for prev, step in zip(q.steps, q.steps[1:]):        # chain stays consistent
        assert step.swing_from == (prev.support if step.swing_side != prev.swing_side else prev.swing_to)
