#!/usr/bin/env bash
# The test command (README): bootstrap a fresh machine, build the package, run every test.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bootstrap.sh"
exec python -m pytest -q -p no:cacheprovider "$@" test
