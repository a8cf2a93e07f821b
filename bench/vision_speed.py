"""Per-image time of MarkerPoseEstimator.estimate() at 640 x 480, and its share of a 20 ms control period.

Images: synthetic hat renders (clean and with 8/255 noise) at random poses, and, if the world core is
importable, the world's own TinyRenderer images of the robot. Rendering is not timed.
If rclpy is importable, also the ak_vision node's path in process, on sensor_msgs/Image messages:
"msg -> numpy -> estimate" (ak_vision.node._rgb + estimate()) and "node callback" (AkVisionNode._on_image:
conversion, estimate, robot_pose + vision_status messages built and published, no subscriber).
DDS transport of the ~0.9 MB image is not in these figures (test/test_ak_vision_graph.py prints it).
Run: OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python bench/vision_speed.py [--repeats N] [--no-node]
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


def _time(call, inputs: list, repeats: int, warm_up_s: float = 0.0) -> np.ndarray:
    """Seconds per call(input), `repeats` passes over `inputs`, after one warm-up call (or warm_up_s of them)."""
    call(inputs[0])
    warm_until = time.monotonic() + warm_up_s
    while time.monotonic() < warm_until:
        for item in inputs:
            call(item)
    times = []
    for _ in range(repeats):
        for item in inputs:
            t = time.perf_counter()
            call(item)
            times.append(time.perf_counter() - t)
    return np.array(times)


def _image_msg(rgb: np.ndarray, stamp_s: int):
    from sensor_msgs.msg import Image
    msg = Image()
    msg.header.stamp.sec = stamp_s
    msg.header.frame_id = "lab_camera_optical"
    msg.height, msg.width = rgb.shape[:2]
    msg.encoding, msg.step = "rgb8", 3 * rgb.shape[1]
    msg.data = rgb.tobytes()
    return msg


def _time_msg_path(estimator: MarkerPoseEstimator, messages: list, repeats: int) -> np.ndarray:
    """ak_vision.node._rgb (message -> numpy) + estimate(), per message."""
    from ak_vision.node import _rgb
    estimator.estimate(_rgb(messages[0]))
    times = []
    for _ in range(repeats):
        for msg in messages:
            t = time.perf_counter()
            rgb = _rgb(msg)
            estimator.estimate(rgb)
            times.append(time.perf_counter() - t)
    return np.array(times)


def _time_node_callback(messages: list, repeats: int) -> np.ndarray:
    """AkVisionNode._on_image per message, the node built in this process (nothing subscribed)."""
    from ak_vision.node import AkVisionNode
    from nao_sim_node.ros_messages import camera_messages
    from nao_sim_node.lab_camera import LAB_CAMERA
    import rclpy
    rclpy.init(args=["--ros-args", "-r", "__ns:=/vision_bench", "--log-level", "warn"])
    node = AkVisionNode()
    try:
        _, info = camera_messages(LAB_CAMERA, messages[0].header.stamp)
        node._on_info(info)
        # Warm-up: a new DDS participant does its discovery work in the first second (measured: it
        # showed as 25-45 ms p95 on the first set timed right after node creation).
        return _time(node._on_image, messages, repeats, warm_up_s=1.5)
    finally:
        node.destroy_node()
        rclpy.shutdown()


def _row(name: str, t_s: np.ndarray) -> None:
    t = t_s * 1e3
    med, p95 = np.median(t), np.percentile(t, 95)
    period = CONTROL_PERIOD * 1e3
    print(f"{name:50s} {t.size:5d} {med:10.2f} {p95:8.2f} {t.max():8.2f} {med / period:14.1%} {p95 / period:11.1%}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="passes over each image set")
    parser.add_argument("--no-node", action="store_true", help="skip the in-process node path (rclpy)")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    estimator = MarkerPoseEstimator(lab_camera_intrinsics(), CameraPose(), MarkerGeometry())
    sets = {"synthetic clean": _synthetic_images(estimator, 20, 0.0, rng),
            "synthetic noise 8/255": _synthetic_images(estimator, 20, 8 / 255, rng),
            "world TinyRenderer": _world_images(20, rng)}
    print(f"per 640x480 image, single thread, {args.repeats} passes; shares of a 20 ms control period")
    print(f"{'path / images':50s} {'n':>5s} {'median ms':>10s} {'p95 ms':>8s} {'max ms':>8s} {'median / 20 ms':>15s} "
          f"{'p95 / 20 ms':>11s}")
    for name, images in sets.items():
        if not images:
            print(f"{'estimate() / ' + name:50s} (world core not importable: skipped)")
            continue
        _row(f"estimate() / {name}", _time(estimator.estimate, images, args.repeats))
    if args.no_node:
        return
    try:
        import rclpy  # noqa: F401
    except ImportError:
        print("node path: rclpy not importable: skipped")
        return
    for name, images in sets.items():
        if images:
            messages = [_image_msg(img, i + 1) for i, img in enumerate(images)]
            _row(f"msg -> numpy -> estimate / {name}", _time_msg_path(estimator, messages, args.repeats))
    for name, images in sets.items():
        if images:
            messages = [_image_msg(img, i + 1) for i, img in enumerate(images)]
            _row(f"node callback / {name}", _time_node_callback(messages, args.repeats))


if __name__ == "__main__":
    main()
