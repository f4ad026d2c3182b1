#!/usr/bin/env bash
# The quickstart's phases natively and as a CPU without native bf16 runs them (fp32, AVX2 kernels), on one
# thread and the same prior, at shortened sizes; compare the phase times in each run's */DONE.json.
#
#   bash benchmarks/quickstart_precision.sh PRIOR OUT   # PRIOR: a quickstart run's prior/ (val-train recipe=quickstart)
set -euo pipefail
prior=${1:?usage: quickstart_precision.sh PRIOR_DATASET OUT_DIR}
out=${2:?usage: quickstart_precision.sh PRIOR_DATASET OUT_DIR}
cd "$(dirname "$0")/.."
args=(recipe=quickstart threads=1 "data.root=$prior" represent.steps=50 afford.steps=30 offline.steps=700
      online.env_steps=130 online.eval_every=0 evaluate.other_scenes=0 evaluate.episodes_per_task=2)
.venv/bin/val-train "${args[@]}" "run_dir=$out/native"
ATEN_CPU_CAPABILITY=avx2 ONEDNN_MAX_CPU_ISA=AVX2 MKL_ENABLE_INSTRUCTIONS=AVX2 VAL_CPU_BF16=off \
    .venv/bin/val-train "${args[@]}" "run_dir=$out/avx2_fp32"
.venv/bin/python - "$out" <<'PY'
import json, sys
from pathlib import Path
for phase in ("represent", "afford", "offline", "online", "evaluate"):
    native, avx2 = (json.loads((Path(sys.argv[1]) / run / phase / "DONE.json").read_text())["seconds"]
                    for run in ("native", "avx2_fp32"))
    print(f"{phase:10s} native {native:7.1f} s   avx2 fp32 {avx2:7.1f} s   ratio {avx2 / native:.2f}")
PY
