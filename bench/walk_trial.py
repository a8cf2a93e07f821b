#!/usr/bin/env python3
"""One 75 cm Walk Forward trial in process vs. over the ROS graph, and a spread over random genomes.

Part 1 (side by side in one run): rounds alternate the in-process trial (nao_evo.inprocess_trial.run_trial:
world core + WalkController, no ROS) and the same trial over ROS (nao_sim_node + ak_motion as real
processes in lock-step, camera off, one RosTrialClient try measured from ground truth). Medians, the
ratio of each round and their median (target <= 1.3). While the in-process trial runs, the stack is frozen (sim in `realtime`
mode, both processes SIGSTOPped) so that an idle lock-step spinning at full speed does not steal the
CPU from it; it is back in `lockstep` THAW_SETTLE_S before each ROS try. Lock-step timeouts per ROS try are read from
the sim's /diagnostics. Then the world step and the controller tick of one in-process walk are timed
apart, for a per-tick comparison.

Part 2: N genomes drawn uniformly from Table 1's box (GenomeSpace.from_table().sample, one seeded
numpy Generator) walk 0.75 m forward in process; fractions fallen / timed out / finished, quantiles of
time and error of the finished ones, the default's, and how many random genomes beat the default
(less time and less error, or a lower Formula 1 value error_cm + time_s). Uniform genomes nearly all
fall, so M mutants of the default set (the GA's own mutation operator, same Generator) follow, with
the same statistics.

    python bench/walk_trial.py [--rounds 15] [--genomes 200] [--mutants 100] [--seed 0] [--floor carpet]
"""
from __future__ import annotations

import argparse
import os
import signal
import statistics
import sys
import time
from pathlib import Path

import bench_env  # (source tree on the path, isolated ROS graph; before rclpy)

import numpy as np  # noqa: E402

from ak_motion.default_genome import default_genome  # noqa: E402
from nao_evo.genome_space import GenomeSpace  # noqa: E402
from nao_evo.inprocess_trial import run_trial  # noqa: E402
from nao_evo.operators import mutate  # noqa: E402

PRIMITIVE, TARGET = "walk_forward", 0.75
NS = "/b0"
# A precaution: in a throwaway A/B (8 rounds) the first ROS try straight after a thaw looked slow (median
# ratio 1.50 against 1.22 for the next try; with 1 s of lock-step after the thaw, 1.00 against 1.12),
# differences of the size of this host's noise. A freeze is this bench's own doing (worker stacks never
# stop), so the counted try starts THAW_SETTLE_S after the thaw.
THAW_SETTLE_S = 1.0
TICK_S = 0.02


def _load() -> str:
    return " ".join(f"{v:.2f}" for v in os.getloadavg())


# ------------------------------------------------------------------------------------------ part 1
class RosStack:
    """sim + ak_motion processes, a client node, the sim's diagnostics."""

    def __init__(self, floor: str, settle_s: float):
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.executors import SingleThreadedExecutor
        from nao_evo.ros_trial import RosTrialClient
        from ros_processes import spin_executor_until, start_walk_stack

        self._spin = spin_executor_until
        rclpy.init()
        self.sim, self.motion = start_walk_stack(Path(bench_env.TMP), NS, sim_params={"floor": floor, "report_period": 0.5})
        self.node = rclpy.create_node("walk_trial_bench")
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self.diags: list[dict] = []
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, 10)
        kwargs = {} if settle_s is None else {"settle_s": settle_s}
        self.client = RosTrialClient(self.node, self.executor, NS, measure="ground_truth", **kwargs)
        self.settle_s = self.client.settle_ns * 1e-9
        self.measure_delay_s = self.client.measure_delay_ns * 1e-9
        self.client.wait_ready(60.0)
        self.lockstep_timeout = self._get_sim_param("lockstep_timeout")

    def _on_diag(self, msg) -> None:
        for status in msg.status:
            if status.name.startswith(f"{NS}/nao_sim"):
                self.diags.append({kv.key: kv.value for kv in status.values})

    def _call(self, srv_type, name, request):
        client = self.node.create_client(srv_type, name)
        try:
            if not client.wait_for_service(timeout_sec=20.0):
                raise RuntimeError(f"no service {name}")
            future = client.call_async(request)
            if not self._spin(self.executor, future.done, 20.0):
                raise RuntimeError(f"no answer from {name}")
            return future.result()
        finally:
            self.node.destroy_client(client)

    def _get_sim_param(self, name: str):
        from rcl_interfaces.srv import GetParameters
        v = self._call(GetParameters, f"{NS}/nao_sim/get_parameters", GetParameters.Request(names=[name])).values[0]
        return v.double_value

    def set_mode(self, mode: str) -> None:
        from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
        from rcl_interfaces.srv import SetParameters
        value = ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=mode)
        res = self._call(SetParameters, f"{NS}/nao_sim/set_parameters",
                         SetParameters.Request(parameters=[Parameter(name="mode", value=value)]))
        if not res.results[0].successful:
            raise RuntimeError(f"mode {mode} refused: {res.results[0].reason}")

    def freeze(self, frozen: bool) -> None:
        """SIGSTOP/SIGCONT the two node processes (ours, by pid): a frozen stack takes no CPU at all."""
        for proc in (self.sim, self.motion):
            if proc.alive():
                os.kill(proc.proc.pid, signal.SIGSTOP if frozen else signal.SIGCONT)

    def fresh_diag(self) -> dict:
        """The first sim diagnostics published after now."""
        n = len(self.diags)
        if not self._spin(self.executor, lambda: len(self.diags) > n, 10.0):
            raise RuntimeError("no /diagnostics from the sim")
        return self.diags[-1]

    def run_try(self, genome: dict):
        before = int(self.fresh_diag()["lockstep_timeouts"])
        wall0 = time.perf_counter()
        out = self.client.run_try(genome, PRIMITIVE, TARGET, try_seed=-1, timeout_s=120.0)
        wall = time.perf_counter() - wall0
        timeouts = int(self.fresh_diag()["lockstep_timeouts"]) - before
        return out, wall, timeouts

    def close(self) -> None:
        import rclpy
        try:
            self.executor.remove_node(self.node)
            self.node.destroy_node()
            rclpy.shutdown()
        finally:
            for proc in (self.motion, self.sim):
                if proc.alive():
                    os.kill(proc.proc.pid, signal.SIGCONT)
                proc.stop()


def inprocess_breakdown(genome: dict, floor: str) -> tuple[dict, int]:
    """One in-process walk as run_trial does it, each part timed apart: ms per tick of each part."""
    from ak_motion.walk_controller import DONE, WalkController
    from nao_evo.inprocess_trial import _world
    world = _world(floor, None)
    world.reset(seed=0)
    controller = WalkController(genome, timeout_s=20.0, control_dt=world.control_dt)
    controller.tick(world.sensors())
    controller.command(PRIMITIVE, TARGET)
    acc = {"world step": 0.0, "sensors": 0.0, "controller": 0.0, "ground truth": 0.0}
    ticks = 0
    while controller.status.state != DONE and world.time < 25.0:
        a = time.perf_counter()
        sensors = world.sensors()
        b = time.perf_counter()
        command = controller.tick(sensors)
        c = time.perf_counter()
        world.step()
        world.set_command(command.positions, command.stiffness)
        d = time.perf_counter()
        world.ground_truth()
        e = time.perf_counter()
        acc["sensors"] += b - a
        acc["controller"] += c - b
        acc["world step"] += d - c
        acc["ground truth"] += e - d
        ticks += 1
    return {k: 1e3 * v / ticks for k, v in acc.items()}, ticks


def part1(args, genome: dict) -> None:
    print(f"== part 1: one {TARGET:.2f} m {PRIMITIVE} trial on {args.floor}, default set, "
          f"{args.rounds} rounds (+1 warm-up), load average at start {_load()}", flush=True)
    stack = RosStack(args.floor, args.settle)
    inproc, ros, ros_timeouts, elapsed = [], [], [], []
    try:
        print(f"ROS stack ready: nao_sim_node (lock-step, lockstep_timeout {stack.lockstep_timeout:g} s, camera off) "
              f"+ ak_motion in {NS}; RosTrialClient settle {stack.settle_s:g} s, measure delay {stack.measure_delay_s:g} s, "
              f"measure ground_truth", flush=True)
        for r in range(args.rounds + 1):
            label = "warm-up" if r == 0 else f"round {r}"
            stack.set_mode("realtime")       # no lock-step wait to time out while frozen
            stack.freeze(True)
            try:
                res = run_trial(genome, PRIMITIVE, TARGET, floor=args.floor, seed=0)
            finally:
                stack.freeze(False)
            stack.set_mode("lockstep")
            time.sleep(THAW_SETTLE_S)
            out, wall, timeouts = stack.run_try(genome)
            fwd = out.travel.forward if out.travel is not None else float("nan")
            print(f"{label:8s} in-process {res.wall_time:6.2f} s wall ({res.status}, reached {res.reached:.4f} m, "
                  f"{res.sim_time:.2f} s sim) | ROS {wall:6.2f} s wall ({out.state}, reached {fwd:.4f} m, "
                  f"~{stack.settle_s + out.elapsed_s + stack.measure_delay_s:.2f} s sim, "
                  f"{timeouts} lock-step timeouts)", flush=True)
            if r:
                inproc.append(res.wall_time)
                ros.append(wall)
                ros_timeouts.append(timeouts)
                elapsed.append(out.elapsed_s)
    finally:
        stack.close()
    sim_ros = stack.settle_s + statistics.median(elapsed) + stack.measure_delay_s
    parts, ticks = inprocess_breakdown(genome, args.floor)
    m_in, m_ros = statistics.median(inproc), statistics.median(ros)
    print(f"in-process trial wall time, median of {len(inproc)}: {m_in:.2f} s  (all: "
          f"{', '.join(f'{v:.2f}' for v in inproc)})")
    print(f"ROS-graph trial wall time,  median of {len(ros)}: {m_ros:.2f} s  (all: {', '.join(f'{v:.2f}' for v in ros)})")
    # Host speed drifts between rounds (seen: the same in-process trial 1.03-1.91 s in one session); the
    # two trials of a round run seconds apart, so the median of the per-round ratios is the steadier estimate.
    per_round = [r / i for r, i in zip(ros, inproc)]
    print(f"per-round ratios ROS / in-process: {', '.join(f'{v:.2f}' for v in per_round)}")
    print(f"ratio ROS / in-process (target <= 1.3): {statistics.median(per_round):.2f} (median of the per-round "
          f"ratios; ratio of the medians {m_ros / m_in:.2f})")
    print(f"lock-step timeouts during the counted ROS tries: {sum(ros_timeouts)} "
          f"(each ~{stack.lockstep_timeout:g} s of wall time)")
    fixed = [w - t * stack.lockstep_timeout for w, t in zip(ros, ros_timeouts)]
    print(f"ROS wall minus the timeouts' wait, median: {statistics.median(fixed):.2f} s -> ratio "
          f"{statistics.median(fixed) / m_in:.2f}")
    per_tick_in = 1e3 * m_in / (res.sim_time / TICK_S)
    per_tick_ros = 1e3 * statistics.median(fixed) / (sim_ros / TICK_S)
    print(f"per simulated tick: in-process {per_tick_in:.2f} ms (timed apart over {ticks} ticks: "
          f"{', '.join(f'{k} {v:.2f} ms' for k, v in parts.items())}), ROS {per_tick_ros:.2f} ms without timeouts "
          f"(the ROS try simulates {stack.settle_s:g} s settle + walk + {stack.measure_delay_s:g} s measure delay: ~{sim_ros:.1f} s "
          f"vs {res.sim_time:.1f} s)")
    print(f"load average at the end of part 1: {_load()}", flush=True)


# ------------------------------------------------------------------------------------------ part 2
def _quantiles(values, qs=(0.0, 0.1, 0.25, 0.5, 0.75, 0.9, 1.0)) -> str:
    if not values:
        return "none"
    q = np.quantile(np.asarray(values), qs)
    return "  ".join(f"q{int(p * 100)}={v:.2f}" for p, v in zip(qs, q))


def spread(label: str, genomes, args, d) -> None:
    """Walk each genome in process; print outcome fractions, quantiles and the comparison with the default d."""
    d_f1 = d.delta_d + d.time_to_finish
    fell = timed_out = finished = errors = still = dominate = lower_f1 = 0
    times, errs, f1s, better = [], [], [], []
    wall0 = time.perf_counter()
    n = 0
    for k, g in enumerate(genomes):
        n += 1
        try:
            r = run_trial(g, PRIMITIVE, TARGET, floor=args.floor, seed=0, timeout_s=args.timeout)
        except Exception as exc:   # a genome the engine refuses: counted, named
            errors += 1
            print(f"{label} #{k}: {type(exc).__name__}: {exc}")
            continue
        if r.fell:
            fell += 1
        elif r.timed_out:
            timed_out += 1
        else:
            finished += 1
            f1 = r.delta_d + r.time_to_finish
            times.append(r.time_to_finish)
            errs.append(r.delta_d)
            f1s.append(f1)
            still += not r.moved
            if r.time_to_finish < d.time_to_finish and r.delta_d < d.delta_d:
                dominate += 1
            if f1 < d_f1:
                lower_f1 += 1
                better.append((f1, k, r.time_to_finish, r.delta_d))
        if (k + 1) % 50 == 0:
            print(f"  ... {k + 1} genomes, {time.perf_counter() - wall0:.0f} s wall", flush=True)
    wall = time.perf_counter() - wall0
    print(f"{label}: fallen {fell}/{n} = {fell / n:.1%}; timed out {timed_out}/{n} = {timed_out / n:.1%}; "
          f"finished {finished}/{n} = {finished / n:.1%}" + (f"; refused {errors}" if errors else ""))
    print(f"{label}: finished without moving (< 2 cm): {still}")
    print(f"{label}: time [s] of the finished:   {_quantiles(times)}")
    print(f"{label}: error [cm] of the finished: {_quantiles(errs)}")
    print(f"{label}: Formula 1 (error_cm + time_s) of the finished: {_quantiles(f1s)}")
    print(f"{label}: better than the default (time {d.time_to_finish:.2f} s, error {d.delta_d:.2f} cm, "
          f"Formula 1 {d_f1:.2f}): {dominate} with less time and less error; {lower_f1} with a lower Formula 1")
    for f1, k, t, e in sorted(better)[:5]:
        print(f"  {label} #{k}: Formula 1 {f1:.2f} = {e:.2f} cm + {t:.2f} s")
    print(f"{label}: wall time {wall:.0f} s ({wall / max(n, 1):.2f} s per genome), load average {_load()}", flush=True)


def part2(args, genome: dict) -> None:
    space = GenomeSpace.from_table()
    rng = np.random.default_rng(args.seed)
    d = run_trial(genome, PRIMITIVE, TARGET, floor=args.floor, seed=0, timeout_s=args.timeout)
    print(f"\n== part 2: {TARGET:.2f} m {PRIMITIVE} on {args.floor}, in process, no variation, timeout "
          f"{args.timeout:g} s; one numpy Generator, seed {args.seed}")
    print(f"default set: {d.status}, time {d.time_to_finish:.2f} s, error {d.delta_d:.2f} cm, "
          f"Formula 1 value {d.delta_d + d.time_to_finish:.2f}", flush=True)
    if args.genomes:
        print(f"-- {args.genomes} genomes drawn uniformly from Table 1's ranges (GenomeSpace.sample)", flush=True)
        spread("uniform", (space.to_dict(space.sample(rng)) for _ in range(args.genomes)), args, d)
    if args.mutants:
        print(f"-- {args.mutants} mutants of the default set (nao_evo.operators.mutate, Algorithm 3: each locus "
              f"with probability {args.locus_probability:g}, uniform within +-{args.phi:g} of its span)", flush=True)
        base = space.to_vector(genome)
        spread("mutants", (space.to_dict(mutate(base, space, rng, args.locus_probability, args.phi))
                           for _ in range(args.mutants)), args, d)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=15, help="timed rounds of part 1 (after one warm-up)")
    parser.add_argument("--genomes", type=int, default=200, help="uniform random genomes in part 2 (0 skips them)")
    parser.add_argument("--mutants", type=int, default=100,
                        help="mutants of the default set in part 2, after the uniform ones (0 skips them)")
    parser.add_argument("--phi", type=float, default=0.1, help="mutation neighbourhood (share of each span)")
    parser.add_argument("--locus-probability", type=float, default=0.25, help="per-locus mutation probability")
    parser.add_argument("--seed", type=int, default=0, help="seed of the numpy Generator that draws the genomes")
    parser.add_argument("--floor", default="carpet")
    parser.add_argument("--timeout", type=float, default=20.0, help="walk timeout [s sim] in part 2")
    parser.add_argument("--settle", type=float, default=None,
                        help="RosTrialClient settle_s: sim seconds between the reset and the walk's start "
                             "(default: the client's)")
    parser.add_argument("--skip-ros", action="store_true", help="only part 2")
    args = parser.parse_args()
    if args.rounds < 1 or args.genomes < 0 or args.mutants < 0:
        parser.error("--rounds must be >= 1, --genomes and --mutants >= 0")
    genome = default_genome()
    if not args.skip_ros:
        part1(args, genome)
    if args.genomes or args.mutants:
        part2(args, genome)
    return 0


if __name__ == "__main__":
    sys.exit(main())
