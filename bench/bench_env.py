"""Imported first by every bench script: the source tree on sys.path and an isolated ROS graph.

Like the tests (test/conftest.py): its own DDS domain, discovery on localhost only, rclpy's logs in
a temporary directory, one numeric thread per process; child processes inherit all of it.
"""
import os
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(REPO), str(REPO / "test")]
TMP = tempfile.mkdtemp(prefix="nao_evo_bench_")
os.environ.setdefault("ROS_DOMAIN_ID", str(150 + os.getpid() % 50))
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ.setdefault("ROS_HOME", TMP)
os.environ.setdefault("ROS_LOG_DIR", os.path.join(TMP, "log"))
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")]))
