"""One worker stack as OS processes: nao_sim_node + ak_motion + ak_vision in their own namespace and clock.

Each node runs in its own process (`python -m <module>` of this interpreter, so the source tree and an
installed package behave alike). Children get SIGTERM when the orchestrator dies, even by SIGKILL
(Linux PR_SET_PDEATHSIG, set by a small trampoline before the node starts), so no simulator is left
running headless.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

MODULES = {"nao_sim_node": "nao_sim_node.node", "ak_motion": "ak_motion.node", "ak_vision": "ak_vision.node"}
# The child asks the kernel for SIGTERM when its parent dies (PR_SET_PDEATHSIG = 1, kept across exec),
# checks the parent is still there, then becomes the node. A trampoline process, not preexec_fn: the
# orchestrator starts stacks from several threads, where code between fork and exec may deadlock.
_TRAMPOLINE = (
    "import ctypes, os, signal, sys\n"
    "try:\n"
    "    ctypes.CDLL('libc.so.6', use_errno=True).prctl(1, signal.SIGTERM)\n"
    "except OSError:\n"
    "    pass  # not Linux: the node then outlives a SIGKILLed orchestrator\n"
    "if os.getppid() != int(sys.argv[1]):\n"
    "    sys.exit(1)\n"
    "os.execv(sys.executable, [sys.executable] + sys.argv[2:])\n")


# Per-tick /clock and ground_truth cost the lock-step ~0.1-0.3 ms a tick each with a subscriber: no node
# of a stack needs them faster (ak_motion and ak_vision time by message stamps; a try's ground-truth
# measurement takes one pose before the walk and one after it).
STACK_SIM_RATES = {"clock_rate": 10.0, "ground_truth_rate": 10.0}


@dataclass
class StackConfig:
    floor: str = "carpet"
    # A try needs two images: after the reset and at the walk's end + measure delay. With camera_shots the
    # sim renders just those (`camera_on_reset`, and `camera_shot_ns` asked for by the try); camera_rate
    # adds periodic images (Hz of sim time; 0 = none). 320 x 240 renders in ~15 ms (640 x 480: ~60 ms).
    # The orchestrator's defaults are these.
    camera_rate: float = 0.0
    camera_width: int = 320
    camera_height: int = 240
    camera_shots: bool = True
    sim_params: dict = field(default_factory=dict)
    motion_params_file: str | None = None


class WorkerStack:
    """The three processes of namespace `/<name>`; start(), alive(), stop(), restart()."""

    def __init__(self, name: str, config: StackConfig, log_dir: str | os.PathLike):
        self.name = name
        self.namespace = f"/{name}"
        self.config = config
        self.log_dir = Path(log_dir)
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self.procs: dict[str, subprocess.Popen] = {}
        self.starts = 0

    def _command(self, node: str) -> list[str]:
        c = self.config
        cmd = [sys.executable, "-c", _TRAMPOLINE, str(os.getpid()), "-m", MODULES[node], "--ros-args",
               "-r", f"__ns:={self.namespace}",
               "-r", f"/clock:={self.namespace}/clock"]
        if node == "nao_sim_node":
            # A slow answer (a loaded machine, a new genome's preview gains) is waited for; a dead
            # controller is noticed by the orchestrator's process check long before 5 s.
            params = {"floor": c.floor, "mode": "lockstep", "lockstep_timeout": 5.0, "camera_rate": c.camera_rate,
                      "camera_on_reset": c.camera_shots,
                      "camera_width": c.camera_width, "camera_height": c.camera_height, "report_period": 30.0,
                      **STACK_SIM_RATES, **c.sim_params}
        else:
            params = {"use_sim_time": True}
            if node == "ak_motion" and c.motion_params_file:
                cmd += ["--params-file", str(c.motion_params_file)]
        for key, value in params.items():
            text = ("true" if value else "false") if isinstance(value, bool) else str(value)
            cmd += ["-p", f"{key}:={text}"]
        return cmd

    def start(self) -> None:
        self.starts += 1
        for node in MODULES:
            log = open(self.log_dir / f"{self.name}_{node}.log", "a")
            log.write(f"\n==== start {self.starts} at {time.strftime('%H:%M:%S')} ====\n")
            log.flush()
            self.procs[node] = subprocess.Popen(self._command(node), stdout=log, stderr=subprocess.STDOUT,
                                                stdin=subprocess.DEVNULL, env=dict(os.environ))
            log.close()  # the child holds its own descriptor

    def dead(self) -> list[str]:
        """Names of nodes whose process has ended."""
        return [node for node, proc in self.procs.items() if proc.poll() is not None]

    def pid(self, node: str) -> int:
        return self.procs[node].pid

    def stop(self, timeout_s: float = 5.0) -> None:
        for proc in self.procs.values():
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
        deadline = time.monotonic() + timeout_s
        for proc in self.procs.values():
            try:
                proc.wait(max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(5.0)
        self.procs.clear()

    def restart(self) -> None:
        self.stop()
        self.start()
