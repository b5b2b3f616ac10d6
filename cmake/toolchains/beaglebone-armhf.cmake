# Cross build for the BeagleBone (AM335x, Cortex-A8, ARMv7-A, NEON, hard-float ABI) with
# Debian's cross toolchain (g++-arm-linux-gnueabihf); programs run under qemu-arm (qemu-user).
#   cmake -S . -B build-armhf -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/beaglebone-armhf.cmake
# scripts/cross-build.sh installs the toolchain and does this. Tests and the Google Benchmark
# suites are not built for the target (no Catch2 or libbenchmark for armhf here);
# benchmarks/count_steps is.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(TILTCTL_CROSS_TRIPLE arm-linux-gnueabihf)
set(CMAKE_C_COMPILER ${TILTCTL_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${TILTCTL_CROSS_TRIPLE}-g++)
set(CMAKE_C_FLAGS_INIT "-mcpu=cortex-a8 -mfpu=neon -mfloat-abi=hard")
# -Wno-psabi: GCC notes that the passing of some of Eigen's types changed in GCC 7.1 (ABI
# trivia; everything here is built by one compiler).
set(CMAKE_CXX_FLAGS_INIT "-mcpu=cortex-a8 -mfpu=neon -mfloat-abi=hard -Wno-psabi")

# Libraries and headers of the target only, programs of the host.
set(CMAKE_FIND_ROOT_PATH /usr/${TILTCTL_CROSS_TRIPLE})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# Header-only dependencies come from the host's Debian packages, which serve any target:
# Eigen (libeigen3-dev) has its own directory of headers (/usr/include/eigen3); toml++
# (libtomlplusplus-dev, used header-only here instead of its x86-64 shared library) and CLI11
# (libcli11-dev) get header-only package files that expose only their own headers, never the
# host's /usr/include.
set(Eigen3_DIR /usr/share/eigen3/cmake CACHE PATH "Eigen3Config.cmake of the host's Eigen")
set(tomlplusplus_DIR ${CMAKE_CURRENT_LIST_DIR}/host-header-only
    CACHE PATH "toml++ headers of the host, header-only")
set(CLI11_DIR ${CMAKE_CURRENT_LIST_DIR}/host-header-only CACHE PATH "CLI11 headers of the host")

# ctest and custom commands run target programs under user-mode QEMU, with the target's
# loader and libraries.
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-arm -L /usr/${TILTCTL_CROSS_TRIPLE})
