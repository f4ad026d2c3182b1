#!/usr/bin/env bash
# The GPU check (benchmarks/gpu_check.py): quickstart, speed benchmarks and a reduced headline with
# device=cuda, in under 10 minutes, as JSON in OUT_DIR.   usage: benchmarks/gpu_check.sh OUT_DIR [--dry]
# The Python is $PYTHON, else .venv/bin/python where there is one, else python3.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -z "${PYTHON:-}" ]; then
    if [ -x .venv/bin/python ]; then PYTHON=.venv/bin/python; else PYTHON=python3; fi
fi
exec "$PYTHON" benchmarks/gpu_check.py "$@"
