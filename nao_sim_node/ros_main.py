"""The one `main()` every nao_evo node shares: init, build, run, clean shutdown on Ctrl-C or SIGTERM.

rclpy's default signal handlers turn SIGINT and SIGTERM into a shutdown of the context; a node's loop
then ends (rclpy.ok() turns False, wait sets wake up), and a publish racing that shutdown raises
RCLError, which is not an error of the node.
"""
from __future__ import annotations

from typing import Callable

import rclpy
from rclpy._rclpy_pybind11 import RCLError
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor


class ConfigError(ValueError):
    """A start-up parameter the node cannot run with; the message lists the valid values."""


def run_node(make_node: Callable[[], object], args=None) -> int:
    """Build the node, hand it an executor, run its loop (node.run(executor)); exit code 2 on ConfigError."""
    rclpy.init(args=args)
    node = None
    try:
        node = make_node()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        node.run(executor)
    except ConfigError as exc:
        rclpy.logging.get_logger("nao_evo").fatal(f"refusing to start: {exc}")
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RCLError:
        if rclpy.ok():
            raise
    finally:
        if node is not None:
            close = getattr(node, "close", None)
            if close is not None:
                close()
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0
