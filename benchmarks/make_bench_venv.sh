#!/usr/bin/env bash
# Make .venv-bench, the separate venv in which benchmarks/bench_awac.py runs d3rlpy's AWAC (d3rlpy is kept
# out of the project's venv: its dependencies are not LeRobot's). The same torch version as .venv, so that
# both sides of the comparison run the same kernels. Run from anywhere:
#
#     benchmarks/make_bench_venv.sh            # then: .venv/bin/python benchmarks/bench_awac.py
#
# Needs the project's .venv (the README's install) and a package index.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/bin/python ]; then
  echo "make_bench_venv: no .venv/bin/python here; install the project first (README, 'Install')" >&2
  exit 2
fi
torch_version="$(.venv/bin/python -c 'import torch; print(torch.__version__.split("+")[0])')"
python3 -m venv .venv-bench
.venv-bench/bin/pip install -q "torch==${torch_version}" "d3rlpy==2.8.1"
.venv-bench/bin/python -c 'import d3rlpy, torch; print(f"make_bench_venv: .venv-bench has d3rlpy {d3rlpy.__version__}, torch {torch.__version__}")'
