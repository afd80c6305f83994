#!/usr/bin/env bash
# Soak benchmark: `toonface run` for N minutes on a looped clip at the real
# rate, with reloads (SIGHUP: one applied live, the next restarting the
# pipeline, in turn) and consumer churn (an ffmpeg RTP receiver started and
# stopped; a v4l2loopback reader too when such a device exists). Prints the
# resident memory every minute (anonymous and file-backed) and its growth
# per minute after the warm-up, the same measured right after each restart,
# and the pipeline's late ticks, drops and errors summed over every pipeline
# run. Figures are printed, not judged (the goal on an idle machine: growth
# under 50 kB/min after the warm-up, 0 late ticks at 640x480).
#
#   bench/soak.sh [--minutes N] [--warmup S] [--clip FILE] [--size WxH] [--file-output [mkv|mp4]]
#                 [--reload-every S] [--churn-every S] [--build DIR] [--log FILE]
#
# --file-output adds a file target, .mkv unless mp4 is given (the recording's
# own memory shows then). --log keeps the daemon's log (stderr) in FILE.
set -euo pipefail
cd "$(dirname "$0")/.."

minutes=5
warmup_s=60
clip=../shared/data/video/webcam/video14.wmv
size=640x480
file_output=0
reload_every_s=20
churn_every_s=15
build=build
keep_log=""
while [ $# -gt 0 ]; do
  case "$1" in
    --minutes) minutes=$2; shift 2 ;;
    --warmup) warmup_s=$2; shift 2 ;;
    --clip) clip=$2; shift 2 ;;
    --size) size=$2; shift 2 ;;
    --file-output)
      file_output=mkv
      shift
      if [ $# -gt 0 ] && { [ "$1" = mkv ] || [ "$1" = mp4 ]; }; then
        file_output=$1
        shift
      fi
      ;;
    --reload-every) reload_every_s=$2; shift 2 ;;
    --churn-every) churn_every_s=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --log) keep_log=$2; shift 2 ;;
    *) echo "soak.sh: unknown argument $1 (see the header of bench/soak.sh)" >&2; exit 2 ;;
  esac
done
exe="$build/daemon/toonface"
[ -x "$exe" ] || { echo "soak.sh: $exe not found: build first (README)" >&2; exit 1; }
[ -f "$clip" ] || { echo "soak.sh: $clip: no such clip (../shared/data missing?)" >&2; exit 1; }
width=${size%x*}
height=${size#*x}
duration_s=$((minutes * 60))
if [ "$warmup_s" -ge "$duration_s" ]; then
  echo "soak.sh: --warmup ${warmup_s} s leaves nothing of ${minutes} min to measure" >&2
  exit 2
fi

work=$(mktemp -d "${TMPDIR:-/tmp}/toonface-soak-XXXXXX")
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  [ -n "$keep_log" ] && cp "$work/daemon.log" "$keep_log"
  rm -rf "$work"
}
trap cleanup EXIT

# A v4l2loopback device to write to and read from, when there is one.
v4l2_device=""
for dev in /dev/video*; do
  [ -c "$dev" ] || continue
  if v4l2-ctl -D -d "$dev" 2>/dev/null | grep -qi "loopback"; then
    v4l2_device=$dev
    break
  fi
done

port=$((20000 + (RANDOM % 10000) * 2))  # even: RTCP goes beside it
targets="\"rtp://127.0.0.1:$port\""
[ -n "$v4l2_device" ] && targets+=", \"v4l2:$v4l2_device\""
[ "$file_output" != 0 ] && targets+=", \"$work/soak.$file_output\""

write_config() {  # $1: the background's green, $2: avatar.follow_s
  cat >"$work/soak.toml.tmp" <<EOF
[input]
source = "$(realpath "$clip")"
loop = true
realtime = true

[output]
width = $width
height = $height
fps = 30
targets = [$targets]
sdp = "$work/soak.sdp"

[avatar]
background = [48, $1, 96, 255]
follow_s = $2
EOF
  mv "$work/soak.toml.tmp" "$work/soak.toml"
}
green=160
follow=0.05
write_config "$green" "$follow"

echo "soak: $minutes min of $clip looped at ${size}, outputs [$targets]"
echo "soak: a reload every ${reload_every_s} s (live, then restart, in turn), an RTP receiver" \
  "every ${churn_every_s} s${v4l2_device:+ and a reader of $v4l2_device}; load average:" \
  "$(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores"
"$exe" run --config "$work/soak.toml" 2>"$work/daemon.log" &
daemon=$!
pids+=("$daemon")
for _ in $(seq 1 600); do
  grep -q "running" "$work/daemon.log" 2>/dev/null && break
  kill -0 "$daemon" 2>/dev/null || { cat "$work/daemon.log" >&2; exit 1; }
  sleep 0.1
done

rss_kb() { awk '/^VmRSS:/ {print $2}' "/proc/$daemon/status" 2>/dev/null || echo 0; }
# "anonymous_kB file_kB mappings": what kind of page grows, when the RSS does.
rss_split() {
  awk '/^Rss:/ {r = $2} /^Anonymous:/ {a = $2} END {printf "%d %d", a, r - a}' \
    "/proc/$daemon/smaps_rollup" 2>/dev/null || printf "0 0"
  printf " %d" "$(wc -l <"/proc/$daemon/maps" 2>/dev/null || echo 0)"
}
# One sample a second: "seconds rss_kb".
: >"$work/rss"
reloads=0
restarts=0
previous_rss=""
receivers=0
start=$(date +%s)
next_reload=$reload_every_s
next_churn=$churn_every_s
minute=0
# Wall-clock seconds, not iterations: on a busy machine an iteration can
# take longer than its second.
while sleep 1; do
  t=$(($(date +%s) - start))
  [ "$t" -le "$duration_s" ] || break
  kill -0 "$daemon" 2>/dev/null || { echo "soak: the daemon died" >&2; cat "$work/daemon.log" >&2; exit 1; }
  echo "$t $(rss_kb)" >>"$work/rss"
  if [ "$t" -ge "$next_reload" ]; then
    next_reload=$((t + reload_every_s))
    reloads=$((reloads + 1))
    if [ $((reloads % 2)) = 1 ]; then
      follow="0.0$((reloads % 9 + 1))"  # the mapper's: applied live
    else
      restarts=$((restarts + 1))
      green=$((green == 160 ? 150 : 160))  # the background: a new pipeline
    fi
    write_config "$green" "$follow"
    kill -HUP "$daemon"
  fi
  if [ "$t" -ge "$next_churn" ]; then
    next_churn=$((t + churn_every_s))
    receivers=$((receivers + 1))
    # A viewer for a few seconds, then gone.
    timeout 20 ffmpeg -nostdin -loglevel error -protocol_whitelist file,udp,rtp \
      -i "$work/soak.sdp" -t 5 -f null - >/dev/null 2>&1 &
    pids+=($!)
    if [ -n "$v4l2_device" ]; then
      timeout 20 ffmpeg -nostdin -loglevel error -f v4l2 -i "$v4l2_device" -t 5 -f null - \
        >/dev/null 2>&1 &
      pids+=($!)
    fi
  fi
  if [ $((t / 60)) -gt "$minute" ]; then
    minute=$((t / 60))
    rss=$(rss_kb)
    read -r anon file maps <<<"$(rss_split)"
    echo "soak: minute $minute: rss $rss kB${previous_rss:+, $((rss - previous_rss)) kB in the minute}" \
      "(anonymous $anon kB, file-backed $file kB, $maps mappings)"
    previous_rss=$rss
  fi
done

kill -TERM "$daemon"
wait "$daemon" || { echo "soak: the daemon exited with $?" >&2; tail -5 "$work/daemon.log" >&2; }

# Sums over the pipeline runs (each reload that restarts it ends one).
# The daemon's own account of the reloads.
live=$(grep -c "applied live" "$work/daemon.log" || true)
rebuilt=$(grep -c "restarting the pipeline" "$work/daemon.log" || true)
refused=$(grep -c "reload refused" "$work/daemon.log" || true)
echo "soak: $reloads reloads sent ($restarts meant to restart): $live applied live, $rebuilt restarts," \
  "$refused refused"
awk -v receivers="$receivers" '
  /frames: captured/ {
    runs++
    for (i = 1; i <= NF; i++) {
      if ($i == "captured") captured += $(i + 1)
      if ($i == "dropped") dropped_slot += $(i + 1)
      if ($i == "+") dropped_buffer += $(i + 1)
      if ($i == "rendered") rendered += $(i + 1)
      if ($i == "late" && $(i + 1) == "ticks") late += $(i + 2)
      if ($i == "repeated") repeated += $(i + 1)
      if ($i == "output" && $(i + 1) == "errors") errors += $(i + 2)
    }
  }
  /not passed on by a sink/ { for (i = 1; i <= NF; i++) if ($i == "output:") not_passed += $(i + 1) }
  END {
    printf "soak: %d pipeline runs, %d RTP receivers started\n", runs, receivers
    printf "soak: frames captured %d, dropped %d (slot) + %d (no buffer), rendered %d\n", captured, dropped_slot, dropped_buffer, rendered
    printf "soak: late ticks %d, repeated %d (camera output), output errors %d, not passed on by a sink %d\n", late, repeated, errors, not_passed
  }' "$work/daemon.log"

# Growth after the warm-up: the least-squares slope of the samples, and the
# first and last minute's means (a restart's allocations come and go).
awk -v warmup="$warmup_s" '
  $1 > warmup && $2 > 0 {
    n++; sx += $1; sy += $2; sxx += $1 * $1; sxy += $1 * $2
    if ($1 <= warmup + 60) { f += $2; fn++ }
    last[$1] = $2; tmax = $1
  }
  END {
    if (n < 2) { print "soak: too few samples after the warm-up"; exit }
    slope = (n * sxy - sx * sy) / (n * sxx - sx * sx)
    for (t = tmax - 59; t <= tmax; t++) if (t in last) { l += last[t]; ln++ }
    printf "soak: rss after %d s of warm-up: %.0f kB (first minute) -> %.0f kB (last minute), growth %.1f kB/min (fit over %d s)\n", warmup, f / fn, l / ln, slope * 60, n
  }' "$work/rss"
# The heap after each restart (the daemon's own account, glibc's mallinfo2).
grep -o "memory after the restart: .*" "$work/daemon.log" | sed 's/^/soak: /' || true
# The same point of every run (right after its restart, malloc_trim done):
# growth there is growth, not a run's passing allocations caught mid-way.
awk -v warmup="$warmup_s" '
  /memory after the restart/ && match($0, /resident [0-9]+ kB anonymous, [0-9]+ kB file-backed/) {
    split($2, hms, ":"); t = hms[1] * 3600 + hms[2] * 60 + hms[3]
    if (t0 == "") t0 = t
    t -= t0
    if (t < 0) t += 86400
    split(substr($0, RSTART, RLENGTH), w, " ")
    if (t < warmup) next
    n++; sx += t; sxx += t * t
    a = w[2]; f = w[5]
    sa += a; sxa += t * a; sf += f; sxf += t * f
    if (n == 1) { a1 = a; f1 = f }
    an = a; fn = f
  }
  END {
    if (n < 3) { print "soak: too few restarts after the warm-up to fit"; exit }
    d = n * sxx - sx * sx
    printf "soak: resident after each of %d restarts past the warm-up: anonymous %d -> %d kB (fit %.1f kB/min), file-backed %d -> %d kB (fit %.1f kB/min)\n", n, a1, an, (n * sxa - sx * sa) / d * 60, f1, fn, (n * sxf - sx * sf) / d * 60
  }' "$work/daemon.log"
# What the daemon warned about, once each (timestamps cut).
grep -E " (warn|warning|error|critical): " "$work/daemon.log" | cut -d' ' -f3- | sort | uniq -c |
  sort -rn | head -5 | sed 's/^/soak: log: /' || true
