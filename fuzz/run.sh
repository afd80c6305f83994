#!/usr/bin/env bash
# Builds the libFuzzer harnesses (fuzz/CMakeLists.txt) with clang in
# build-fuzz, replays every saved crash input (fuzz/crashes/TARGET/*) through
# them and through tests/fuzz/ (built there too, on the same sanitized
# parsers), then fuzzes each target for FUZZ_SECONDS, FUZZ_JOBS at a time, from
# its seeds (fuzz/seeds/TARGET/) and the files toonface ships. Fails when a
# saved input crashes or a harness finds a crash, a hang, a leak or an
# out-of-memory, unless fuzz/known-crashes.txt lists it (a fix under way).
# New findings are left in build-fuzz/findings/TARGET/ with their reports.
#
#   fuzz/run.sh [TARGET...]        all targets when none is named
#   FUZZ_SECONDS=15 FUZZ_JOBS=2    per target; targets run in parallel
#
# CI (scripts/test.sh) runs it with FUZZ_SECONDS=6: about 2.5 minutes on 2 idle cores
# (the build about 2 minutes of it, 11 targets x 6 s two at a time 0.6).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${FUZZ_SECONDS:-15}
jobs=${FUZZ_JOBS:-2}
build=${FUZZ_BUILD_DIR:-build-fuzz}
known=fuzz/known-crashes.txt

echo "fuzz: building the harnesses in $build"
cmake -S . -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DTOONFACE_FUZZ=ON -DTOONFACE_WERROR=ON >/dev/null
cmake --build "$build" -j"$jobs" --target toonface_fuzzers test_fuzz >/dev/null

if [ $# -gt 0 ]; then
  targets=("$@")
else
  targets=()
  for exe in "$build"/fuzz/fuzz_*; do targets+=("${exe##*/fuzz_}"); done
fi

# Findings stop the input, not the process (symbols for the reports).
export ASAN_OPTIONS="detect_leaks=1:symbolize=1:${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:symbolize=1:${UBSAN_OPTIONS:-}"
# Per input: a parse of a few kilobytes takes microseconds, so 10 s is a
# hang and an allocation of 256 MB a runaway count (4 bytes asking for
# gigabytes; those below the limit would only slow the fuzzer down).
limits=(-timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=256)

# The files toonface ships that a target reads (large ones stay out: the
# emotion model's 2.7 MB would slow every mutation; fuzz/seeds has it reduced).
shipped() {
  case "$1" in
    config) echo config/toonface.toml ;;
    rig) echo models/rigs/*.json ;;
    pose_model) echo models/pose_geometric.json ;;
    pdm) echo models/pdm_68.json ;;
    face3d) echo models/face3d_68.json ;;
    box_mapping) echo models/box_mapping.json ;;
    smile_model) echo models/smile_svm.json ;;
    organ_library) echo models/portrait/organs.json ;;
    face_stats) echo models/portrait/face_stats.json ;;
    vdfes_template) echo models/vdfes/kid/template.json ;;
    vdfes_svg) echo models/vdfes/kid/*.svg ;;
    vdfes_model) ;;  # the shipped model's megabyte would slow every mutation; fuzz/seeds has a small one
  esac
}

dict_of() {
  case "$1" in
    config) echo fuzz/dicts/toml.dict ;;
    output_url) echo fuzz/dicts/url.dict ;;
    libsvm_text) echo fuzz/dicts/libsvm.dict ;;
    smile_model | emotion_model) echo fuzz/dicts/svm_json.dict ;;
    shape_predictor) ;;
    vdfes_svg) echo fuzz/dicts/svg.dict ;;
    vdfes_model) echo fuzz/dicts/json.dict ;;
    *) echo fuzz/dicts/json.dict ;;
  esac
}

# The known item a report belongs to ("report TARGET REGEX ..." lines), or
# nothing.
known_item() {
  local target=$1 report=$2 kind name regex item
  while read -r kind name regex item; do
    [ "$kind" = report ] && [ "$name" = "$target" ] || continue
    if grep -qE -- "$regex" "$report"; then
      echo "${item:-$regex}"
      return
    fi
  done <"$known"
}

known_file() {
  local kind file item
  while read -r kind file item; do
    [ "$kind" = file ] && [ "$file" = "$1" ] && { echo "$item"; return; }
  done <"$known"
  return 0
}

failed=0

echo "== fuzz: replaying the saved crash inputs (fuzz/crashes/)"
for target in "${targets[@]}"; do
  for input in fuzz/crashes/"$target"/*; do
    [ -f "$input" ] || continue
    key="$target/${input##*/}"
    report=$(mktemp)
    if "$build/fuzz/fuzz_$target" "${limits[@]}" "$input" >"$report" 2>&1; then
      echo "ok      $key (no crash)"
    elif item=$(known_file "$key") && [ -n "$item" ]; then
      echo "KNOWN   $key: $item ($(grep -m1 -E 'SUMMARY|ERROR' "$report" || echo crashed))"
    else
      echo "CRASH   $key:"
      grep -E 'ERROR|SUMMARY|#[0-9]+ ' "$report" | head -20
      failed=1
    fi
    rm -f "$report"
  done
done

# The same inputs through tests/fuzz/, which also wants each saved input
# refused with an error and each seed answered as its name says, here with
# the parsers' sanitizers and assertions on.
echo "== fuzz: tests/fuzz/ on the sanitized parsers"
if ! "$build/tests/test_fuzz" --gtest_brief=1 >"$build/test_fuzz.log" 2>&1; then
  grep -E "Failure|FAILED|KNOWN| crashed| hung|: accepted" "$build/test_fuzz.log" | head -40
  failed=1
else
  tail -1 "$build/test_fuzz.log"
fi

fuzz_one() {
  local target=$1 work="$build/fuzz-work/$1" dict
  rm -rf "$work"
  mkdir -p "$work/corpus" "$work/artifacts"
  cp fuzz/seeds/"$target"/* "$work/corpus/"
  for f in $(shipped "$target"); do cp "$f" "$work/corpus/"; done
  if [ "$target" = shape_predictor ] && [ -f /usr/share/dlib/shape_predictor_68_face_landmarks.dat ]; then
    # The real model's first 64 kB: its header and first trees.
    head -c 65536 /usr/share/dlib/shape_predictor_68_face_landmarks.dat >"$work/corpus/dlib-head"
  fi
  dict=$(dict_of "$target")
  # Fork mode goes on after a finding, so a known crash does not end the
  # run; every finding is classified below.
  "$build/fuzz/fuzz_$target" -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 \
    -max_total_time="$seconds" "${limits[@]}" ${dict:+-dict="$dict"} \
    -artifact_prefix="$work/artifacts/" "$work/corpus" >"$work/log" 2>&1 || true
  local last
  last=$(grep -E '^#[0-9]+' "$work/log" | tail -1)
  echo "fuzz_$target: ${last:-no progress line (see $work/log)}"
}

echo "== fuzz: ${#targets[@]} targets, ${seconds} s each, $jobs at a time"
running=0
for target in "${targets[@]}"; do
  fuzz_one "$target" &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then
    wait -n || true
    running=$((running - 1))
  fi
done
wait

echo "== fuzz: findings"
findings=0
for target in "${targets[@]}"; do
  work="$build/fuzz-work/$target"
  for artifact in "$work"/artifacts/*; do
    [ -f "$artifact" ] || continue
    findings=$((findings + 1))
    report="$artifact.report"
    if "$build/fuzz/fuzz_$target" "${limits[@]}" "$artifact" >"$report" 2>&1; then
      echo "flaky   $target/${artifact##*/}: does not reproduce (a timeout under load?)"
      continue
    fi
    if item=$(known_item "$target" "$report") && [ -n "$item" ]; then
      echo "KNOWN   $target/${artifact##*/}: $item"
      continue
    fi
    mkdir -p "$build/findings/$target"
    cp "$artifact" "$report" "$build/findings/$target/"
    echo "NEW     $target/${artifact##*/} (saved in $build/findings/$target/):"
    grep -E 'ERROR|SUMMARY|#[0-9]+ ' "$report" | head -20
    failed=1
  done
done
[ "$findings" -eq 0 ] && echo "none"

if [ "$failed" -ne 0 ]; then
  echo "fuzz: FAILED: a new crash (above). Fix it, or save the input under fuzz/crashes/TARGET/" \
    "(replayed by tests/fuzz/ and this script) and, while the fix is under way, list it in $known"
  exit 1
fi
echo "fuzz: passed"
