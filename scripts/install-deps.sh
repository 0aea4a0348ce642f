#!/usr/bin/env bash
# Installs the Debian 12 packages axxb builds and tests with, skipping those already present.
# Usage: scripts/install-deps.sh [--cli | --bench]
#   --cli    only what the library and the `axxb` executable need (the Quick start's first
#            command: the test tools, the Python module's headers, clang and chromium are left out)
#   --bench  everything, plus OpenCV and Google Benchmark for bench/
# chromium renders the HTML report in the report_chromium test (skipped without it).
set -euo pipefail
pkgs=(build-essential cmake pkg-config libeigen3-dev libceres-dev libsundials-dev libsdp-dev liblapack-dev libblas-dev
      libcli11-dev nlohmann-json3-dev libfftw3-dev)
pkgs+=(libbz2-dev liblz4-dev)  # the ROS 1 bag reader (axxb/io/rosbag.h): bz2 and lz4 chunks
pkgs+=(ccache)  # compiler cache: cheap rebuilds of the build trees
pkgs+=(lld)     # linker (CMakeLists.txt AXXB_LLD): the sanitizer build links in 40 % of GNU ld's time
if [[ ${1:-} != --cli ]]; then
  pkgs+=(libgtest-dev libgmock-dev librapidcheck-dev python3-dev python3-numpy pybind11-dev chromium)
  pkgs+=(clang libclang-rt-14-dev)  # scripts/test-all.sh: the libFuzzer build (clang, its fuzzer runtime)
  pkgs+=(python3-rosbag python3-geometry-msgs python3-tf2-msgs)  # scripts/rosbag_to_tum.py and its test
fi
# python3-opencv: the optional cv2 comparison in tests/python/test_opencv_compat.py.
if [[ ${1:-} == --bench ]]; then pkgs+=(libbenchmark-dev libopencv-dev python3-opencv); fi
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo_cmd=(); [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
  echo "axxb: installing ${missing[*]}" >&2
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
