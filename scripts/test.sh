#!/usr/bin/env bash
# Builds everything and runs every test, each test once, in the build where it checks most:
#   1. the Release build (what users run: the tool, the examples, the benchmarks at -O2):
#      core's and allocation's tests (the latter at 10 000 random demands per vehicle), the no-allocation tests (NDEBUG, optimised run-time code), header and
#      -fno-exceptions checks, install/find_package test, CLI tests, benchmark smoke runs;
#   2. the tests of every other module (dynamics, control, mpc, io, qp, bench, sim, and the
#      bench firmware) built by
#      clang at -O0 with -fsanitize=address,undefined and Eigen's assertions (a second compiler
#      for free: clang has refused C++ that g++ accepts; -O0 builds in a quarter of the time of
#      g++ -O1, and these tests run in about two minutes even so);
#   3. the BeagleBone cross build of the firmware, its self-test and a short simulated run
#      under qemu-arm;
#   4. every libFuzzer target for FUZZ_SECONDS each (default 20).
# This split keeps CI within its 30-minute budget on 2 cores. Exits non-zero on the first
# failure. TILTCTL_QUICK=1 runs step 1 only, with every module's tests in it.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh
jobs=$(nproc 2>/dev/null || echo 2)

echo "== Release build and tests"
# -O2, the level the benchmark figures in docs/benchmarks.md are measured at; the tests at -O1
# (a third less compile time on 2 cores).
# "allocation" runs here at its default of 10 000 random demands per vehicle; the sanitizer
# build below runs it again on a small explicit sample.
release_modules="runtime;core;allocation"
if [ "${TILTCTL_QUICK:-0}" = "1" ]; then
  release_modules="runtime;core;dynamics;allocation;control;mpc;io;qp;bench;sim;firmware"
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O2 -DNDEBUG" \
  -DTILTCTL_TEST_OPTIMIZATION=-O1 -DTILTCTL_WERROR=ON -DTILTCTL_TEST_MODULES="$release_modules"
cmake --build build -j "$jobs"
ctest --test-dir build -j "$jobs" --output-on-failure

if [ "${TILTCTL_QUICK:-0}" = "1" ]; then
  echo "TILTCTL_QUICK=1: skipped the sanitizer build and the fuzzers"
  exit 0
fi

echo "== AddressSanitizer + UndefinedBehaviorSanitizer build and tests"
san="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
CXX=clang++ cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O0 -g1" \
  -DCMAKE_CXX_FLAGS="$san" -DCMAKE_EXE_LINKER_FLAGS="$san" \
  -DTILTCTL_BUILD_EXAMPLES=OFF -DTILTCTL_BUILD_BENCHMARKS=OFF -DTILTCTL_INSTALL=OFF \
  -DTILTCTL_COMPILE_CHECKS=OFF -DTILTCTL_TEST_MODULES="dynamics;allocation;control;mpc;io;qp;bench;sim;firmware"
cmake --build build-sanitize -j "$jobs"
# The allocation tests run here on an explicit small sample (TILTCTL_ALLOCATION_SAMPLES demands
# per vehicle, read by tests/allocation/test_priority_random.cpp): the sanitizers check memory
# and undefined behaviour, which does not need the Release build's 10 000.
TILTCTL_ALLOCATION_SAMPLES=50 ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build-sanitize -j "$jobs" --output-on-failure

echo "== BeagleBone cross build (armhf) of trbc-bench, run under qemu-arm as a Cortex-A8"
# The board binary (-mcpu=cortex-a8 -mfpu=neon -mfloat-abi=hard): its self-test and a short
# simulated experiment. QEMU_CPU makes instructions the A8 lacks fail here, not on the board.
JOBS="$jobs" bash scripts/cross-build.sh build-armhf trbc_bench
armhf_run() {
  QEMU_CPU=cortex-a8 qemu-arm -L /usr/arm-linux-gnueabihf \
    build-armhf/examples/bench_firmware/trbc-bench "$@"
}
armhf_out=$(mktemp -d)
armhf_run --config examples/bench_firmware/config/sim_sec8_5_2.toml --backend sim --self-test \
  --lock "$armhf_out/lock"
armhf_run --config examples/bench_firmware/config/sim_sec8_5_2.toml --backend sim \
  --duration 4 --lock "$armhf_out/lock" --log "$armhf_out/run.csv"
rows=$(($(wc -l <"$armhf_out/run.csv") - 1))
[ "$rows" -eq 200 ] || { echo "armhf run logged $rows rows, not 200"; exit 1; }
rm -rf "$armhf_out"

echo "== Fuzzing (${FUZZ_SECONDS:-20} s per target)"
bash scripts/fuzz.sh "${FUZZ_SECONDS:-20}"
