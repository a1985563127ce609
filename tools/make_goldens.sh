#!/usr/bin/env bash
# Regenerate every Pinocchio golden file under crates/dynamics/tests/data/ (see tools/README.md).
# Usage: tools/make_goldens.sh            (PYTHON defaults to /tmp/refenv/bin/python)
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${PYTHON:-/tmp/refenv/bin/python}"
GEN=tools/pinocchio_reference.py
N=50
mkdir -p crates/dynamics/tests/data
"$PY" "$GEN" assets/urdf/ur5.urdf            --frame tool0          --seed 1 --n $N --out crates/dynamics/tests/data/ur5.json
"$PY" "$GEN" assets/urdf/panda.urdf          --frame panda_hand_tcp --seed 2 --n $N \
      --lock panda_finger_joint1,panda_finger_joint2 --name panda_arm7 --out crates/dynamics/tests/data/panda_arm7.json
"$PY" "$GEN" assets/urdf/panda.urdf          --frame panda_hand_tcp --seed 3 --n $N --out crates/dynamics/tests/data/panda.json
"$PY" "$GEN" assets/urdf/planar_3r.urdf      --frame tool           --seed 4 --n $N --out crates/dynamics/tests/data/planar_3r.json
"$PY" "$GEN" assets/urdf/dual_arm_torso.urdf --frame left_tool      --seed 5 --n $N --out crates/dynamics/tests/data/dual_arm_torso.json
"$PY" "$GEN" assets/urdf/dual_arm_torso.urdf --frame right_tool     --seed 6 --n $N \
      --name dual_arm_torso_right --out crates/dynamics/tests/data/dual_arm_torso_right.json
