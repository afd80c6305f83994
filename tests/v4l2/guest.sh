#!/bin/bash
# The V4L2 tests, inside the qemu guest (chrooted into the host's read-only
# root; /tmp is the guest's own tmpfs). Started by init.sh with TF_BUILD,
# TF_SOURCE, TF_MODULES (the prepared kernel tree), TF_TESTS, TF_DATA.
# Prints "TFTEST PASS|FAIL|SKIP <name> <detail>" lines for run-qemu.sh.
#
# Devices: vivid capture /dev/video0 (input 0 webcam, 2 S-Video), vivid
# output /dev/video1 (output 0 S-Video); v4l2loopback /dev/video10
# (exclusive_caps=1) and /dev/video11 (exclusive_caps=0), toonface's
# virtual camera; v4l2loopback /dev/video12 (exclusive_caps=1), an MJPEG
# webcam that ffmpeg writes (group mjpeg).
set -u
export TMPDIR=/tmp
cd /tmp || exit 1
# Every TF_* setting of the host-side run (run-qemu.sh), copied by init.sh.
# shellcheck disable=SC1091
[ -r /tmp/tf.env ] && . /tmp/tf.env

toonface="$TF_BUILD/daemon/toonface"
# The model caches run-qemu.sh made natively (read-only here: a toonface
# that found them stale would parse the models and warn, not fail).
[ -d "$TF_REFS/cache/toonface" ] && export XDG_CACHE_HOME="$TF_REFS/cache"
guest_tests="$TF_BUILD/tests/v4l2/v4l2_guest_tests"
frame_check="$TF_BUILD/tests/v4l2/v4l2_frame_check"
stall_probe="$TF_BUILD/tests/v4l2/v4l2_stall_probe"
cap=/dev/video0
out=/dev/video1
excl=/dev/video10
shared=/dev/video11
mjpeg_cam=/dev/video12

# Every time limit here is lim(N): N seconds, about what a step took at
# most on a host busy with other jobs, times TF_TIME_SCALE (default 3). The
# guest's vCPUs are host threads: a loaded host slows the whole guest, and
# a limit ends only a step that hangs (a passing step never waits for it),
# so a generous one costs nothing. Nothing here is judged by how fast it
# ran: the speed group measures that.
lim() { echo $(($1 * ${TF_TIME_SCALE:-3})); }
# (each line ends with the guest's uptime, for the suite's timing)
pass() { echo "TFTEST PASS $1 ${*:2} [$(uptime_s) s]"; }
fail() { echo "TFTEST FAIL $1 ${*:2} [$(uptime_s) s]"; }
skip() { echo "TFTEST SKIP $1 ${*:2} [$(uptime_s) s]"; }
want() { [[ " $TF_TESTS " == *" all "* || " $TF_TESTS " == *" $1 "* ]]; }
mp() { modprobe -d "$TF_MODULES" "$@"; }
uptime_s() { cut -d' ' -f1 /proc/uptime; }

load_vivid() {
  # node_types 0x101: one video capture and one video output node. Its
  # error-injection controls stay on: "Disconnect" is the camera-loss test.
  mp vivid n_devs=1 node_types=0x101 vid_cap_nr=0 vid_out_nr=1 &&
    wait_node "$cap" && wait_node "$out"
}
load_loopback() {
  mp v4l2loopback devices=3 video_nr=10,11,12 exclusive_caps=1,0,1 \
    card_label=toonface-exclusive,toonface-shared,mjpeg-webcam max_buffers=4 &&
    wait_node "$excl" && wait_node "$shared" && wait_node "$mjpeg_cam"
}
# max_buffers=4, what toonface's capture and v4l2-ctl request: a reader
# asking fewer than max_buffers is what races a writer in 0.12.7 (README).
# v4l2loopback offers a capture device (exclusive_caps=1: says it is one at
# all; both: has a format to negotiate) only once a writer has written its
# first frame; toonface logs "running" before its first render, so a reader
# started at once got ENODEV "Not a video capture device" from ffmpeg. Its
# sysfs "format" attribute is empty until then (read without opening the
# device, which would not change the state either).
wait_writer() { # DEV [TIMEOUT_S]
  local attr="/sys/class/video4linux/${1#/dev/}/format" format=""
  local deadline=$((SECONDS + $(lim "${2:-60}")))
  while [ $SECONDS -lt $deadline ]; do
    format=$(cat "$attr" 2>/dev/null)
    [ -n "$format" ] && echo "TFTEST INFO $1 has a writer: $format at $(uptime_s) s" && return 0
    sleep 0.2
  done
  echo "TFTEST INFO $1 got no frame within ${2:-60} s" >&2
  return 1
}
wait_node() {
  for _ in $(seq 50); do
    [ -c "$1" ] && return 0
    sleep 0.1
  done
  echo "no device node $1" >&2
  return 1
}

# toonface run in the background with a config made from the arguments;
# sets tf_pid and tf_log. Waits until it logs "running".
# The camera runs at 5 fps (tf_input_fps): under TCG the tracker, busy with
# every camera frame, takes the CPU the renderer needs. Measured with the
# speed group (-cpu max -smp 2 MTTCG, 640x480 out, no readers): 3.2-3.7 fps
# rendered with the camera at 30 fps, 4.4 fps at 5 fps; the renderer alone
# (bench_render) does 4.0 fps. The tests here need frames, not tracking.
start_toonface() { # NAME INPUT OUT_SIZE FORMAT TARGET...
  local name=$1 input=$2 size=$3 format=$4 tf_input_size=${tf_input_size:-640x480}
  shift 4
  local targets=""
  for t in "$@"; do targets+="\"v4l2:$t\", "; done
  cat >"/tmp/$name.toml" <<EOF
[input]
source = "$input"
width = ${tf_input_size%x*}
height = ${tf_input_size#*x}
fps = ${tf_input_fps:-5}
timeout_ms = $(lim 2000)
reopen_interval_ms = ${tf_reopen_ms:-500}
[output]
width = ${size%x*}
height = ${size#*x}
fps = 30
targets = [${targets%, }]
v4l2_format = "$format"
[log]
level = "info"
${tf_extra_toml:-}
EOF
  tf_log="/tmp/$name.log"
  # shellcheck disable=SC2086 # TF_GUEST_ENV / tf_extra_env: NAME=VALUE words
  # shellcheck disable=SC2086 # tf_run_args: extra words for `toonface run`
  env ${TF_GUEST_ENV:-} ${tf_extra_env:-} "$toonface" run --config "/tmp/$name.toml" ${tf_run_args:-} \
    >"$tf_log" 2>&1 &
  tf_pid=$!
  # When a reader had first got frames (report_check_n) and when the stop
  # was asked: the span check_ticks holds the output's report to.
  frame_read_at=""
  tf_stop_at=""
  # How late the guest wakes any sleeper meanwhile (see check_ticks).
  probe_pid=""
  if [ -x "$stall_probe" ]; then
    "$stall_probe" >"/tmp/$name.stalls" 2>&1 &
    probe_pid=$!
  fi
  echo "TFTEST INFO $name: toonface started at $(uptime_s) s ($(date +%T.%3N))"
  # Loading dlib's model and compiling llvmpipe's shaders is slow under
  # emulation; a deadline in seconds, not in polls (each poll is slow too).
  local deadline=$((SECONDS + ${TF_START_TIMEOUT_S:-$(lim 90)}))
  while [ $SECONDS -lt $deadline ]; do
    if grep -q -E '(\]|info:) running$' "$tf_log" 2>/dev/null; then
      echo "TFTEST INFO $name: toonface running at $(uptime_s) s"
      # Where the start went: the time of each log line up to "running"
      # (the process started at the first INFO line's uptime).
      echo "TFTEST INFO $name: start log: $(sed -n '1,/ running$/p' "$tf_log" |
        sed -n 's/^[0-9-]* \([0-9:.]*\) [a-z]*: \(.\{0,40\}\).*/\1 \2;/p' | tr '\n' ' ')"
      return 0
    fi
    kill -0 "$tf_pid" 2>/dev/null || break
    sleep 0.5
  done
  echo "toonface did not start:" >&2
  tail -n 5 "$tf_log" >&2
  stop_toonface
  return 1
}
stop_toonface() {
  [ -n "${tf_pid:-}" ] || return 0
  tf_stop_at=$(uptime_s)
  kill -TERM "$tf_pid" 2>/dev/null
  local deadline=$((SECONDS + $(lim 15)))
  while [ $SECONDS -lt $deadline ] && kill -0 "$tf_pid" 2>/dev/null; do sleep 0.3; done
  kill -KILL "$tf_pid" 2>/dev/null
  wait "$tf_pid" 2>/dev/null
  tf_pid=""
  if [ -n "${probe_pid:-}" ]; then
    kill -TERM "$probe_pid" 2>/dev/null
    wait "$probe_pid" 2>/dev/null
    probe_pid=""
  fi
}


# --- groups -----------------------------------------------------------------

test_rig() {
  if load_vivid && load_loopback; then
    pass rig.modules "vivid and v4l2loopback loaded at $(uptime_s) s"
  else
    fail rig.modules "$(dmesg | tail -n 3 | tr '\n' ' ')"
    return 1
  fi
  # The webcam input has the discrete sizes the capture tests ask for.
  v4l2-ctl -d "$cap" --set-input 0 >/dev/null
}

test_capture() {
  v4l2-ctl -d "$cap" --set-input 0 >/dev/null
  TF_VIVID_CAPTURE=$cap timeout "$(lim 120)" "$guest_tests" --gtest_color=no \
    ${TF_CAPTURE_FILTER:+--gtest_filter="$TF_CAPTURE_FILTER"} >/tmp/capture.out 2>&1
  local rc=$?
  sed -n 's/^\[ info \] /  /p' /tmp/capture.out
  local line
  while read -r line; do
    case "$line" in
      "[       OK ] "*) pass "capture.${line#\[       OK \] }" ;;
      "[  FAILED  ] "*" ms)") fail "capture.${line#\[  FAILED  \] }" ;;
      "[  SKIPPED ] "*" ms)") skip "capture.${line#\[  SKIPPED \] }" ;;
    esac
  done </tmp/capture.out
  if [ $rc -ne 0 ]; then
    fail capture.exit "v4l2_guest_tests exited $rc"
    grep -A 6 'Failure' /tmp/capture.out | head -n 60
  fi
}

# The MJPEG webcam: 1280x720 and 1920x1080 MJPEG, what the webcams people
# buy deliver (vivid has no MJPEG). run-qemu.sh made, for each size of
# TF_MJPEG_SIZES, a 10-frame MJPEG clip of video14.wmv (a face; each frame
# differs from the others) and the clip's frames as ffmpeg decodes them on
# the host (raw BGR24). Here ffmpeg plays the clip in a loop at its 30 fps
# (-re) into /dev/video12, JPEG by JPEG (-c:v copy: v4l2loopback's format
# is MJPG), and toonface's capture (open_v4l2_source, what a v4l2:/dev/videoN
# input uses) reads it: LoopbackMjpeg in capture_test.cpp checks that MJPEG
# is negotiated at that size, that each frame it reads (150, or as many as
# come in 10 s: TF_MJPEG_FRAMES, TF_MJPEG_SECONDS) is one of the clip's
# (mean absolute difference <= 2 of 255 from the host's decode of the same
# JPEG, sampled on an 8-pixel grid) in the clip's order, and measures the
# rate: frames delivered per second from the first to the last, with the
# writer's rate and the capture thread's CPU time per frame. The rate is
# judged (>= TF_MJPEG_MIN_FPS) only where the guest has a real CPU
# (TF_QEMU_ACCEL=kvm: 25 fps, as the suite's other rate checks at 30):
# under TCG the JPEG decode and conversion cost 30-70 times their native
# time (measured 88-190 ms of CPU a 1280x720 frame, 250-460 ms at
# 1920x1080, on a 2-core host busy with other jobs; the decode alone takes
# 3 and 6 ms natively), so no emulated run can show 30 fps (6-12 and 2-4
# fps measured) and the figure is reported, not judged. ffmpeg is the host's (the guest runs chrooted in
# the host's root), started afresh for each size: v4l2loopback takes a new
# format once its last user closed it.
test_mjpeg() {
  local size clip ref feeder attr format min_fps=${TF_MJPEG_MIN_FPS:-}
  if [ -z "$min_fps" ]; then
    case "${TF_QEMU_ACCEL:-tcg}" in
      kvm*) min_fps=25 ;;
      *) min_fps=0 ;;
    esac
  fi
  local judged="rate judged: >= $min_fps fps"
  [ "$min_fps" = 0 ] && judged="rate reported, not judged (emulated CPU; TF_MJPEG_MIN_FPS judges it)"
  attr="/sys/class/video4linux/${mjpeg_cam#/dev/}/format"
  for size in ${TF_MJPEG_SIZES:-1280x720 1920x1080}; do
    clip="$TF_REFS/mjpeg-$size.mkv"
    ref="$TF_REFS/mjpeg-$size.bgr"
    if [ ! -f "$clip" ] || [ ! -f "$ref" ]; then
      fail "mjpeg.$size" "no clip $clip or reference $ref (run-qemu.sh makes them)"
      continue
    fi
    ffmpeg -nostdin -loglevel error -re -stream_loop -1 -i "$clip" -c:v copy \
      -f v4l2 "$mjpeg_cam" 2>"/tmp/mjpeg-feed-$size.err" &
    feeder=$!
    if ! wait_writer "$mjpeg_cam"; then
      fail "mjpeg.$size" "ffmpeg wrote no frame: $(tail -n 2 "/tmp/mjpeg-feed-$size.err" | tr '\n' ' ')"
      kill "$feeder" 2>/dev/null
      wait "$feeder" 2>/dev/null
      continue
    fi
    format=$(cat "$attr" 2>/dev/null)
    echo "TFTEST INFO mjpeg.$size: $mjpeg_cam is $format"
    TF_MJPEG_CAPTURE=$mjpeg_cam TF_MJPEG_SIZE=$size TF_MJPEG_REFERENCE=$ref \
      TF_MJPEG_MIN_FPS=$min_fps TF_MJPEG_FRAMES=${TF_MJPEG_FRAMES:-150} \
      TF_MJPEG_SECONDS=${TF_MJPEG_SECONDS:-10} timeout "$(lim 120)" \
      "$guest_tests" --gtest_color=no --gtest_filter='LoopbackMjpeg.*' >"/tmp/mjpeg-$size.out" 2>&1
    local rc=$?
    kill "$feeder" 2>/dev/null
    wait "$feeder" 2>/dev/null
    local info
    info=$(sed -n 's/^\[ info \] //p' "/tmp/mjpeg-$size.out" | tr '\n' ' ')
    if [ $rc -eq 0 ] && grep -q '^\[       OK \] LoopbackMjpeg' "/tmp/mjpeg-$size.out"; then
      pass "mjpeg.$size" "$info; $judged"
    else
      fail "mjpeg.$size" "v4l2_guest_tests exited $rc: ${info:-no rate measured}; $judged"
      grep -A 6 'Failure' "/tmp/mjpeg-$size.out" | head -n 40
      tail -n 3 "/tmp/mjpeg-feed-$size.err"
    fi
  done
}

# The daemon on the MJPEG webcam (group mjpegrun, in "all", not in CI): ffmpeg
# feeds the TF_MJPEG_RUN_SIZE (default 1280x720) clip as in test_mjpeg but
# at 5 fps (-itsscale 6), the camera rate of the other groups, and
# `toonface run` takes v4l2:/dev/video12 as its camera for TF_MJPEG_RUN_S
# (default 25) seconds after it logs "running". It must open the camera as MJPEG at
# that size (its "input:" line) and find the clip's face (tracked > 0% of
# the frames analysed, with at least 10 captured); the capture rate
# (captured / the run's seconds) and the output report are printed, not
# judged (measured: 92 frames over a 28 s run, 3.3 fps, the face tracked
# on 29% of the frames analysed, output 27.7 fps). Fed at 30 fps the
# decode wanted more than both vCPUs, which the tracker and llvmpipe
# share: 23-27 frames captured over 25 s, the face tracked on 4-26%, and
# once a single frame written in 15 s (on a host busy with other jobs).
test_mjpegrun() {
  local size=${TF_MJPEG_RUN_SIZE:-1280x720} feeder line captured wall tracked
  local clip="$TF_REFS/mjpeg-$size.mkv"
  [ -f "$clip" ] || {
    fail "mjpegrun.$size" "no clip $clip (run-qemu.sh makes it when TF_MJPEG_SIZES has $size)"
    return
  }
  render_reference 640x480
  ffmpeg -nostdin -loglevel error -re -stream_loop -1 -itsscale 6 -i "$clip" -c:v copy \
    -f v4l2 "$mjpeg_cam" 2>/tmp/mjpegrun-feed.err &
  feeder=$!
  if ! wait_writer "$mjpeg_cam"; then
    fail "mjpegrun.$size" "ffmpeg wrote no frame: $(tail -n 2 /tmp/mjpegrun-feed.err | tr '\n' ' ')"
    kill "$feeder" 2>/dev/null
    wait "$feeder" 2>/dev/null
    return
  fi
  if ! tf_input_size=$size tf_input_fps=5 tf_extra_toml=$'[avatar]\ncalibrate_s = 0.0' \
    start_toonface mjpegrun "v4l2:$mjpeg_cam" 640x480 yuyv "$excl"; then
    fail "mjpegrun.$size" "toonface did not start: $(tail -n 3 "$tf_log" | tr '\n' ' ')"
    kill "$feeder" 2>/dev/null
    wait "$feeder" 2>/dev/null
    return
  fi
  sleep "${TF_MJPEG_RUN_S:-25}"
  stop_toonface
  kill "$feeder" 2>/dev/null
  wait "$feeder" 2>/dev/null
  grep -E 'input: |frames: |output: written' "$tf_log" | sed 's/^/  /'
  if grep -q "input: $mjpeg_cam (.*MJPG $size " "$tf_log"; then
    pass "mjpegrun.$size.input" "$(grep -o 'input: .*' "$tf_log" | head -n1)"
  else
    fail "mjpegrun.$size.input" "not MJPG $size: $(grep -o 'input: .*' "$tf_log" | head -n1)"
  fi
  line=$(grep -o 'frames: .*' "$tf_log" | tail -n1)
  captured=$(echo "$line" | sed -n 's/.*captured \([0-9]*\).*/\1/p')
  tracked=$(echo "$line" | sed -n 's/.*tracked \([0-9.]*\)%.*/\1/p')
  wall=$(echo "$line" | sed -n 's/.*; \([0-9.]*\) s$/\1/p')
  local rate
  rate=$(awk -v c="${captured:-0}" -v w="${wall:-0}" 'BEGIN {printf "%.1f", (w > 0 ? c / w : 0)}')
  if [ -n "$captured" ] && [ "$captured" -ge 10 ] && awk -v t="${tracked:-0}" 'BEGIN {exit !(t > 0)}'; then
    pass "mjpegrun.$size.tracked" "captured $captured over the run's $wall s ($rate fps, its start included; not judged), face tracked on $tracked% of the frames analysed"
  else
    fail "mjpegrun.$size.tracked" "${line:-no frame report} (wanted >= 10 captured and the face tracked)"
  fi
  echo "TFTEST INFO mjpegrun.$size $(grep -o 'output: written .*' "$tf_log" | tail -n1)"
}

# The avatar toonface shows with no face (vivid's colour bars have none).
# run-qemu.sh rendered them on the host (the same binary, at native speed).
render_reference() { # SIZE -> /tmp/ref-SIZE.rgb (raw RGB24)
  [ -f "/tmp/ref-$1.rgb" ] || cp "$TF_REFS/ref-$1.rgb" "/tmp/ref-$1.rgb"
}

# One toonface writing to both loopback devices; ffmpeg and v4l2-ctl read
# 60+ frames from each, and every frame is compared with the rendered avatar.
vcam_case() { # FORMAT SIZE
  local format=$1 size=$2 name="vcam.$1.$2"
  local pixfmt=yuyv422
  [ "$format" = i420 ] && pixfmt=yuv420p
  render_reference "$size" || {
    fail "$name" "toonface render failed"
    return
  }
  start_toonface "vcam-$format-$size" "v4l2:$cap" "$size" "$format" "$excl" "$shared" || {
    fail "$name" "toonface did not start"
    return
  }
  # A reader needs 60 frames: 1280x720 renders at ~1 fps under TCG (a 60 s
  # limit killed v4l2-ctl at 1.29 fps), 640x480 at 2-4 fps.
  local limit
  limit=$(lim 60)
  [ "$size" = 1280x720 ] && limit=$(lim 150)
  local dev label
  local devices="$excl $shared"
  [ "${TF_VCAM_DEVICES:-both}" = exclusive ] && devices=$excl
  for dev in $devices; do
    label=exclusive
    [ "$dev" = "$shared" ] && label=shared
    wait_writer "$dev" || {
      fail "$name.$label" "toonface wrote no frame to $dev"
      continue
    }
    rm -f /tmp/ff.rgb /tmp/ctl.raw /tmp/ctl.rgb
    # CI reads the shared node with v4l2-ctl only (TF_VCAM_SHARED_READERS):
    # ffmpeg's read there costs 25-30 s under TCG and is the same read path.
    if [ "$label" = exclusive ] || [[ " ${TF_VCAM_SHARED_READERS:-ffmpeg v4l2-ctl} " == *" ffmpeg "* ]]; then
      if timeout "$limit" ffmpeg -nostdin -loglevel error -y -f v4l2 -i "$dev" -frames:v 60 \
        -f rawvideo -pix_fmt rgb24 /tmp/ff.rgb 2>/tmp/ff.err; then
        report_check "$name.$label.ffmpeg" /tmp/ff.rgb "$size"
      else
        fail "$name.$label.ffmpeg" "ffmpeg failed: $(tail -n 2 /tmp/ff.err | tr '\n' ' ')"
      fi
    fi
    # v4l2-ctl's raw frames are checked as they are (frame_check converts
    # them): an ffmpeg to convert them would cost seconds to start under TCG.
    if timeout "$limit" v4l2-ctl -d "$dev" --stream-mmap --stream-count=60 --stream-to=/tmp/ctl.raw \
      >/dev/null 2>/tmp/ctl.err; then
      report_check "$name.$label.v4l2-ctl" /tmp/ctl.raw "$size" "$pixfmt"
    else
      fail "$name.$label.v4l2-ctl" "v4l2-ctl failed: $(tail -n 2 /tmp/ctl.err | tr '\n' ' ')"
    fi
  done
  # CI: the compliance checks on this toonface, rather than a start of its own.
  [ "${TF_VCAM_COMPLIANCE:-0}" = 1 ] && compliance_checks "$format" "$size"
  stop_toonface
  grep -E 'frames: ' "$tf_log" | sed 's/^/  /'
}
report_check() { report_check_n "$1" "$2" "$3" 60 "${4:-rgb24}"; }
report_check_n() { # NAME FRAMES SIZE MIN_FRAMES [PIXFMT: rgb24 yuyv422 yuv420p]
  local summary
  frame_read_at=${frame_read_at:-$(uptime_s)}
  if summary=$("$frame_check" --frames "$2" --size "$3" --reference "/tmp/ref-$3.rgb" \
    --pixfmt "${5:-rgb24}" --min-frames "$4" --max-mean-diff 6 2>&1); then
    pass "$1" "$summary"
  else
    fail "$1" "$(echo "$summary" | tr '\n' ' ')"
  fi
}

test_vcam() {
  local format size
  for format in ${TF_VCAM_FORMATS:-yuyv i420}; do
    for size in ${TF_VCAM_SIZES:-640x480 1280x720}; do
      vcam_case "$format" "$size"
    done
  done
}

# 4. "keeps writing at 30 fps throughout", judged so that a busy machine
# cannot fail it: every output tick from the first write to the stop is
# accounted for, as the host tests do (tests/pipeline/output_rate_test.cpp).
# From the output thread's report at stop (daemon/pipeline_output.hpp):
#   "output: written W at F fps over T s (slowest whole second S of N,
#    second I), repeated P (renderer late), missed ticks M"
# W counts the ticks written (fresh or repeated: a repeat is the previous
# frame again) and M the ticks the thread itself woke too late for, so W + M
# must be the ticks the clock gave over T s, 1 + T * 30 (within 3 + 1%: the
# last write's own lateness is not a tick; T has two decimals), and T must
# cover the run, from when a reader had got frames (so after the first
# write) to when the stop was asked (stop_toonface): a writer that gives up
# without counting it fails; one that a saturated guest makes late counts
# its misses and passes. The rate figures (F, S, the misses) depend on how
# busy the host is (the emulated guest's vCPUs are host threads): printed
# here, and measured as a benchmark by the speed group.
check_ticks() { # NAME LOG [FPS]
  local line written span repeated missed fps=${3:-30}
  line=$(grep -o 'output: written .*' "$2" | tail -n1)
  written=$(echo "$line" | awk '{print $3}')
  span=$(echo "$line" | sed -n 's/.* over \([0-9.]*\) s .*/\1/p')
  repeated=$(echo "$line" | sed -n 's/.*repeated \([0-9]*\) .*/\1/p')
  missed=$(echo "$line" | sed -n 's/.*missed ticks \([0-9]*\).*/\1/p')
  # The guest's own wake-up lateness over the same run (v4l2_stall_probe):
  # stalls there are the emulation's, not toonface's.
  local stalls
  stalls=$(cat "${2%.log}.stalls" 2>/dev/null)
  echo "TFTEST INFO $1 guest ${stalls:-stalls: not measured} (while toonface ran)"
  if [ -z "$written" ] || [ -z "$span" ] || [ -z "$repeated" ] || [ -z "$missed" ]; then
    fail "$1" "no output report in the log: ${line:-none}"
    return
  fi
  local verdict
  verdict=$(awk -v w="$written" -v t="$span" -v p="$repeated" -v m="$missed" -v f="$fps" \
    -v seen="${frame_read_at:-}" -v stop="${tf_stop_at:-}" 'BEGIN {
      ticks = 1 + t * f
      tolerance = 3 + ticks / 100
      d = w + m - ticks
      printf "%d written (%d of them repeats) + %d missed = %d of the clock'"'"'s %.0f ticks over %.2f s", w, p, m, w + m, ticks, t
      if (seen != "" && stop != "") printf "; a reader done to the stop asked: %.2f s", stop - seen
      if (w < 2 || p > w) { print " (no writes, or more repeats than writes)"; exit 1 }
      if (d > tolerance || d < -tolerance) { printf " (more than %.0f apart: ticks lost or made up)\n", tolerance; exit 1 }
      if (seen != "" && stop != "" && t < stop - seen - 0.5) { print " (the writes stopped before the run did)"; exit 1 }
      print ""
    }')
  local rc=$?
  echo "TFTEST INFO $1 figures (not judged): ${line#output: }"
  if [ $rc -eq 0 ]; then pass "$1" "$verdict"; else fail "$1" "$verdict"; fi
}
# Lines a healthy run should not have (the expected ones are filtered out).
check_quiet() { # NAME LOG [ALLOWED_REGEX]
  local bad
  bad=$(grep -E ' (warn|error|critical): ' "$2" | grep -v -E "${3:-^$}")
  if [ -z "$bad" ]; then pass "$1" "no warnings or errors logged"; else fail "$1" "$(echo "$bad" | head -n 3 | tr '\n' ' ')"; fi
}

# v4l2-ctl reads N frames from DEV (within TIMEOUT_S); prints the rate over
# the wall time from its first frame (it prints a "<" as each arrives) to its
# last. (v4l2-ctl's own fps figures count the buffers v4l2loopback had queued
# before it started; its start, 0.5-1.5 s under emulation, once made a
# 150-frame read 23 fps over the whole run, so it is left out.)
reader_rate() { # DEV N TIMEOUT_S
  local t0 t1 reader out=/tmp/reader-rate.out
  : >"$out"
  t0=$(uptime_s)
  timeout "$3" v4l2-ctl -d "$1" --stream-mmap --stream-count=$(($2 + 1)) --stream-to=/dev/null \
    >"$out" 2>&1 &
  reader=$!
  while kill -0 "$reader" 2>/dev/null && ! grep -q '<' "$out"; do sleep 0.05; done
  grep -q '<' "$out" && t0=$(uptime_s)
  if wait "$reader"; then
    t1=$(uptime_s)
    awk -v a="$t0" -v b="$t1" -v n="$2" 'BEGIN {printf "%.1f fps over %.2f s", n / (b - a), b - a}'
  else
    tail -n 2 "$out" | tr '\n' ' '
    return 1
  fi
}

# 4. Readers come and go while toonface writes: one starts late, stops, a
# second starts later; both get the avatar, and every output tick is
# accounted for (check_ticks).
test_consumers() {
  render_reference 640x480
  start_toonface consumers "v4l2:$cap" 640x480 yuyv "$excl" || {
    fail consumers "toonface did not start"
    return
  }
  wait_writer "$excl"
  sleep 2
  # The first reader is ffmpeg, the second v4l2-ctl (its raw YUYV checked as
  # it is): another client's open after the first one's close, without a
  # second ffmpeg start (15-25 s under TCG).
  rm -f /tmp/c.rgb /tmp/c.raw
  if timeout "$(lim 30)" ffmpeg -nostdin -loglevel error -y -f v4l2 -i "$excl" -frames:v 30 \
    -f rawvideo -pix_fmt rgb24 /tmp/c.rgb 2>/tmp/c.err; then
    report_check_n consumers.reader1 /tmp/c.rgb 640x480 30
  else
    fail consumers.reader1 "ffmpeg failed: $(tail -n 2 /tmp/c.err | tr '\n' ' ')"
  fi
  sleep 2
  if timeout "$(lim 30)" v4l2-ctl -d "$excl" --stream-mmap --stream-count=30 --stream-to=/tmp/c.raw \
    >/dev/null 2>/tmp/c.err; then
    report_check_n consumers.reader2 /tmp/c.raw 640x480 30 yuyv422
  else
    fail consumers.reader2 "v4l2-ctl failed: $(tail -n 2 /tmp/c.err | tr '\n' ' ')"
  fi
  sleep 2
  # A third reader takes 150 frames in a row; how fast it got them is a
  # figure (reported here, judged by no test: a reader under emulation on a
  # busy host may be what is slow; the speed group measures it).
  local got
  if got=$(reader_rate "$excl" 150 "$(lim 30)"); then
    pass consumers.reader3 "v4l2-ctl got 150 frames in a row ($got; not judged)"
  else
    fail consumers.reader3 "v4l2-ctl did not get 150 frames within $(lim 30) s: $got"
  fi
  stop_toonface
  check_ticks consumers.ticks "$tf_log"
  check_quiet consumers.log "$tf_log"
}

# 5. Hotplug: toonface starts with no camera (vivid not loaded): it runs,
# says once that it waits, writes the idle avatar, and captures when vivid
# is loaded. Then the camera goes away under it (vivid's Disconnect control,
# then the module is removed) and comes back (module loaded again): toonface
# logs the loss once, keeps writing the idle avatar, and captures again.
# vivid's Disconnect makes every ioctl on the open fd fail with ENODEV and
# re-registers the device as soon as its last user closes it (vivid-core.c,
# vivid_fop_release): a toonface that lets the device go on the error
# (daemon/io/v4l2_source.cpp) sees it come back at its next reopen, and then
# holds it again. So the module can go only in the reopen interval, here
# 3 s; rmmod is tried every 0.2 s from the Disconnect on, and succeeds only
# if toonface closed the fd and unmapped its buffers.
test_loss() {
  render_reference 640x480
  local gone=no
  for _ in $(seq 25); do
    modprobe -d "$TF_MODULES" -r vivid 2>/dev/null && [ ! -e "$cap" ] && gone=yes && break
    sleep 0.2
  done
  [ $gone = yes ] || echo "TFTEST INFO loss: vivid could not be removed before the start"
  tf_reopen_ms=3000 start_toonface loss "v4l2:$cap" 640x480 yuyv "$excl" || {
    fail loss "toonface did not start"
    return
  }
  if [ $gone = yes ]; then
    wait_writer "$excl" && grep -q 'waiting for the camera' "$tf_log" &&
      pass loss.start_without_camera "$(grep 'waiting for the camera' "$tf_log" | cut -c1-140)" ||
      fail loss.start_without_camera "no idle avatar or no 'waiting for the camera' line"
    load_vivid && v4l2-ctl -d "$cap" --set-input 0 >/dev/null
    local found=no
    local deadline=$((SECONDS + 15))
    while [ $SECONDS -lt $deadline ]; do
      grep -q 'input open' "$tf_log" && found=yes && break
      sleep 0.3
    done
    [ $found = yes ] && pass loss.hotplug "$(grep 'input open' "$tf_log" | cut -c1-120)" ||
      fail loss.hotplug "no 'input open' within 15 s of vivid appearing"
  fi
  wait_writer "$excl"
  sleep 1
  v4l2-ctl -d "$cap" --set-ctrl disconnect=1 2>/tmp/loss.err || fail loss.disconnect "$(cat /tmp/loss.err)"
  local removed=no
  local deadline=$((SECONDS + $(lim 10)))
  while [ $SECONDS -lt $deadline ]; do
    if modprobe -d "$TF_MODULES" -r vivid 2>/dev/null; then
      removed=yes
      break
    fi
    sleep 0.2
  done
  if [ $removed = yes ]; then
    pass loss.rmmod "vivid removed at $(uptime_s) s: toonface let the device go"
  else
    fail loss.rmmod "vivid stays in use after Disconnect: $(grep '^vivid ' /proc/modules)"
    echo "TFTEST INFO loss.rmmod toonface's fds: $(ls -l /proc/"$tf_pid"/fd 2>/dev/null | grep -o '/dev/[a-z0-9]*' | sort | uniq -c | tr '\n' ' ')"
    echo "TFTEST INFO loss.rmmod toonface's video maps: $(grep -c video /proc/"$tf_pid"/maps 2>/dev/null)"
    echo "TFTEST INFO loss.rmmod log: $(grep -E 'input|error' "$tf_log" | tail -n 4 | tr '\n' ' ')"
  fi
  # (v4l2-ctl, not ffmpeg: ffmpeg's start costs 15-20 s under TCG, and the
  # vcam and consumers groups have ffmpeg read this device already)
  rm -f /tmp/l.raw
  if timeout "$(lim 30)" v4l2-ctl -d "$excl" --stream-mmap --stream-count=30 --stream-to=/tmp/l.raw \
    >/dev/null 2>/tmp/l.err; then
    report_check_n loss.idle_avatar_while_lost /tmp/l.raw 640x480 30 yuyv422
  else
    fail loss.idle_avatar_while_lost "v4l2-ctl failed: $(tail -n 2 /tmp/l.err | tr '\n' ' ')"
  fi
  sleep 4 # a reopen attempt (every 3 s) against a missing device
  load_vivid && v4l2-ctl -d "$cap" --set-input 0 >/dev/null
  local back=no
  local deadline=$((SECONDS + $(lim 15)))
  while [ $SECONDS -lt $deadline ]; do
    grep -q 'input back' "$tf_log" && back=yes && break
    sleep 0.3
  done
  sleep 1
  kill -0 "$tf_pid" 2>/dev/null && pass loss.still_running "toonface kept running" ||
    fail loss.still_running "toonface exited"
  stop_toonface
  local lost_lines
  lost_lines=$(grep -c 'input lost' "$tf_log")
  [ "$lost_lines" -eq 1 ] && pass loss.logged_once "$(grep 'input lost' "$tf_log" | cut -c1-160)" ||
    fail loss.logged_once "$lost_lines 'input lost' lines"
  [ $back = yes ] && pass loss.resumed "$(grep 'input back' "$tf_log" | cut -c1-120)" ||
    fail loss.resumed "no 'input back' within $(lim 15) s of vivid returning"
  grep -q 'input losses 1;' "$tf_log" && pass loss.report "$(grep -o 'captured [0-9]*' "$tf_log")" ||
    fail loss.report "$(grep 'frames:' "$tf_log")"
  check_ticks loss.ticks "$tf_log"
  check_quiet loss.log "$tf_log" 'input lost'
}

# Why each v4l2-compliance failure on the virtual camera remains: read from
# its "fail:" lines (v4l2-compliance 1.22, v4l2loopback 0.12.7) with
# toonface writing. None is in what toonface sets (format, size, 30/1 rate);
# each is how v4l2loopback answers. A failure not listed here is new and is
# reported as unexplained (a FAIL of its own).
compliance_blame() { # PREFIX COMPLIANCE_OUTPUT
  local test why
  # (a pipe: the guest has no /dev/fd for bash's process substitution)
  sed -n 's/^[[:space:]]*\(test .*\): FAIL.*/\1/p' "$2" | while read -r test; do
    case "$test" in
      "test VIDIOC_QUERYCAP")
        why="v4l2loopback: with exclusive_caps=0 one node reports both video capture and video output in device_caps, which v4l2-compliance forbids (exclusive_caps=1, what Chrome needs, does not)" ;;
      "test for unlimited opens")
        why="v4l2loopback: a second open of the node gets other capabilities than the first (exclusive_caps switches a node between output and capture with its writer)" ;;
      "test VIDIOC_ENUM_FMT/FRAMESIZES/FRAMEINTERVALS" | "test VIDIOC_G_FMT")
        why="v4l2loopback: with a writer it drops V4L2_CAP_VIDEO_OUTPUT from the caps it reports but still answers ENUM_FMT/G_FMT for the output buffer type" ;;
      "test VIDIOC_G/S_PARM")
        why="v4l2loopback: lists frame intervals (ENUM_FRAMEINTERVALS) but its G_PARM capture.capability lacks V4L2_CAP_TIMEPERFRAME; the rate itself is toonface's 30/1 (v4l2-ctl --all)" ;;
      "test VIDIOC_REQBUFS/CREATE_BUFS/QUERYBUF")
        why="v4l2loopback: a buffer the reader requested and nobody has filled yet has no timestamp type (neither MONOTONIC nor COPY); toonface's write() cannot reach the reader's buffers" ;;
      *)
        fail "$1.unexplained" "$test: FAIL (not a known v4l2loopback limitation)"
        continue ;;
    esac
    echo "TFTEST INFO $1.remaining $test: $why"
  done
  # And each failed check by its place in v4l2-compliance 1.22's source, the
  # ones behind the tests above: a new failure inside a known test is not
  # excused by the test's name.
  sed -n 's/^[[:space:]]*fail: \([a-z0-9-]*\.cpp([0-9]*)\):.*/\1/p' "$2" | while read -r check; do
    case "$check" in
      "v4l2-compliance.cpp(680)" | "v4l2-compliance.cpp(736)") ;;       # QUERYCAP, unlimited opens
      "v4l2-test-formats.cpp(327)" | "v4l2-test-formats.cpp(623)") ;;   # ENUM_FMT, G_FMT
      "v4l2-test-formats.cpp(1290)") ;;                                 # G/S_PARM
      "v4l2-test-buffers.cpp(355)" | "v4l2-test-buffers.cpp(483)" | "v4l2-test-buffers.cpp(612)") ;;  # REQBUFS
      *) fail "$1.unexplained" "$check: a failed check that is not a known v4l2loopback limitation" ;;
    esac
  done
}

# 6. What browsers see: v4l2-ctl --all and v4l2-compliance on the virtual
# camera toonface writes to (held still while the checker runs, see below).
test_compliance() {
  local format size=640x480
  for format in ${TF_COMPLIANCE_FORMATS:-yuyv i420}; do
    start_toonface "compliance-$format" "v4l2:$cap" $size $format "$excl" "$shared" || {
      fail "compliance.$format" "toonface did not start"
      continue
    }
    compliance_checks "$format" "$size"
    stop_toonface
  done
}
# SIGSTOP toonface and wait until every thread of it is stopped (state T),
# so none is still inside a write() (at most 2 s).
hold_toonface() {
  kill -STOP "$tf_pid" 2>/dev/null || return
  local state
  for _ in $(seq 20); do
    state=$(cat /proc/"$tf_pid"/task/*/stat 2>/dev/null | awk '$3 != "T"' | wc -l)
    [ "$state" = 0 ] && return
    sleep 0.1
  done
  echo "TFTEST INFO toonface: not every thread stopped within 2 s"
}
# With toonface writing FORMAT at SIZE to both loopback devices.
compliance_checks() { # FORMAT SIZE
  local format=$1 size=$2 fourcc=YUYV
  [ "$format" = i420 ] && fourcc=YU12
  wait_writer "$excl"
  v4l2-ctl -d "$excl" --all >/tmp/all.txt 2>&1
  v4l2-ctl -d "$excl" --list-formats-ext >/tmp/fmts.txt 2>&1
  local problems=""
  grep -q 'Video Capture' /tmp/all.txt || problems+="no Video Capture capability; "
  grep -q "Width/Height *: ${size%x*}/${size#*x}" /tmp/all.txt || problems+="size is not $size; "
  grep -q "Pixel Format *: '$fourcc'" /tmp/all.txt || problems+="pixel format is not $fourcc; "
  grep -q 'Frames per second: 30.000' /tmp/all.txt || problems+="frame rate is not 30/1; "
  if [ -z "$problems" ]; then
    pass "compliance.$format.all" "$(grep -E 'Card type|Pixel Format|Frames per second' /tmp/all.txt | tr -s ' ' | tr '\n' ';')"
  else
    fail "compliance.$format.all" "$problems"
    sed 's/^/  /' /tmp/all.txt | head -n 60
  fi
  local dev label summary
  for dev in "$excl" "$shared"; do
    label=exclusive
    [ "$dev" = "$shared" ] && label=shared
    wait_writer "$dev" >/dev/null
    # toonface is held still (SIGSTOP) while v4l2-compliance runs: the
    # device keeps the format, size and rate toonface set, but no write()
    # races the checker's REQBUFS. In v4l2loopback 0.12.7 a reader's REQBUFS
    # with fewer buffers list_del()s the rest from outbufs_list without
    # locking out the writer, and the next write() (buffer_written ->
    # list_move_tail) hit "list_del corruption" and a kernel panic here once.
    hold_toonface
    timeout "$(lim 60)" v4l2-compliance -d "$dev" >/tmp/comp.txt 2>&1
    kill -CONT "$tf_pid" 2>/dev/null
    summary=$(grep -E '^Total' /tmp/comp.txt | tail -n1)
    echo "TFTEST INFO compliance.$format.$label.v4l2-compliance ${summary:-no summary}"
    # Each failure: the check's "fail: FILE(LINE): what" and its test's
    # "test NAME: FAIL" line, and the warnings.
    grep -E 'fail:|: FAIL|warn:' /tmp/comp.txt | grep -v -E 'may or may not be a problem|mail-archive' |
      head -n 40 | tr -s ' \t' ' ' | sed "s/^/TFTEST INFO compliance.$format.$label.detail /"
    compliance_blame "compliance.$format.$label" /tmp/comp.txt
    [ -n "$summary" ] && pass "compliance.$format.$label.v4l2-compliance-ran" "$summary" ||
      fail "compliance.$format.$label.v4l2-compliance-ran" "$(tail -n 3 /tmp/comp.txt | tr '\n' ' ')"
  done
}

# 3. The whole path: a face on vivid's output, looped to its capture input
# -> toonface (v4l2:/dev/video0) -> v4l2loopback -> ffmpeg; the avatar's
# yaw follows the face. run-qemu.sh took three frames of video14.wmv whose
# yaw the CLM reference gives (face-poses.txt: "YAW FILE", YUYV 720x480)
# and drew its avatar at yaws -30..30 (ref-N-yaw-Y.rgb). Each pose is
# played (looped) into the output for a while, then ffmpeg reads frames of
# the avatar; v4l2_frame_check --segment says which yaw each frame shows
# and whether those follow the faces' (see frame_check.cpp). Under
# emulation the tracker and renderer make a few frames a second, so a
# pose is held (TF_FACE_SETTLE_S, and TF_FACE_SETTLE_FRAMES tracked frames)
# until toonface has acquired the face and the avatar has eased to it,
# rather than streamed as a moving video whose frames could not be matched
# to what the reader got.
# vivid loops output to capture only S-Video to S-Video with the same
# standard, size, format and field: NTSC 720x480 YUYV interlaced on both.
# Tracking JSON lines in, "tracked T/N, median yaw Y pitch P roll R".
track_summary() {
  awk '{
      n++
      if ($0 !~ /"tracked":true/) next
      t++
      for (i = 1; i <= 3; i++) {
        key = i == 1 ? "yaw" : i == 2 ? "pitch" : "roll"
        if (match($0, "\"" key "\":-?[0-9.]+")) v[key, t] = substr($0, RSTART + length(key) + 3, RLENGTH - length(key) - 3) + 0
      }
    }
    function median(key,   k, m, a, j, x) {
      for (k = 1; k <= t; k++) a[k] = v[key, k]
      for (k = 2; k <= t; k++) { x = a[k]; for (j = k - 1; j >= 1 && a[j] > x; j--) a[j + 1] = a[j]; a[j + 1] = x }
      return t ? a[int((t + 1) / 2)] : "-"
    }
    END { printf "tracked %d/%d, median yaw %s pitch %s roll %s", t, n, median("yaw"), median("pitch"), median("roll") }'
}
test_face() {
  local poses="$TF_REFS/face-poses.txt"
  [ -f "$poses" ] || {
    skip face "no face frames (video14.wmv not in the test data)"
    return
  }
  local setup=/tmp/face-setup.err
  if ! { v4l2-ctl -d "$cap" --set-input 2 && v4l2-ctl -d "$cap" -s ntsc &&
    v4l2-ctl -d "$out" --set-output 0 && v4l2-ctl -d "$out" -s ntsc &&
    v4l2-ctl -d "$cap" --set-fmt-video=width=720,height=480,pixelformat=YUYV,field=interlaced &&
    v4l2-ctl -d "$out" --set-fmt-video-out=width=720,height=480,pixelformat=YUYV,field=interlaced &&
    v4l2-ctl -d "$cap" --set-ctrl loop_video=1 && v4l2-ctl -d "$cap" --set-ctrl osd_text_mode=2; } \
    >/dev/null 2>"$setup"; then
    fail face.setup "$(tr '\n' ' ' <"$setup")"
    v4l2-ctl -d "$cap" --set-input 0 >/dev/null 2>&1
    return
  fi
  local feeder="" segments=() n=0 yaw file
  play() { # FILE: loop one frame into vivid's output until stopped
    [ -n "$feeder" ] && kill "$feeder" 2>/dev/null && wait "$feeder" 2>/dev/null
    v4l2-ctl -d "$out" --stream-out-mmap --stream-from="$1" --stream-loop >/dev/null 2>&1 &
    feeder=$!
  }
  play "$(awk 'NR == 1 {print $2}' "$poses")"
  local track_log=/tmp/face-track.jsonl
  tf_input_size=720x480 tf_extra_toml=$'[avatar]\ncalibrate_s = 0.0' \
    tf_run_args="--track-log $track_log" start_toonface face "v4l2:$cap" 640x480 yuyv "$excl" || {
    fail face "toonface did not start"
    kill "$feeder" 2>/dev/null
    return
  }
  wait_writer "$excl"
  # ref-N-yaw-Y.rgb: pose N's avatar drawn at yaw Y (run-qemu.sh).
  local yaw_refs=() pose
  for file in "$TF_REFS"/ref-[0-9]-yaw-*.rgb; do
    pose=${file##*/ref-}
    pose=${pose%%-*}
    yaw=${file##*-yaw-}
    yaw_refs+=(--yaw-ref "$pose:${yaw%.rgb}=$file")
  done
  # Between poses a grey frame, until the tracker has lost the face: each
  # pose is then acquired by the detector, as the host's replay that drew
  # the refs acquired it. Tracked on from the previous pose, frame 47's fit
  # is bistable (yaw +10 pitch +9, or yaw 0 pitch -2 with the same roll),
  # and the second matches none of the refs.
  head -c $((720 * 480 * 2)) /dev/zero | tr '\0' '\200' >/tmp/face-grey.yuyv
  while read -r yaw file; do
    n=$((n + 1))
    if [ $n -gt 1 ]; then
      play /tmp/face-grey.yuyv
      local lost_from lost_deadline=$((SECONDS + $(lim 30)))
      lost_from=$(wc -l <"$track_log")
      until tail -n +$((lost_from + 1)) "$track_log" | grep -q '"tracked":false' ||
        [ $SECONDS -ge $lost_deadline ]; do
        sleep 0.5
      done
      play "$file"
    fi
    # Held for TF_FACE_SETTLE_S and until the tracker has fitted this face on
    # TF_FACE_SETTLE_FRAMES frames: its smoothing goes by frames, and a guest
    # on a busy host tracks fewer of them a second.
    local since settled=0 held=$SECONDS
    local until=$((SECONDS + ${TF_FACE_SETTLE_S:-8})) deadline=$((SECONDS + $(lim 30)))
    since=$(wc -l <"$track_log")
    while [ $SECONDS -lt $deadline ]; do
      settled=$(tail -n +$((since + 1)) "$track_log" | grep -c '"tracked":true')
      [ $SECONDS -ge $until ] && [ "$settled" -ge "${TF_FACE_SETTLE_FRAMES:-16}" ] && break
      sleep 0.5
    done
    echo "TFTEST INFO face: pose $n held $((SECONDS - held)) s, tracked on $settled frames"
    # 90 frames are read and the last 15 judged: under emulation a render can
    # take two seconds, so the first frames a reader gets may still be the
    # previous pose's render repeated (the output repeats the last render).
    # The reader is v4l2-ctl, its raw YUYV converted by frame_check: ffmpeg's
    # start took 15-20 s a pose under TCG.
    local first_line
    first_line=$(($(wc -l <"$track_log") + 1))
    rm -f "/tmp/face-$n.yuyv" "/tmp/face-$n-all.yuyv"
    if timeout "$(lim 30)" v4l2-ctl -d "$excl" --stream-mmap --stream-count=90 \
      --stream-to="/tmp/face-$n-all.yuyv" >/dev/null 2>/tmp/face.err; then
      tail -c $((15 * 640 * 480 * 2)) "/tmp/face-$n-all.yuyv" >"/tmp/face-$n.yuyv"
    else
      echo "TFTEST INFO face: v4l2-ctl failed on pose $n: $(tail -n 2 /tmp/face.err | tr '\n' ' ')"
    fi
    segments+=(--segment "$yaw=/tmp/face-$n.yuyv")
    echo "TFTEST INFO face: pose $n (face yaw $yaw) read at $(uptime_s) s; the tracker meanwhile:" \
      "$(tail -n +"$first_line" "$track_log" | track_summary)"
  done <"$poses"
  kill "$feeder" 2>/dev/null
  wait "$feeder" 2>/dev/null
  stop_toonface
  grep -E 'frames: |output: written' "$tf_log" | sed 's/^/  /'
  local summary
  if summary=$("$frame_check" --size 640x480 --pixfmt yuyv422 "${yaw_refs[@]}" "${segments[@]}" \
    --min-frames 10 --min-span 8 2>&1); then
    pass face.yaw_follows "$summary"
  else
    fail face.yaw_follows "$(echo "$summary" | tr '\n' ' ')"
  fi
  echo "TFTEST INFO face: tracked $(grep -o 'tracked [0-9.]*%' "$tf_log" | tail -n1)"
  v4l2-ctl -d "$cap" --set-ctrl loop_video=0 >/dev/null 2>&1
  v4l2-ctl -d "$cap" --set-input 0 >/dev/null 2>&1
}

# Frame rates inside the guest, the benchmark of the rig (not in "all"):
# the renderer alone (bench_render, if built), then toonface run (vivid ->
# loopback) for TF_SPEED_S seconds under each of TF_SPEED_VARIANTS
# (";"-separated, each a list of NAME=VALUE, "" = as is) at each of
# TF_SPEED_SIZES (default 640x480), the camera at TF_SPEED_INPUT_FPS
# (default 5, as in the other groups). TF_SPEED_BENCH=0 skips bench_render.
# For each run: the rendered rate, the output thread's (written per second,
# slowest whole second, repeats, missed ticks), a v4l2-ctl reader's rate over
# 150 frames and the guest's stalls. These are the figures the functional
# groups used to judge (>= 27 fps written, >= 25 fps read), which a busy
# host failed (26.7 fps): run it on an idle machine,
#   tests/v4l2/run-qemu.sh BUILD_DIR speed
test_speed() {
  local bench="$TF_BUILD/bench/bench_render"
  if [ -x "$bench" ] && [ "${TF_SPEED_BENCH:-1}" != 0 ]; then
    local t0=$SECONDS
    # shellcheck disable=SC2086
    timeout 300 env ${TF_GUEST_ENV:-} "$bench" --benchmark_filter='kid/640' 2>&1 |
      grep -E 'pinned|BM_Render' | sed 's/^/  /'
    echo "TFTEST INFO speed.bench_render took $((SECONDS - t0)) s"
  fi
  local variants variant line rendered wall
  IFS=';' read -r -a variants <<<"${TF_SPEED_VARIANTS:-}"
  [ ${#variants[@]} -eq 0 ] && variants=("")
  local size
  for size in ${TF_SPEED_SIZES:-640x480}; do
    for variant in "${variants[@]}"; do
      local t0=$SECONDS
      tf_extra_env=$variant tf_input_fps=${TF_SPEED_INPUT_FPS:-5} \
        start_toonface speed "v4l2:$cap" "$size" yuyv "$excl" || {
        fail "speed.${size}[$variant]" "toonface did not start"
        continue
      }
      local startup=$((SECONDS - t0)) t1=$SECONDS reader=""
      # A reader's rate, on the exclusive loopback device (150 frames).
      wait_writer "$excl" >/dev/null && reader=$(reader_rate "$excl" 150 "$(lim 30)")
      sleep $((${TF_SPEED_S:-20} - (SECONDS - t1) > 0 ? ${TF_SPEED_S:-20} - (SECONDS - t1) : 0))
      stop_toonface
      grep -o 'renderer: .*' "$tf_log" | sed 's/^/  /'
      # The output thread's figures (the functional groups judge only that
      # every tick is accounted for) and the guest's own stalls.
      echo "TFTEST INFO speed.${size}[$variant] $(grep -o 'output: written .*' "$tf_log" | tail -n1);" \
        "reader: ${reader:-none}; guest $(cat /tmp/speed.stalls 2>/dev/null)"
      line=$(grep 'frames: ' "$tf_log" | tail -n1)
      rendered=$(echo "$line" | grep -o 'rendered [0-9]*' | awk '{print $2}')
      wall=$(echo "$line" | grep -o '; [0-9.]* s' | awk '{print $2}')
      if [ -n "$rendered" ] && [ -n "$wall" ]; then
        pass "speed.${size}[$variant]" "startup ${startup} s, $(awk -v r="$rendered" -v w="$wall" \
          'BEGIN {printf "%.2f fps (%d frames in %.1f s)", r / w, r, w}'); ${line#*frames: }"
      else
        fail "speed.${size}[$variant]" "no frame report: $(tail -n 3 "$tf_log" | tr '\n' ' ')"
      fi
    done
  done
}

# 7. The service: toonface installed (run-qemu.sh staged `cmake --install
# build --prefix /usr/local` in service-root/) and started as the README
# says, `systemctl start toonface`, with systemd as PID 1 (init.sh boots it
# after the other groups) and its unit's whole sandbox on: the dynamic user
# in group video, no capabilities, the system call filter, the device ACL
# (V4L2 nodes only), the OS read-only. It reads vivid and writes the virtual
# camera, RTP (SDP in /run/toonface) and a recording (/var/lib/toonface):
# each output must carry the avatar, the model cache must be written in
# /var/cache/toonface, a reload must be taken live, and the stop must be
# clean with every output tick accounted for. A probe unit, the same unit
# with ExecStart= replaced, shows what the sandbox refuses.
service_journal() { journalctl -u toonface --no-pager -o cat 2>/dev/null; }
test_service() {
  local stage="$TF_REFS/service-root" unit=/usr/local/lib/systemd/system/toonface.service
  local config=/etc/toonface/toonface.toml sdp=/run/toonface/stream.sdp
  local recording=/var/lib/private/toonface/avatar.mkv
  if [ "$(cat /proc/1/comm)" != systemd ]; then
    fail service.boot "PID 1 is $(cat /proc/1/comm), not systemd"
    return
  fi
  pass service.boot "$(systemctl --version | head -n1) is PID 1; the test unit started at $(uptime_s) s"
  echo "TFTEST INFO service: the boot: $(journalctl -b --no-pager -o short-monotonic |
    sed -n 's/^\[ *\([0-9.]*\)\] [^:]*: \(systemd 2[0-9]* running\|Reached target \|Started \)\(.\{0,24\}\).*/\1 \2\3;/p' |
    head -n 14 | tr '\n' ' ')"
  # Install: what `sudo cmake --install build` put in /usr/local and /etc.
  if ! cp -R --preserve=mode,timestamps "$stage/." / 2>/tmp/service-install.err || [ ! -f "$unit" ]; then
    fail service.install "copying $stage onto / failed: $(tr '\n' ' ' </tmp/service-install.err)"
    return
  fi
  # What udev's rules (50-udev-default.rules) do on a real machine: there is
  # no udev here, and devtmpfs makes the nodes root's, 0600.
  chgrp video /dev/video* && chmod 0660 /dev/video*
  v4l2-ctl -d "$cap" --set-input 0 >/dev/null
  render_reference 320x240
  cat >"$config" <<EOF
[input]
source = "v4l2:$cap"
width = 640
height = 480
fps = 2
timeout_ms = $(lim 2000)
[output]
width = 320
height = 240
fps = 10
targets = ["v4l2:$excl", "rtp://127.0.0.1:5004", "/var/lib/toonface/avatar.mkv"]
sdp = "$sdp"
v4l2_format = "yuyv"
[tracker]
# Only faces of 400 px and more: the search for one on vivid's colour bars
# (nobody there) then costs little, and the emulated CPUs go to the outputs.
min_face_px = 400
[log]
level = "info"
EOF
  chmod 0644 "$config"
  # The probe unit (service.refuses, below).
  cat >/etc/tf-probe.sh <<'EOF'
bad=0
say() { echo "$*"; }
if (exec 3<>/dev/video10) 2>/dev/null; then say "ok: /dev/video10 opens"; else say "bad: /dev/video10 does not open"; bad=1; fi
err=$( (exec 3<>/dev/tf-probe-tty) 2>&1) && err="it opens"
case "$err" in
  *"not permitted"*) say "ok: a tty node is refused (${err##*: })" ;;
  *) say "bad: a tty node: $err (wanted EPERM from the device ACL)"; bad=1 ;;
esac
if touch /etc/toonface/probe 2>/dev/null; then say "bad: /etc is writable"; bad=1; else say "ok: /etc is read-only"; fi
if [ -e /proc/1 ]; then say "bad: PID 1 is visible"; bad=1; else say "ok: PID 1 is invisible"; fi
if touch "$CACHE_DIRECTORY/probe" && rm "$CACHE_DIRECTORY/probe"; then say "ok: the cache is writable"; else say "bad: the cache is not writable"; bad=1; fi
exit $bad
EOF
  chmod 0644 /etc/tf-probe.sh
  # (its own directories: systemd would give toonface's to the probe's user)
  sed -e 's|^Type=notify|Type=oneshot|' -e 's|^ExecStart=.*|ExecStart=/bin/sh /etc/tf-probe.sh|' \
    -e '/^ExecReload=/d' -e '/^Restart/d' -e 's|^\([A-Za-z]*Directory\)=toonface$|\1=tf-probe|' \
    "$unit" >/etc/systemd/system/tf-probe.service
  # The rig's own settings: under emulation a start (dlib's models read,
  # llvmpipe's shaders compiled) and a stop take far longer than the 90 s
  # and 10 s the unit allows them on a real machine.
  mkdir -p /etc/systemd/system/toonface.service.d
  # A low CPU weight: the emulated guest cannot run all of toonface at full
  # speed, and the readers here must get the CPU they need to check it. And
  # a system call the filter refuses kills the daemon here (SIGSYS, logged
  # by the kernel) instead of failing with EPERM as the unit says: a call
  # this run makes that the filter lacks fails the group, not just degrades
  # something quietly.
  printf '[Service]\nTimeoutStartSec=%s\nTimeoutStopSec=%s\nCPUWeight=20\nSystemCallErrorNumber=\n' \
    "$(lim 120)" "$(lim 20)" >/etc/systemd/system/toonface.service.d/guest.conf
  systemctl daemon-reload
  local t0=$SECONDS
  frame_read_at=""
  tf_stop_at=""
  if ! timeout "$(lim 130)" systemctl start toonface 2>/tmp/service-start.err; then
    fail service.start "systemctl start toonface failed: $(tr '\n' ' ' </tmp/service-start.err)" \
      "$(systemctl show toonface -p Result -p ExecMainStatus | tr '\n' ' ')" \
      "log: $(service_journal | tail -n 5 | tr '\n' ' ')"
    journalctl -u toonface --no-pager -o short-monotonic | head -n 40
    dmesg | grep -E 'audit|segfault' | tail -n 5
    return
  fi
  pass service.start "ready (READY=1) in $((SECONDS - t0)) s: $(service_journal | grep -m1 -o 'input: .*' | cut -c1-100)"
  # Where the start went (the guest's uptime of each line).
  echo "TFTEST INFO service: start log: $(journalctl -u toonface --no-pager -o short-monotonic |
    sed -n 's/^\[ *\([0-9.]*\)\] [^:]*: \(.\{0,40\}\).*/\1 \2;/p' | head -n 12 | tr '\n' ' ')"
  local pid
  pid=$(systemctl show -p MainPID --value toonface)
  # The sandbox, as the kernel sees the daemon's process.
  local status uid problems=""
  status=$(cat "/proc/$pid/status" 2>/dev/null)
  uid=$(echo "$status" | awk '$1 == "Uid:" {print $2}')
  [ -n "$uid" ] && [ "$uid" -ge 61184 ] && [ "$uid" -le 65519 ] || problems+="uid ${uid:-?} is not a dynamic user's; "
  echo "$status" | grep -q -E '^Groups:.*\b44\b' || problems+="not in group video (44); "
  echo "$status" | grep -q -E '^NoNewPrivs:[[:space:]]+1$' || problems+="NoNewPrivs is not 1; "
  echo "$status" | grep -q -E '^Seccomp:[[:space:]]+2$' || problems+="no seccomp filter; "
  echo "$status" | grep -q -E '^CapBnd:[[:space:]]+0+$' || problems+="capability bounding set not empty; "
  [ "$(readlink "/proc/$pid/ns/mnt")" != "$(readlink /proc/1/ns/mnt)" ] || problems+="no mount namespace of its own; "
  if [ -z "$problems" ]; then
    pass service.sandbox "pid $pid: uid $uid, $(echo "$status" | grep -E '^(Groups|NoNewPrivs|Seccomp|CapBnd):' | tr -s ' \t' ' ' | tr '\n' ';')"
  else
    fail service.sandbox "$problems"
  fi

  echo "TFTEST INFO service: toonface's threads (CPU %): $(ps -L -o pcpu=,comm= -p "$pid" | sort -rn | head -n 8 | tr -s ' \n' ' ')"
  # The virtual camera and the RTP stream carry the avatar (no face: vivid's bars).
  rm -f /tmp/s-vcam.rgb /tmp/s-rtp.rgb
  if wait_writer "$excl" && timeout "$(lim 30)" ffmpeg -nostdin -loglevel error -y -f v4l2 -i "$excl" \
    -frames:v 30 -f rawvideo -pix_fmt rgb24 /tmp/s-vcam.rgb 2>/tmp/s-vcam.err; then
    report_check_n service.vcam /tmp/s-vcam.rgb 320x240 30
  else
    fail service.vcam "no frames from $excl: $(tail -n 2 /tmp/s-vcam.err 2>/dev/null | tr '\n' ' ')"
  fi
  if [ -f "$sdp" ] && timeout "$(lim 30)" ffmpeg -nostdin -loglevel error -y -protocol_whitelist file,udp,rtp \
    -i "$sdp" -frames:v 5 -f rawvideo -pix_fmt rgb24 /tmp/s-rtp.rgb 2>/tmp/s-rtp.err; then
    report_check_n service.rtp /tmp/s-rtp.rgb 320x240 5
  else
    fail service.rtp "no frames from $sdp ($(ls -l "$sdp" 2>&1)): $(tail -n 2 /tmp/s-rtp.err 2>/dev/null | tr '\n' ' ')" \
      "lo: $(cat /sys/class/net/lo/operstate 2>&1) $(cat /sys/class/net/lo/flags 2>&1);" \
      "toonface's errors: $(journalctl -u toonface --no-pager -o cat -p warning | tail -n 3 | tr '\n' ' ')"
  fi
  # The model caches (run-qemu.sh put them where a previous start would
  # have): given to the dynamic user by systemd and read, not made again
  # (that is slow enough to log; service.log). llvmpipe's shader cache is
  # written there (MESA_SHADER_CACHE_DIR).
  local cache=/var/cache/private/toonface cached remade shaders
  cached=$(find "$cache" -maxdepth 1 -type f -user "$uid" -name '*.dat*' 2>/dev/null | wc -l)
  remade=$(find "$cache" -maxdepth 1 -type f -name '*.dat*' -newer "$config" 2>/dev/null | wc -l)
  shaders=$(find "$cache/mesa_shader_cache" -type f -user "$uid" 2>/dev/null | wc -l)
  if [ "$cached" -ge 2 ] && [ "$remade" = 0 ] && [ "$shaders" -ge 1 ]; then
    pass service.cache "$cached model caches owned by uid $uid and read, $shaders shader cache files written"
  else
    fail service.cache "$cached model caches owned by uid $uid (wanted 2), $remade made again (wanted 0)," \
      "$shaders shader cache files (wanted >= 1): $(ls -la "$cache" 2>&1 | tr '\n' ' ')"
  fi

  # What the sandbox refuses, seen from inside it: the same unit, its
  # ExecStart= a probe. A node of tty1 anyone may open by its mode is
  # refused by the device ACL (EPERM; the V4L2 node is allowed), /etc is
  # read-only, PID 1 is invisible.
  mknod -m 0666 /dev/tf-probe-tty c 4 1
  local probed
  if timeout "$(lim 40)" systemctl start tf-probe; then probed=pass; else probed=fail; fi
  "$probed" service.refuses "$(journalctl -u tf-probe --no-pager -o cat | grep -E '^(ok|bad):' | tr '\n' ';')"
  rm -f /dev/tf-probe-tty

  # A reload (SIGHUP) of the same file is applied live.
  systemctl reload toonface
  sleep 2
  if [ "$(systemctl show -p MainPID --value toonface)" = "$pid" ] && service_journal | grep -q 'reloaded .*: applied live'; then
    pass service.reload "$(service_journal | grep -o 'reloaded .*' | tail -n1)"
  else
    fail service.reload "pid $(systemctl show -p MainPID --value toonface) (was $pid): $(service_journal | tail -n 3 | tr '\n' ' ')"
  fi

  # A clean stop: exit 0, every tick accounted for, the recording playable
  # and private (UMask=0077).
  tf_stop_at=$(uptime_s)
  local t_stop=$SECONDS
  timeout "$(lim 20)" systemctl stop toonface
  local result
  result=$(systemctl show toonface -p Result -p ExecMainCode -p ExecMainStatus | tr '\n' ' ')
  if [[ "$result" == *"Result=success"* && "$result" == *"ExecMainStatus=0"* ]]; then
    pass service.stop "in $((SECONDS - t_stop)) s: $result"
  else
    fail service.stop "$result: $(service_journal | tail -n 3 | tr '\n' ' ')"
  fi
  service_journal >/tmp/service.log
  grep -E 'frames: |output: written' /tmp/service.log | sed 's/^/  /'
  check_ticks service.ticks /tmp/service.log 10
  local frames mode
  frames=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames \
    -of csv=p=0 "$recording" 2>/dev/null)
  mode=$(stat -c '%a %u' "$recording" 2>/dev/null)
  if [ "${frames:-0}" -ge 10 ] && [ "$mode" = "600 $uid" ]; then
    pass service.recording "$recording: $frames frames, mode and owner $mode"
  else
    fail service.recording "$recording: ${frames:-no} frames, mode and owner ${mode:-none} (wanted >= 10, 600 $uid)"
  fi
  # The journal keeps each line's priority: none at warning or above.
  local bad
  bad=$(journalctl -u toonface "_PID=$pid" --no-pager -o cat -p warning 2>/dev/null)
  [ -z "$bad" ] && pass service.log "no warnings or errors in the journal" ||
    fail service.log "$(echo "$bad" | head -n 3 | tr '\n' ' ')"
  # A refused call would have killed it with SIGSYS (the drop-in above).
  local killed
  killed=$(journalctl -u toonface --no-pager -o cat | grep -c 'status=31/SYS')
  [ "$killed" = 0 ] && pass service.syscalls "the filter refused none of the daemon's system calls" ||
    fail service.syscalls "killed by the system call filter (SIGSYS) $killed times" \
      "$(dmesg | grep -o 'type=1326.*syscall=[0-9]*' | tail -n 2 | tr '\n' ' ')"
}

# The service group's unit stops (ExecStopPost=): its verdict, then off.
service_done() {
  [ "${SERVICE_RESULT:-success}" = success ] ||
    fail service.unit "the service group's unit ended with $SERVICE_RESULT (timeout: TF_SERVICE_TIMEOUT_S)"
  echo "TFTEST INFO guest finished at $(uptime_s) s"
  echo "TFTEST DONE"
  sync
  systemctl poweroff --force --force
}

case "${1:-}" in
  service)
    echo "TFTEST INFO service group under systemd at $(uptime_s) s"
    # init.sh's heartbeat, under systemd (for run-qemu.sh's watchdog).
    (while :; do
      sleep 20
      echo "TFTEST ALIVE $(uptime_s)"
    done) &
    test_service
    exit 0
    ;;
  service-done)
    service_done
    exit 0
    ;;
esac

echo "TFTEST INFO guest $(uname -r), tests: $TF_TESTS"
test_rig || exit 1
want capture && test_capture
want mjpeg && test_mjpeg
want mjpegrun && test_mjpegrun
want vcam && test_vcam
want consumers && test_consumers
want loss && test_loss
want compliance && test_compliance
want face && test_face
[[ " $TF_TESTS " == *" speed "* ]] && test_speed
echo "TFTEST INFO guest finished at $(uptime_s) s"
