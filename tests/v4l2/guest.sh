#!/bin/bash
# The V4L2 tests, inside the qemu guest (chrooted into the host's read-only
# root; /tmp is the guest's own tmpfs). Started by init.sh with TF_BUILD,
# TF_SOURCE, TF_MODULES (the prepared kernel tree), TF_TESTS, TF_DATA.
# Prints "TFTEST PASS|FAIL|SKIP <name> <detail>" lines for run-qemu.sh.
#
# Devices: vivid capture /dev/video0 (input 0 webcam, 2 S-Video), vivid
# output /dev/video1 (output 0 S-Video); v4l2loopback /dev/video10
# (exclusive_caps=1) and /dev/video11 (exclusive_caps=0).
set -u
export TMPDIR=/tmp
cd /tmp || exit 1

toonface="$TF_BUILD/daemon/toonface"
guest_tests="$TF_BUILD/tests/v4l2/v4l2_guest_tests"
frame_check="$TF_BUILD/tests/v4l2/v4l2_frame_check"
cap=/dev/video0
out=/dev/video1
excl=/dev/video10
shared=/dev/video11

pass() { echo "TFTEST PASS $1 ${*:2}"; }
fail() { echo "TFTEST FAIL $1 ${*:2}"; }
skip() { echo "TFTEST SKIP $1 ${*:2}"; }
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
  mp v4l2loopback devices=2 video_nr=10,11 exclusive_caps=1,0 \
    card_label=toonface-exclusive,toonface-shared max_buffers=4 &&
    wait_node "$excl" && wait_node "$shared"
}
# v4l2loopback offers a capture device (exclusive_caps=1: says it is one at
# all; both: has a format to negotiate) only once a writer has written its
# first frame; toonface logs "running" before its first render, so a reader
# started at once got ENODEV "Not a video capture device" from ffmpeg. Its
# sysfs "format" attribute is empty until then (read without opening the
# device, which would not change the state either).
wait_writer() { # DEV [TIMEOUT_S]
  local attr="/sys/class/video4linux/${1#/dev/}/format" format=""
  local deadline=$((SECONDS + ${2:-60}))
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
  local name=$1 input=$2 size=$3 format=$4
  shift 4
  local targets=""
  for t in "$@"; do targets+="\"v4l2:$t\", "; done
  cat >"/tmp/$name.toml" <<EOF
[input]
source = "$input"
width = 640
height = 480
fps = ${tf_input_fps:-5}
timeout_ms = 1000
reopen_interval_ms = 500
[output]
width = ${size%x*}
height = ${size#*x}
fps = 30
targets = [${targets%, }]
v4l2_format = "$format"
[log]
level = "info"
EOF
  tf_log="/tmp/$name.log"
  # shellcheck disable=SC2086 # TF_GUEST_ENV / tf_extra_env: NAME=VALUE words
  env ${TF_GUEST_ENV:-} ${tf_extra_env:-} "$toonface" run --config "/tmp/$name.toml" >"$tf_log" 2>&1 &
  tf_pid=$!
  echo "TFTEST INFO $name: toonface started at $(uptime_s) s"
  # Loading dlib's model and compiling llvmpipe's shaders is slow under
  # emulation; a deadline in seconds, not in polls (each poll is slow too).
  local deadline=$((SECONDS + ${TF_START_TIMEOUT_S:-90}))
  while [ $SECONDS -lt $deadline ]; do
    if grep -q -E '(\]|info:) running$' "$tf_log" 2>/dev/null; then
      echo "TFTEST INFO $name: toonface running at $(uptime_s) s"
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
  kill -TERM "$tf_pid" 2>/dev/null
  local deadline=$((SECONDS + 15))
  while [ $SECONDS -lt $deadline ] && kill -0 "$tf_pid" 2>/dev/null; do sleep 0.3; done
  kill -KILL "$tf_pid" 2>/dev/null
  wait "$tf_pid" 2>/dev/null
  tf_pid=""
}

# RAW (native pix fmt) -> RGB24 frames file, for v4l2_frame_check.
to_rgb() { # IN PIXFMT SIZE OUT
  ffmpeg -nostdin -loglevel error -y -f rawvideo -pix_fmt "$2" -s "$3" -i "$1" \
    -f rawvideo -pix_fmt rgb24 "$4"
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
  TF_VIVID_CAPTURE=$cap timeout 120 "$guest_tests" --gtest_color=no >/tmp/capture.out 2>&1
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

# The avatar toonface shows with no face (vivid's colour bars have none).
# run-qemu.sh rendered them on the host (the same binary, at native speed).
render_reference() { # SIZE -> /tmp/ref-SIZE.png
  [ -f "/tmp/ref-$1.png" ] || cp "$TF_REFS/ref-$1.png" "/tmp/ref-$1.png"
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
  local limit=60
  [ "$size" = 1280x720 ] && limit=150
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
    if timeout "$limit" ffmpeg -nostdin -loglevel error -y -f v4l2 -i "$dev" -frames:v 60 \
      -f rawvideo -pix_fmt rgb24 /tmp/ff.rgb 2>/tmp/ff.err; then
      report_check "$name.$label.ffmpeg" /tmp/ff.rgb "$size"
    else
      fail "$name.$label.ffmpeg" "ffmpeg failed: $(tail -n 2 /tmp/ff.err | tr '\n' ' ')"
    fi
    if timeout "$limit" v4l2-ctl -d "$dev" --stream-mmap --stream-count=60 --stream-to=/tmp/ctl.raw \
      >/dev/null 2>/tmp/ctl.err && to_rgb /tmp/ctl.raw "$pixfmt" "$size" /tmp/ctl.rgb; then
      report_check "$name.$label.v4l2-ctl" /tmp/ctl.rgb "$size"
    else
      fail "$name.$label.v4l2-ctl" "v4l2-ctl failed: $(tail -n 2 /tmp/ctl.err | tr '\n' ' ')"
    fi
  done
  stop_toonface
  grep -E 'frames: ' "$tf_log" | sed 's/^/  /'
}
report_check() { report_check_n "$1" "$2" "$3" 60; }
report_check_n() { # NAME FRAMES SIZE MIN_FRAMES
  local summary
  if summary=$("$frame_check" --frames "$2" --size "$3" --reference "/tmp/ref-$3.png" \
    --min-frames "$4" --max-mean-diff 6 2>&1); then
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

# The render loop's report at stop: "rendered R, late ticks L, ...; W s".
# Kept its 30 fps schedule when few ticks started late.
check_rate() { # NAME LOG
  local line rendered late
  line=$(grep -o 'rendered [0-9]*, late ticks [0-9]*' "$2" | tail -n1)
  rendered=$(echo "$line" | awk '{print $2}' | tr -d ,)
  late=$(echo "$line" | awk '{print $5}')
  if [ -z "$rendered" ]; then
    fail "$1" "no frame report in the log"
  elif [ $((late * 10)) -le $((rendered + late)) ]; then
    pass "$1" "rendered $rendered, late ticks $late"
  else
    fail "$1" "rendered $rendered, late ticks $late (more than 10% of the ticks late)"
  fi
}
# Lines a healthy run should not have (the expected ones are filtered out).
check_quiet() { # NAME LOG [ALLOWED_REGEX]
  local bad
  bad=$(grep -E ' (warn|error|critical): ' "$2" | grep -v -E "${3:-^$}")
  if [ -z "$bad" ]; then pass "$1" "no warnings or errors logged"; else fail "$1" "$(echo "$bad" | head -n 3 | tr '\n' ' ')"; fi
}

# 4. Readers come and go while toonface writes: one starts late, stops, a
# second starts later; both get the avatar, toonface keeps its rate.
test_consumers() {
  render_reference 640x480
  start_toonface consumers "v4l2:$cap" 640x480 yuyv "$excl" || {
    fail consumers "toonface did not start"
    return
  }
  wait_writer "$excl"
  sleep 2
  local i
  for i in 1 2; do
    rm -f /tmp/c.rgb
    if timeout 30 ffmpeg -nostdin -loglevel error -y -f v4l2 -i "$excl" -frames:v 30 \
      -f rawvideo -pix_fmt rgb24 /tmp/c.rgb 2>/tmp/c.err; then
      report_check_n "consumers.reader$i" /tmp/c.rgb 640x480 30
    else
      fail "consumers.reader$i" "ffmpeg failed: $(tail -n 2 /tmp/c.err | tr '\n' ' ')"
    fi
    sleep 2
  done
  stop_toonface
  check_rate consumers.rate "$tf_log"
  check_quiet consumers.log "$tf_log"
}

# 5. The camera goes away under toonface (vivid's Disconnect control, then
# the module is removed) and comes back (module loaded again): toonface logs
# the loss once, keeps writing the idle avatar, and captures again.
test_loss() {
  render_reference 640x480
  start_toonface loss "v4l2:$cap" 640x480 yuyv "$excl" || {
    fail loss "toonface did not start"
    return
  }
  wait_writer "$excl"
  sleep 1
  v4l2-ctl -d "$cap" --set-ctrl disconnect=1 2>/tmp/loss.err || fail loss.disconnect "$(cat /tmp/loss.err)"
  sleep 1
  local removed=no
  local deadline=$((SECONDS + 10))
  while [ $SECONDS -lt $deadline ]; do
    if modprobe -d "$TF_MODULES" -r vivid 2>/dev/null; then
      removed=yes
      break
    fi
    sleep 0.2
  done
  [ $removed = yes ] || fail loss.rmmod "vivid stays in use after Disconnect: toonface did not close it"
  rm -f /tmp/l.rgb
  if timeout 30 ffmpeg -nostdin -loglevel error -y -f v4l2 -i "$excl" -frames:v 30 \
    -f rawvideo -pix_fmt rgb24 /tmp/l.rgb 2>/tmp/l.err; then
    report_check_n loss.idle_avatar_while_lost /tmp/l.rgb 640x480 30
  else
    fail loss.idle_avatar_while_lost "ffmpeg failed: $(tail -n 2 /tmp/l.err | tr '\n' ' ')"
  fi
  sleep 1.5 # several reopen attempts against a missing device
  load_vivid && v4l2-ctl -d "$cap" --set-input 0 >/dev/null
  local back=no
  local deadline=$((SECONDS + 15))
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
    fail loss.resumed "no 'input back' within 10 s of vivid returning"
  grep -q 'input losses 1;' "$tf_log" && pass loss.report "$(grep -o 'captured [0-9]*' "$tf_log")" ||
    fail loss.report "$(grep 'frames:' "$tf_log")"
  check_rate loss.rate "$tf_log"
  check_quiet loss.log "$tf_log" 'input lost'
}

# 6. What browsers see: v4l2-ctl --all and v4l2-compliance on the virtual
# camera while toonface writes to it.
test_compliance() {
  local format size fourcc
  for format in yuyv i420; do
    size=640x480
    fourcc=YUYV
    [ $format = i420 ] && fourcc=YU12
    start_toonface "compliance-$format" "v4l2:$cap" $size $format "$excl" || {
      fail "compliance.$format" "toonface did not start"
      continue
    }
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
    timeout 60 v4l2-compliance -d "$excl" >/tmp/comp.txt 2>&1
    local summary
    summary=$(grep -E '^Total' /tmp/comp.txt | tail -n1)
    echo "TFTEST INFO compliance.$format.v4l2-compliance ${summary:-no summary}"
    grep -E 'fail:' /tmp/comp.txt | sed 's/^/  /' | head -n 20
    [ -n "$summary" ] && pass "compliance.$format.v4l2-compliance-ran" "$summary" ||
      fail "compliance.$format.v4l2-compliance-ran" "$(tail -n 3 /tmp/comp.txt | tr '\n' ' ')"
    stop_toonface
  done
}

# Frame rate inside the guest (not in "all"; for tuning the rig): the
# renderer alone (bench_render, if built), then toonface run (vivid ->
# loopback) for TF_SPEED_S seconds under each of TF_SPEED_VARIANTS
# (";"-separated, each a list of NAME=VALUE, "" = as is) at each of
# TF_SPEED_SIZES (default 640x480), the camera at TF_SPEED_INPUT_FPS
# (default 5, as in the other groups). TF_SPEED_BENCH=0 skips bench_render.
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
      local startup=$((SECONDS - t0))
      sleep "${TF_SPEED_S:-20}"
      stop_toonface
      grep -o 'renderer: .*' "$tf_log" | sed 's/^/  /'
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

echo "TFTEST INFO guest $(uname -r), tests: $TF_TESTS"
test_rig || exit 1
want capture && test_capture
want vcam && test_vcam
want consumers && test_consumers
want loss && test_loss
want compliance && test_compliance
[[ " $TF_TESTS " == *" speed "* ]] && test_speed
echo "TFTEST INFO guest finished at $(uptime_s) s"
