#!/usr/bin/env python3
"""The default genome on every floor for all six primitives, in process (no ROS), with ground truth.

Prints per floor and primitive: reached distance/angle, error to the target, heading error, sim time,
fell/timeout, and the wall time of one 75 cm Walk Forward trial. Targets are the acceptance's:
0.75 m forward, 0.30 m backward/sideways, 90 deg turns.

Run: OMP_NUM_THREADS=1 python bench/walk_inprocess.py [--floors carpet,parquet] [--primitives walk_forward]
"""
from __future__ import annotations

import argparse
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from ak_motion.default_genome import load_genome           # noqa: E402
from nao_evo.inprocess_trial import run_trial             # noqa: E402
from nao_sim_node.floors import FLOORS                    # noqa: E402

TARGETS = {"walk_forward": 0.75, "walk_backward": 0.30, "walk_left": 0.30, "walk_right": 0.30,
           "turn_left": math.pi / 2, "turn_right": math.pi / 2}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--floors", default=",".join(FLOORS))
    parser.add_argument("--primitives", default=",".join(TARGETS))
    parser.add_argument("--genome", default=None, help="ak_motion params YAML (default: the default set)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    genome = load_genome(args.genome)
    failures = 0
    print(f"{'floor':16s}{'primitive':14s}{'reached':>10s}{'error':>9s}{'heading':>9s}{'drift':>8s}"
          f"{'sim s':>7s}{'wall s':>7s}  status")
    for floor in args.floors.split(","):
        for primitive in args.primitives.split(","):
            r = run_trial(genome, primitive, TARGETS[primitive], floor=floor, seed=args.seed)
            if primitive.startswith("turn"):
                reached, error = f"{math.degrees(r.reached):.1f}deg", f"{abs(math.degrees(r.heading_error)):.1f}deg"
                heading, drift = "", f"{r.distance_error * 100:.1f}cm"
            else:
                reached, error = f"{r.reached:.3f}m", f"{r.distance_error * 100:.1f}cm"
                heading, drift = f"{math.degrees(r.heading_error):+.1f}deg", ""
            flag = "FELL" if r.fell else ("TIMEOUT" if r.timed_out else r.status)
            failures += r.fell or r.timed_out
            print(f"{floor:16s}{primitive:14s}{reached:>10s}{error:>9s}{heading:>9s}{drift:>8s}"
                  f"{r.time_to_finish:7.1f}{r.wall_time:7.2f}  {flag}", flush=True)
    r = run_trial(genome, "walk_forward", 0.75, floor="carpet", seed=args.seed)
    print(f"wall time of one 75 cm walk_forward trial (carpet, warm world): {r.wall_time:.2f} s "
          f"for {r.sim_time:.1f} s simulated")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
