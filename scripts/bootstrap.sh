#!/usr/bin/env bash
# Sourced by scripts/main.sh and scripts/test.sh: makes .venv from requirements.txt (pinned), builds the
# package with colcon into install/ (the `ros2 run` layout), and sources it. Idempotent and quick when up to date.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"
python_bin="${NAO_EVO_PYTHON:-python3.11}"
command -v "$python_bin" >/dev/null || python_bin=python3
if [ ! -x .venv/bin/python ]; then
  echo "[bootstrap] creating .venv with $($python_bin --version)"
  "$python_bin" -m venv .venv
fi
stamp=.venv/.requirements.sha256
want="$(sha256sum requirements.txt | cut -d' ' -f1)"
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "[bootstrap] installing requirements.txt into .venv"
  .venv/bin/python -m pip install --quiet --disable-pip-version-check -r requirements.txt
  echo "$want" > "$stamp"
fi
# shellcheck disable=SC1091
source .venv/bin/activate
mkdir -p log
echo "[bootstrap] colcon build"
colcon --log-base log build --base-paths . --build-base build --install-base install \
  --event-handlers console_cohesion- summary- >/dev/null 2>log/colcon_stderr.txt || {
  cat log/colcon_stderr.txt; echo "[bootstrap] colcon build failed (see log/latest_build)"; exit 1; }
# colcon's setup scripts read unset variables: relax -u while sourcing.
set +u
# shellcheck disable=SC1091
source install/setup.bash
set -u
# One numeric thread per process: the 2-core machines run several simulators side by side.
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
