#!/usr/bin/env bash
# Cross build for the BeagleBone (armhf: Cortex-A8, NEON, hard float) into build-armhf/:
# installs the cross toolchain and user-mode QEMU when missing (Debian: g++-arm-linux-gnueabihf,
# qemu-user for qemu-arm), configures with cmake/toolchains/beaglebone-armhf.cmake and builds
# the default targets: the examples (the tiltctl tool with toml++ and CLI11 header-only from
# the host) and benchmarks/count_steps. The tests and the Google Benchmark suites are not
# built for armhf (no Catch2 or libbenchmark for the target).
#
#   scripts/cross-build.sh [BUILD_DIR [TARGET...]]    JOBS=n (default 1) parallel compile jobs
#   qemu-arm -L /usr/arm-linux-gnueabihf build-armhf/benchmarks/count_steps trbc_step 10
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-armhf}
shift || true
targets=()
[ $# -eq 0 ] || targets=(--target "$@")

bash scripts/setup.sh  # cmake, Eigen, toml++, CLI11 (the host's headers serve the target)
if ! command -v arm-linux-gnueabihf-g++ >/dev/null 2>&1 || ! command -v qemu-arm >/dev/null 2>&1
then
  echo "cross-build: installing g++-arm-linux-gnueabihf qemu-user"
  sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
    --no-install-recommends g++-arm-linux-gnueabihf qemu-user
fi

cmake -S . -B "$build" -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/beaglebone-armhf.cmake \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O2 -DNDEBUG" \
  -DTILTCTL_BUILD_TESTS=OFF -DTILTCTL_BUILD_EXAMPLES=ON -DTILTCTL_BUILD_BENCHMARKS=ON \
  -DTILTCTL_INSTALL=OFF >/dev/null
nice -n 10 cmake --build "$build" -j "${JOBS:-1}" "${targets[@]}"
echo "cross-build: built $build (run: qemu-arm -L /usr/arm-linux-gnueabihf $build/<program>)"
