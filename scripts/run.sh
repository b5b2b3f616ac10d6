#!/usr/bin/env bash
# The main job: builds tiltctl and designs the thesis controllers (attitude LQR, LQT servos,
# altitude LQT, observer), printing gains, closed-loop poles and each Riccati certificate.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc 2>/dev/null || echo 2)" --target thesis_controllers
./build/examples/thesis_controllers
