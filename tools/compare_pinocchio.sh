#!/usr/bin/env bash
# Side-by-side speed comparison with Pinocchio's C++ on this machine, in one run.
#
#   tools/compare_pinocchio.sh [ROUNDS]        (default 3 rounds)
#   LOADSHARE_BIN=/path/to/loadshare tools/compare_pinocchio.sh 5   (time that binary, no build)
#
# For each robot, alternates `loadshare bench --json` with Pinocchio's harness `bench_native`
# (../shared/tools/pinref, built by its build.sh; same sampling and timing method: median over
# repetitions of a loop over 1000 random states) ROUNDS times, takes the median of each
# algorithm over the rounds, and prints loadshare/Pinocchio ratios (< 1: loadshare faster).
# Robots: the UR5 (6 DoF), the Panda with its fingers locked (`panda_arm7`, 7 DoF) and the whole
# Panda (`panda`, 9 DoF: both fingers independent, mimic ignored as in Pinocchio).
# `jacobian` is compared with Pinocchio's `frame_jacobian` (one frame's world-aligned Jacobian
# from q, computeFrameJacobian), the quantity `loadshare bench` times.
set -euo pipefail
cd "$(dirname "$0")/.."
ROUNDS="${1:-3}"
PIN="${PINREF_BUILD:-/tmp/pinref-build}/bench_native"
[ -x "$PIN" ] || { echo "no $PIN: run ../shared/tools/pinref/setup.sh and build.sh first" >&2; exit 1; }
if [ -n "${LOADSHARE_BIN:-}" ]; then
  LS="$LOADSHARE_BIN"
else
  cargo build --release --quiet --bin loadshare
  LS=target/release/loadshare
  [ -n "${CARGO_TARGET_DIR:-}" ] && LS="$CARGO_TARGET_DIR/release/loadshare"
fi
out=$(mktemp -d)
run_robot() { # name urdf frame lock
  local name=$1 urdf=$2 frame=$3 lock=$4
  for r in $(seq "$ROUNDS"); do
    "$LS" bench --urdf "$urdf" --frame "$frame" ${lock:+--lock "$lock"} --json --reps 51 >"$out/$name.ls.$r"
    "$PIN" "$urdf" "$frame" --reps 51 ${lock:+--lock "$lock"} >"$out/$name.pin.$r"
  done
}
run_robot ur5 assets/urdf/ur5.urdf tool0 ""
run_robot panda_arm7 assets/urdf/panda.urdf panda_hand_tcp "panda_finger_joint1,panda_finger_joint2"
run_robot panda assets/urdf/panda.urdf panda_hand_tcp ""
python3 - "$out" "$ROUNDS" <<'PY'
import json, statistics, sys, pathlib
out, rounds = pathlib.Path(sys.argv[1]), int(sys.argv[2])
algs = [("rnea", "rnea"), ("crba", "crba"), ("jacobian", "frame_jacobian"), ("aba", "aba"),
        ("fk", "fk"), ("coriolis", "coriolis")]
print(f"median over {rounds} alternating rounds (ns per call; ratio = loadshare / Pinocchio)")
print(f"{'robot':<11} {'algorithm':<9} {'loadshare':>10} {'pinocchio':>10} {'ratio':>7}")
for robot in ["ur5", "panda_arm7", "panda"]:
    ls = [json.loads((out / f"{robot}.ls.{r}").read_text())["median_ns"] for r in range(1, rounds + 1)]
    pn = [json.loads((out / f"{robot}.pin.{r}").read_text())["ns_per_call"] for r in range(1, rounds + 1)]
    for a, b in algs:
        x = statistics.median(d[a] for d in ls)
        y = statistics.median(d[b] for d in pn)
        print(f"{robot:<11} {a:<9} {x:>10.1f} {y:>10.1f} {x / y:>7.2f}")
PY
