#!/bin/bash
# E1 over more drawer scenes: AWAC-weighted practice (online.policy.beta=3) from the 20k-update policy with critics.
HERE=$(cd "$(dirname "$0")" && pwd)
cd "$(git -C "$HERE" rev-parse --show-toplevel)"
mkdir -p runs/e1
SEED=${SEED:?}; SCENES=${SCENES:-1000003 1000006 1000008 1000009}
for S in $SCENES; do
  [ -f runs/e1/online/beta3-seed$SEED-$S/evaluate/DONE.json ] && continue
  ARM=beta3 SEED=$SEED SCENE=$S "$HERE"/online.sh > runs/e1/online-beta3-s$SEED-$S.log 2>&1 || echo "failed $S"
  date -u +"seed $SEED scene $S %T"
done
