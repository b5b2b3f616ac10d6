#!/usr/bin/env bash
# Installs the Debian packages tiltctl needs to build, test, benchmark and fuzz — only the
# missing ones; does nothing (and needs no network) when all are present.
set -euo pipefail

packages=(
  cmake make g++                  # toolchain
  libeigen3-dev                   # the library's only dependency
  catch2                          # tests (Catch2 v2)
  libbenchmark-dev                # benchmarks (Google Benchmark)
  libtomlplusplus-dev libcli11-dev  # examples and the tiltctl command-line tool
  gnuplot-nox                     # plots
  pkgconf                         # the install test checks `pkg-config --cflags tiltctl`
  clang libclang-rt-14-dev        # libFuzzer targets and their sanitizers
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null || true)
  [ "$status" = "installed" ] || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
