#!/usr/bin/env bash
# Cross-builds the runtime and the tests that need no OpenCV
# (-DARIADNE_RUNTIME_ONLY=ON) for 64-bit and 32-bit ARM with Debian's cross
# compilers (cmake/toolchains/), runs the tests under qemu-user, and prints
# the runtime library's stripped code size per architecture.
#   usage: scripts/test-cross.sh [aarch64-linux-gnu] [arm-linux-gnueabihf]
# (both when none is named). Build folders: build-<triple>/.
set -euo pipefail
cd "$(dirname "$0")/.."
triples=("$@")
[ ${#triples[@]} -gt 0 ] || triples=(aarch64-linux-gnu arm-linux-gnueabihf)

# The host packages the configure step needs (flatc, headers), then the
# cross compilers, GoogleTest's sources and qemu-user.
packages=(cmake libflatbuffers-dev flatbuffers-compiler nlohmann-json3-dev googletest qemu-user)
for triple in "${triples[@]}"; do packages+=("g++-$triple"); done
scripts/install-missing.sh cross "${packages[@]}"

for triple in "${triples[@]}"; do
  dir="build-$triple"
  cmake -S . -B "$dir" -DCMAKE_TOOLCHAIN_FILE="cmake/toolchains/$triple.cmake" \
    -DARIADNE_RUNTIME_ONLY=ON -DCMAKE_BUILD_TYPE=Release > /dev/null
  cmake --build "$dir" -j"${ARIADNE_JOBS:-2}"
  ctest --test-dir "$dir" --output-on-failure -LE slow -j2
  # What a firmware image links: the runtime's code and read-only data.
  stripped="$dir/libariadne_runtime.stripped.a"
  "$triple-strip" --strip-unneeded -o "$stripped" "$dir/runtime/libariadne_runtime.a"
  text=$("$triple-size" -t "$stripped" | awk 'END { print $1 + $2 }')
  echo "cross: $triple: runtime code and data (text + data, stripped) $text bytes;" \
       "library file $(stat -c %s "$stripped") bytes"
done
