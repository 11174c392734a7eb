#!/usr/bin/env bash
# The device check of a GPU machine (benchmarks/device_check.py says what it measures); about 5
# minutes on one GPU. From the repository root, after make install:  bash benchmarks/device_check.sh
set -euo pipefail
cd "$(dirname "$0")/.."
exec timeout 480 "${PY:-.venv/bin/python}" benchmarks/device_check.py --device "${DEVICE:-cuda}" "$@"
