"""Per-image time of MarkerPoseEstimator.estimate() at 640 x 480, and its share of a 20 ms control period.

Images: synthetic hat renders (clean and with 8/255 noise) at random poses, and, if the world core is
importable, the world's own TinyRenderer images of the robot. Rendering is not timed.
Run: OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python bench/vision_speed.py [--repeats N]
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from ak_vision.camera_model import CameraPose, lab_camera_intrinsics  # noqa: E402
from ak_vision.markers import MarkerGeometry  # noqa: E402
from ak_vision.pose_estimator import MarkerPoseEstimator  # noqa: E402
from ak_vision.synthetic_scene import HatPose, render_hat  # noqa: E402

CONTROL_PERIOD = 0.020


def _synthetic_images(estimator: MarkerPoseEstimator, n: int, noise: float, rng: np.random.Generator) -> list:
    g = estimator.geometry
    return [render_hat(estimator.camera, HatPose(rng.uniform(-0.3, 0.8), rng.uniform(-0.5, 0.5),
                                                 rng.uniform(-math.pi, math.pi), g.marker_height,
                                                 pitch=g.hat_pitch), g, noise_sigma=noise, rng=rng)
            for _ in range(n)]


def _world_images(n: int, rng: np.random.Generator) -> list:
    try:
        from nao_sim_node.variation import TryVariation
        from nao_sim_node.world import NaoWorld
    except ImportError:
        return []
    images = []
    with NaoWorld(floor="carpet") as world:
        for _ in range(n):
            world.reset(variation=TryVariation(start_xy_jitter_m=(rng.uniform(-0.3, 0.8), rng.uniform(-0.5, 0.5)),
                                               start_yaw_jitter_rad=rng.uniform(-math.pi, math.pi)))
            images.append(world.render_camera())
    return images


def _time(estimator: MarkerPoseEstimator, images: list, repeats: int) -> np.ndarray:
    estimator.estimate(images[0])  # warm-up
    times = []
    for _ in range(repeats):
        for img in images:
            t = time.perf_counter()
            estimator.estimate(img)
            times.append(time.perf_counter() - t)
    return np.array(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="passes over each image set")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    estimator = MarkerPoseEstimator(lab_camera_intrinsics(), CameraPose(), MarkerGeometry())
    sets = {"synthetic clean": _synthetic_images(estimator, 20, 0.0, rng),
            "synthetic noise 8/255": _synthetic_images(estimator, 20, 8 / 255, rng),
            "world TinyRenderer": _world_images(20, rng)}
    print(f"estimate() per 640x480 image, single thread, {args.repeats} passes")
    print(f"{'images':24s} {'n':>5s} {'median ms':>10s} {'p95 ms':>8s} {'max ms':>8s} {'median / 20 ms':>15s}")
    for name, images in sets.items():
        if not images:
            print(f"{name:24s} (world core not importable: skipped)")
            continue
        t = _time(estimator, images, args.repeats) * 1e3
        med, p95 = np.median(t), np.percentile(t, 95)
        print(f"{name:24s} {t.size:5d} {med:10.2f} {p95:8.2f} {t.max():8.2f} {med / (CONTROL_PERIOD * 1e3):14.1%}")


if __name__ == "__main__":
    main()
