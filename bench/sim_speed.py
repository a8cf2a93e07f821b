"""Sim speed, side by side in one run: the raw world core vs. the sim node in lock-step over DDS.

Rounds alternate the two measurements so that host noise (large on shared 2-core machines) hits both
alike; each round gives a ratio, and their median is the result (the ratio of the medians is printed too). The lock-step partner is `hold_posture` in its own process, the
smallest real controller. Prints raw ticks/s, lock-step ticks/s, their ratio (target >= 0.8) and the
real-time factor of each.

    python bench/sim_speed.py [--rounds 3] [--seconds 6]
"""
from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import bench_env  # noqa: F401  (source tree on the path, isolated ROS graph)

import numpy as np  # noqa: E402

from nao_sim_node.joints import NUM_JOINTS, STAND_INIT_POSITIONS  # noqa: E402
from nao_sim_node.world import NaoWorld  # noqa: E402

CONTROL_DT = 0.02


def raw_ticks_per_second(world: NaoWorld, seconds: float) -> float:
    """The world core alone: command, step, read sensors, as the node's tick does, without ROS."""
    stiffness = np.ones(NUM_JOINTS)
    world.reset()
    ticks, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        world.set_command(STAND_INIT_POSITIONS, stiffness)
        world.step()
        world.sensors()
        ticks += 1
    return ticks / (time.perf_counter() - start)


def lockstep_ticks_per_second(seconds: float, log_dir: Path) -> float:
    """The sim node against hold_posture, both real processes; rate read from the node's diagnostics."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from ros_processes import NodeProcess, spin_until

    period = max(1.0, seconds / 3)
    sim = NodeProcess("nao_sim_node", log_dir=log_dir, params={
        "mode": "lockstep", "camera_rate": 0.0, "report_period": period})
    ctrl = NodeProcess("hold_posture", log_dir=log_dir)
    node = rclpy.create_node("sim_speed_bench")
    rates: list[float] = []

    def on_diag(msg: DiagnosticArray) -> None:
        for status in msg.status:
            values = {kv.key: kv.value for kv in status.values}
            if "ticks_per_wall_second" in values and int(values["lockstep_timeouts"]) == 0:
                rates.append(float(values["ticks_per_wall_second"]))
    node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 10)
    try:
        # The first report covers start-up and discovery: skip it, then average the next ones.
        spin_until(node, lambda: len(rates) >= 1, 60.0)
        first = len(rates)
        spin_until(node, lambda: len(rates) >= first + 3, seconds + 4 * period + 30.0)
        steady = rates[first:]
        if not steady:
            raise RuntimeError(f"no lock-step diagnostics; sim log:\n{sim.output()}")
        return statistics.median(steady)
    finally:
        node.destroy_node()
        ctrl.stop()
        sim.stop()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=6.0)
    args = parser.parse_args()
    import rclpy
    rclpy.init()
    log_dir = Path(tempfile.mkdtemp(prefix="sim_speed_"))
    world = NaoWorld()
    raw, ros = [], []
    for i in range(args.rounds):
        raw.append(raw_ticks_per_second(world, args.seconds))
        ros.append(lockstep_ticks_per_second(args.seconds, log_dir))
        print(f"round {i + 1}: raw world {raw[-1]:.0f} ticks/s, lock-step node {ros[-1]:.0f} ticks/s, "
              f"ratio {ros[-1] / raw[-1]:.2f}", flush=True)
    world.close()
    rclpy.shutdown()
    raw_m, ros_m = statistics.median(raw), statistics.median(ros)
    print(f"raw world core:        {raw_m:7.0f} ticks/s  (real-time factor {raw_m * CONTROL_DT:5.1f}, "
          f"{raw_m * world.substeps:.0f} physics steps/s)")
    print(f"sim node in lock-step: {ros_m:7.0f} ticks/s  (real-time factor {ros_m * CONTROL_DT:5.1f})")
    # Host speed drifts between rounds (seen: the raw rate 497-667 ticks/s in one run); a round's two
    # measurements are seconds apart, so the median of the per-round ratios is the steadier estimate.
    paired = statistics.median(r / w for r, w in zip(ros, raw))
    print(f"ratio lock-step / raw: {paired:7.2f}  (target >= 0.8; median of the per-round ratios; "
          f"ratio of the medians {ros_m / raw_m:.2f})")


if __name__ == "__main__":
    main()
