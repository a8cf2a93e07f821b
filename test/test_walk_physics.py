"""Short physics check: the default genome walks forward in PyBullet without falling."""
import math

import pytest

from ak_motion.default_genome import default_genome
from nao_evo.inprocess_trial import run_trial


def test_default_walk_forward_moves_forward_without_falling():
    r = run_trial(default_genome(), "walk_forward", 0.30, floor="parquet", seed=0)
    assert not r.fell and not r.timed_out and r.status == "done"
    assert r.moved
    assert r.reached == pytest.approx(0.30, abs=0.03)
    assert abs(r.final_pose[1]) < 0.03
    assert abs(r.heading_error) < math.radians(5)
    assert r.wall_time < 20.0


def test_default_turn_left_turns_left():
    r = run_trial(default_genome(), "turn_left", math.pi / 4, floor="carpet", seed=0)
    assert not r.fell and r.status == "done"
    assert r.reached == pytest.approx(math.pi / 4, abs=math.radians(10))
