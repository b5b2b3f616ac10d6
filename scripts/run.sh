#!/usr/bin/env bash
# The main job: builds tiltctl and reruns the thesis's central experiment on the simulated
# bench — the decoupled LQR + LQT + MPC controller of §8.5.2 against the LQT servomechanisms of
# §7.3.3 (fixed and tilting rotors), on the same nonlinear plant (identified parameters, tilt
# servos, 4000-count encoders, IMU noise, seed 1) — plus the two §8.5.2 variants that show
# where its result comes from, and the robustness sweep of the MPC. Prints the metrics and
# writes CSVs and PNG plots to out/ (docs/reproduction.md explains every number).
#
#   scripts/run.sh            OUT=dir scripts/run.sh   (default out/)
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc 2>/dev/null || echo 2)" --target tiltctl_cli
tiltctl=./build/examples/cli/tiltctl
out=${OUT:-out}
mkdir -p "$out"

for experiment in sec7_3_3_lqt_fixed sec7_3_3_lqt_tilt sec8_5_2_mpc_full \
                  sec8_5_2_mpc_full_state sec8_5_2_mpc_exact_encoders; do
  echo "================================================================================"
  "$tiltctl" simulate "examples/reproduction/$experiment.toml" --out "$out"
done
echo "================================================================================"
echo "Robustness of the §8.5.2 MPC without the observer (plant varied, model fixed):"
"$tiltctl" sweep examples/reproduction/sec8_5_2_mpc_full_state.toml --out "$out"
echo "================================================================================"
echo "Plots and traces: $out/ (the other thesis experiments: examples/reproduction/*.toml)"
