"""Service round trips on a lock-stepping stack (sim + ak_motion, real processes): sim `reset` and
ak_motion `~/reset`, each called N times from a client node; median, min and max in ms.

    python bench/service_latency.py [--calls 30]
"""
from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import bench_env  # noqa: F401  (source tree on the path, isolated ROS graph)

import rclpy  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from std_srvs.srv import Trigger  # noqa: E402

from ros_processes import spin_executor_until, start_walk_stack  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=30)
    args = parser.parse_args()
    rclpy.init()
    sim, motion = start_walk_stack(Path(tempfile.mkdtemp(prefix="service_latency_")), "/s0")
    node = rclpy.create_node("service_latency_bench")
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        for name in ("/s0/reset", "/s0/ak_motion/reset"):
            client = node.create_client(Trigger, name)
            if not client.wait_for_service(timeout_sec=30.0):
                raise RuntimeError(f"no service {name}")
            time.sleep(2.0)   # discovery settles, the lock-step runs
            ms = []
            for _ in range(args.calls):
                start = time.perf_counter()
                future = client.call_async(Trigger.Request())
                if not spin_executor_until(executor, future.done, 10.0):
                    raise RuntimeError(f"no answer from {name}")
                ms.append(1e3 * (time.perf_counter() - start))
                time.sleep(0.05)
            print(f"{name:22s} round trip: median {statistics.median(ms):6.1f} ms, min {min(ms):6.1f}, "
                  f"max {max(ms):6.1f} ({args.calls} calls)")
    finally:
        node.destroy_node()
        rclpy.shutdown()
        motion.stop()
        sim.stop()


if __name__ == "__main__":
    main()
