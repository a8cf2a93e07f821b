"""LIPM ZMP preview control (Kajita 2003) gains and tracking."""
import numpy as np
import pytest

from ak_motion.preview_control import PreviewController, preview_gains


def test_gains_match_the_facts_sheet_values():
    g = preview_gains(0.02, 0.26)
    assert g.G_i == pytest.approx(526.7, abs=0.1)
    assert g.G_x == pytest.approx([9663, 1869, 54.2], rel=1e-3)
    assert g.G_d[0] == pytest.approx(-g.G_i)
    assert g.horizon == 50                           # 1.0 s preview at 20 ms
    assert abs(g.G_d[-1]) < 0.01 * abs(g.G_d[0])     # the preview has decayed by its end


def test_gains_are_cached_per_dt_and_height():
    assert preview_gains(0.02, 0.26) is preview_gains(0.02, 0.2601)   # rounded to 1 mm
    assert preview_gains(0.02, 0.26) is not preview_gains(0.01, 0.26)


def test_tracks_a_zmp_step_within_a_few_mm():
    g = preview_gains(0.02, 0.26)
    n = 200
    ref = np.zeros(n + g.horizon + 1)
    ref[100:] = 0.05
    pc = PreviewController(g, 0.0)
    zmp = []
    for k in range(n):
        pc.step(ref[k], ref[k + 1:k + 1 + g.horizon])
        zmp.append(pc.zmp)
    err = np.abs(np.array(zmp) - ref[1:n + 1])
    away_from_step = np.r_[err[:96], err[104:]]
    assert away_from_step.max() < 0.002             # 2 mm, except the 4 ticks around the jump
    assert err[150:].max() < 1e-5
    assert pc.com == pytest.approx(0.05, abs=1e-4)


def test_rejects_bad_arguments():
    with pytest.raises(ValueError, match="dt"):
        preview_gains(0.0, 0.26)
    with pytest.raises(ValueError, match="z_c"):
        preview_gains(0.02, -1.0)
    pc = PreviewController(preview_gains(0.02, 0.26), 0.0)
    with pytest.raises(ValueError, match="50 samples"):
        pc.step(0.0, np.zeros(3))
