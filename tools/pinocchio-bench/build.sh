#!/usr/bin/env bash
# Builds the Pinocchio timing reference, tools/pinocchio-bench/bench.cpp, into OUT/bench.
#
#   tools/pinocchio-bench/build.sh [OUT]        (OUT defaults to ~/.cache/pinocchio-bench)
#
# Pinocchio comes from PyPI: the `pin` wheel, at the version tools/requirements-reference.txt
# pins for the Python reference, installed into the venv OUT/venv. Its cmeel prefix holds
# Pinocchio's headers and libraries and those of its dependencies (Boost, urdfdom, ...).
# Eigen, which the wheel does not ship, comes from Debian's libeigen3-dev (installed with
# apt-get when missing; needs root). Then one g++ run, a few minutes on 2 cores.
# Run it under the build lock on shared machines:
#   flock /tmp/sea-build.lock tools/pinocchio-bench/build.sh /tmp/pinbench
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
out=${1:-$HOME/.cache/pinocchio-bench}
mkdir -p "$out"
out=$(cd "$out" && pwd)

if [ ! -f /usr/include/eigen3/Eigen/Core ]; then
  apt-get update -qq
  apt-get install -y -qq libeigen3-dev
fi

pin=$(grep -E '^pin==' "$here/../requirements-reference.txt")
[ -x "$out/venv/bin/python" ] || python3 -m venv "$out/venv"
# cmeel-urdfdom-headers: the urdfdom headers that Pinocchio's urdf.hpp includes; the wheels
# `pin` depends on carry urdfdom's parser but not these headers. Its version is the one the
# PINOCCHIO_URDFDOM_HEADERS_*_VERSION definitions below name.
"$out/venv/bin/pip" install -q "$pin" cmeel-urdfdom-headers==3.0.0
prefix="$("$out/venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/cmeel.prefix"
[ -f "$prefix/include/pinocchio/algorithm/rnea.hpp" ] || {
  echo "no Pinocchio headers under $prefix" >&2
  exit 1
}

# The compile definitions are those the wheel's CMake package gives its targets
# (lib/cmake/pinocchio/pinocchioTargets.cmake): `pinocchio_headers` raises Boost's MPL and
# Fusion limits for Pinocchio's joint variant, `pinocchio_parsers` enables the URDF parser
# and names the urdfdom headers' version. PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION, which
# `pinocchio_default` adds, is left out on purpose: the timed algorithms are then compiled
# here, at -O3, from the headers (see bench.cpp).
g++ -O3 -DNDEBUG -std=c++17 \
  -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
  -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12 \
  -DPINOCCHIO_WITH_URDFDOM -DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3 \
  -DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0 -DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0 \
  -I"$prefix/include" -I"$prefix/include/urdfdom_headers" -I"$prefix/include/urdfdom" \
  -I/usr/include/eigen3 \
  "$here/bench.cpp" -o "$out/bench" \
  -L"$prefix/lib" -lpinocchio_parsers -lpinocchio_default -Wl,-rpath,"$prefix/lib"
echo "built $out/bench"
