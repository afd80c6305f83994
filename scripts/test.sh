#!/usr/bin/env bash
# Installs the dependencies, builds toonface and runs every test:
#   1. the release build and the whole ctest suite (unit, integration on real
#      video with real ffmpeg/ffprobe), then the V4L2 suite under qemu
#      (tests/v4l2/; TOONFACE_V4L2_TESTS=0 skips it);
#   2. the pipeline's threads under ThreadSanitizer, and the unit tests of
#      common/, daemon/io/ and the pipeline under AddressSanitizer + UBSan;
#   3. the libFuzzer harnesses (fuzz/run.sh: built with clang, the saved
#      crash inputs and seeds replayed through the parsers under ASan + UBSan
#      (tests/fuzz/), each parser fuzzed for 6 s; about 2.5 minutes: the
#      whole test run stays within 30 minutes);
#   4. clang-format on every C++ file.
# Its builds treat warnings as errors (TOONFACE_WERROR, off for users).
# Needs ../shared/data beside the checkout (or TOONFACE_DATA).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)

bash scripts/install-deps.sh

data="${TOONFACE_DATA:-$(pwd)/../shared/data}"
if [ ! -d "$data" ]; then
  echo "test.sh: test data not found at $data (set TOONFACE_DATA to the shared/data folder)" >&2
  exit 1
fi

echo "== format check"
git ls-files '*.cpp' '*.hpp' | xargs clang-format --dry-run --Werror

echo "== release build and full suite"
cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTOONFACE_WERROR=ON >/dev/null
cmake --build build -j"$jobs"
(cd build && ctest --output-on-failure -j"$jobs" --timeout 600 -LE qemu)

# Real V4L2 devices (vivid, v4l2loopback) in Debian's kernel under qemu
# (tests/v4l2/): CI's subset (tests/v4l2/CMakeLists.txt), 7-8 minutes on a
# 2-core machine without KVM, the kernel fetch and the v4l2loopback build
# included (tests/v4l2/run-qemu.sh). TOONFACE_V4L2_TESTS=0 skips it.
if [ "${TOONFACE_V4L2_TESTS:-1}" = 1 ]; then
  echo "== V4L2 under qemu"
  (cd build && ctest --output-on-failure -L qemu)
fi

echo "== ThreadSanitizer: the pipeline"
cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTOONFACE_SANITIZE=thread \
  -DTOONFACE_WERROR=ON >/dev/null
cmake --build build-tsan -j"$jobs" --target test_pipeline
TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" build-tsan/tests/test_pipeline

# (The config loader's crash inputs run under ASan + UBSan in the fuzzing
# step below, toml++ instrumented too; test_config is not built here again.)
echo "== AddressSanitizer + UBSan: common, io, pipeline"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTOONFACE_SANITIZE=address,undefined \
  -DTOONFACE_WERROR=ON >/dev/null
cmake --build build-asan -j"$jobs" --target test_common test_io test_pipeline
export ASAN_OPTIONS="detect_leaks=1" UBSAN_OPTIONS="halt_on_error=1 print_stacktrace=1"
build-asan/tests/test_common
build-asan/tests/test_io
build-asan/tests/test_pipeline
unset ASAN_OPTIONS UBSAN_OPTIONS

echo "== fuzzing: every parser of outside input (fuzz/run.sh)"
FUZZ_JOBS="$jobs" FUZZ_SECONDS=6 bash fuzz/run.sh
echo "== all tests passed"
