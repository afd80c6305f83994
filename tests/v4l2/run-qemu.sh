#!/usr/bin/env bash
# The V4L2 test rig, host side: boots Debian's kernel under qemu (software
# emulation, no network) with a busybox initramfs that runs
# tests/v4l2/guest.sh against vivid and v4l2loopback, and turns the guest's
# "TFTEST PASS|FAIL|SKIP name detail" serial lines into the exit code.
#
#   tests/v4l2/run-qemu.sh BUILD_DIR [TEST...]
#
# TEST: the guest's test groups to run (default: all, see guest.sh).
# Env: TF_VCAM_FORMATS / TF_VCAM_SIZES / TF_VCAM_DEVICES (=exclusive) /
#      TF_VCAM_SHARED_READERS (default "ffmpeg v4l2-ctl") narrow
#      the virtual-camera matrix; TF_CAPTURE_FILTER (a --gtest_filter) the
#      capture tests; TF_COMPLIANCE_FORMATS (default "yuyv i420") the
#      compliance group; TF_FACE_SETTLE_S (default 8) how long the face
#      group holds each pose before reading; TF_MJPEG_SIZES (default
#      "1280x720 1920x1080") the sizes of the mjpeg group;
#      TF_V4L2_SILENCE_S (default 120) kills a guest that hangs (prints
#      nothing, not even its 20 s heartbeat, for that long), and
#      TF_V4L2_TIMEOUT_S (default 2400) one that runs longer in all;
#      TF_V4L2_CACHE (default BUILD_DIR/v4l2-cache) holds the fetched kernel;
#      TF_QEMU_CPU / TF_QEMU_SMP / TF_QEMU_ACCEL / TF_QEMU_MEM override the
#      emulated machine; TF_GUEST_ENV (e.g. "LP_NUM_THREADS=1") is set for
#      toonface in the guest; TF_SPEED_VARIANTS ("ENV;ENV", ";"-separated)
#      and TF_SPEED_S are the `speed` group's settings (see guest.sh).
set -uo pipefail

die() {
  echo "v4l2 rig: $*" >&2
  exit 1
}

[ $# -ge 1 ] || die "usage: run-qemu.sh BUILD_DIR [TEST...]"
build=$(cd "$1" && pwd -P) || die "no build dir $1"
shift
tests="${*:-all}"
here=$(cd "$(dirname "$0")" && pwd)
source_dir=$(cd "$here/../.." && pwd -P)
cache="${TF_V4L2_CACHE:-$build/v4l2-cache}"
timeout_s="${TF_V4L2_TIMEOUT_S:-2400}"
silence_s="${TF_V4L2_SILENCE_S:-120}"
data="${TOONFACE_DATA:-$source_dir/../shared/data}"
[ -d "$data" ] && data=$(cd "$data" && pwd -P)

for tool in qemu-system-x86_64 busybox gzip ffmpeg v4l2-ctl v4l2-compliance modprobe; do
  command -v "$tool" >/dev/null || die "$tool not found (run scripts/install-deps.sh)"
done
busybox_bin=$(command -v busybox)
# ldd succeeds only on a dynamic executable, which cannot run in the initramfs.
if ldd "$busybox_bin" >/dev/null 2>&1; then die "$busybox_bin is not static (install busybox-static)"; fi
[ -x "$build/daemon/toonface" ] || die "$build/daemon/toonface not built"
[ -x "$build/tests/v4l2/v4l2_guest_tests" ] || die "$build/tests/v4l2/v4l2_guest_tests not built"

start=$(date +%s)
tree=$(bash "$source_dir/scripts/v4l2-prepare.sh" "$cache" | tail -n1) || die "preparing the kernel failed"
abi=$(cat "$tree/ABI")
modules="$tree/root"
echo "v4l2 rig: kernel $abi, prepared in $(($(date +%s) - start)) s"

# The avatar with no face, as toonface renders it, for comparing what the
# virtual camera's readers get (rendered here: llvmpipe is slow under TCG).
refs="$build/v4l2-ref"
mkdir -p "$refs"
for size in 320x240 640x480 1280x720; do
  "$build/daemon/toonface" render --size "$size" --out "$refs/ref-$size.png" >/dev/null 2>&1 ||
    die "toonface render --size $size failed"
done

# The guest's frame_check reads them raw (RGB24): decoding a PNG there
# would need OpenCV's imgcodecs, whose 140 shared libraries took ~10 s to
# load per call under TCG.
to_rgb() { # PNG -> the same name, .rgb
  ffmpeg -nostdin -loglevel error -y -i "$1" -f rawvideo -pix_fmt rgb24 "${1%.png}.rgb" ||
    die "cannot convert $1 to raw RGB"
}
for size in 320x240 640x480 1280x720; do to_rgb "$refs/ref-$size.png"; done

# toonface's model caches (tracker/model_cache.hpp), made here at native
# speed in a folder the guest reads (its XDG_CACHE_HOME): decoding dlib's
# models and writing the caches under emulation made each guest's first
# toonface start 17-32 s. A cache is keyed by its source's path, size and
# mtime, which the guest sees unchanged through the shared root.
rm -rf "$refs/cache"
XDG_CACHE_HOME="$refs/cache" CACHE_DIRECTORY="" "$build/daemon/toonface" track-image \
  "$refs/ref-640x480.png" >/dev/null 2>&1 || die "toonface track-image (making the model caches) failed"
[ -d "$refs/cache/toonface" ] || die "toonface made no model cache in $refs/cache"

# The whole-path test (guest group "face"): three frames of video14.wmv, as
# YUYV 720x480 for vivid's S-Video output, with the yaw the CLM reference
# gives them (frames 37, 2 and 47 of video14_pose.txt: about -14, +1 and
# +10 deg, where our estimator agrees within 2 deg: -13, +1, +9; on frame
# 22, CLM's +10, ours says +1). For each, the avatar toonface draws for that
# face: the frame held for 3 s is replayed here (native speed) with
# --params-log, and the rig parameters of its last frame are drawn again
# with only the yaw swept over -30..30 (ref-N-yaw-Y.png, .rgb). A reader's frame
# shows the yaw of the nearest of those. One set of neutral renders for all
# poses does not work: frame 47's face is also pitched +14 and rolled -17,
# which matched the neutral render at yaw -25 better than any other.
# face-poses.txt: "YAW FILE" a line, in the order of the refs' N.
rm -f "$refs/face-poses.txt" "$refs"/ref-yaw-*.* "$refs"/ref-[0-9]-yaw-*.*
if [[ " $tests " == *" all "* || " $tests " == *" face "* ]]; then
  for f in video/webcam/video14.wmv video/webcam/clm_reference/video14_pose.txt; do
    [ -f "$data/$f" ] || die "test data missing: $data/$f (the face test needs it; set TOONFACE_DATA)"
  done
  : >"$refs/face-poses.txt.new"
  printf '[output]\ntargets = ["unused.mkv"]\n[avatar]\ncalibrate_s = 0.0\n' >"$refs/face.toml"
  n=0
  for frame in 37 2 47; do
    n=$((n + 1))
    yaw=$(awk -v f="$frame" '$1 == f {printf "%.0f", $8 * 180 / 3.14159265}' \
      "$data/video/webcam/clm_reference/video14_pose.txt")
    ffmpeg -nostdin -loglevel error -y -i "$data/video/webcam/video14.wmv" \
      -vf "select=eq(n\\,$((frame - 1))),scale=720:480" -frames:v 1 -pix_fmt yuyv422 \
      -f rawvideo "$refs/face-$frame.yuyv" || die "cannot take frame $frame of video14.wmv"
    ffmpeg -nostdin -loglevel error -y -stream_loop 14 -f rawvideo -pix_fmt yuyv422 -s 720x480 \
      -r 5 -i "$refs/face-$frame.yuyv" -c:v ffv1 -pix_fmt yuv422p "$refs/face-$frame.mkv" ||
      die "cannot make the held clip of frame $frame"
    "$build/daemon/toonface" replay "$refs/face-$frame.mkv" -o "$refs/face-$frame-avatar.mkv" \
      --config "$refs/face.toml" --params-log "$refs/face-$frame.params" >/dev/null 2>&1 ||
      die "toonface replay of frame $frame failed"
    # The last frame's parameters as "-p NAME=VALUE" words, the yaw left out.
    mapfile -t params < <(tail -n1 "$refs/face-$frame.params" |
      grep -o '"params":{[^}]*}' | sed 's/"params":{//; s/}$//' | tr ',' '\n' |
      sed 's/"//g; s/:/=/' | grep -v '^yaw=')
    [ ${#params[@]} -ge 10 ] || die "no rig parameters logged for frame $frame"
    for ref_yaw in -30 -25 -20 -15 -10 -5 0 5 10 15 20 25 30; do
      "$build/daemon/toonface" render --size 640x480 "${params[@]/#/-p}" -p "yaw=$ref_yaw" \
        --out "$refs/ref-$n-yaw-$ref_yaw.png" >/dev/null 2>&1 ||
        die "toonface render of frame $frame at yaw $ref_yaw failed"
      to_rgb "$refs/ref-$n-yaw-$ref_yaw.png"
    done
    echo "$yaw $refs/face-$frame.yuyv" >>"$refs/face-poses.txt.new"
    echo "v4l2 rig: face $n (video14 frame $frame, CLM yaw $yaw): avatar drawn natively with" \
      "$(tail -n1 "$refs/face-$frame.params" | grep -o '"yaw":[-0-9.]*' | head -n1)"
  done
  mv "$refs/face-poses.txt.new" "$refs/face-poses.txt"
fi

# The MJPEG camera (guest group "mjpeg"): for each of TF_MJPEG_SIZES, ten
# frames of video14.wmv (every 6th of its 15 fps, so each differs from the
# next; the middle 640x360, scaled to the size) as an MJPEG clip at 30 fps
# (mjpeg-WxH.mkv, yuvj422p as webcams send), which ffmpeg copies JPEG by
# JPEG into a v4l2loopback device in the guest; and those same JPEGs as
# ffmpeg decodes them here, raw BGR24 (mjpeg-WxH.bgr), what toonface's
# capture must deliver.
rm -f "$refs"/mjpeg-*.mkv "$refs"/mjpeg-*.bgr
if [[ " $tests " == *" all "* || " $tests " == *" mjpeg "* || " $tests " == *" mjpegrun "* ]]; then
  [ -f "$data/video/webcam/video14.wmv" ] ||
    die "test data missing: $data/video/webcam/video14.wmv (the mjpeg test needs it; set TOONFACE_DATA)"
  for size in ${TF_MJPEG_SIZES:-1280x720 1920x1080}; do
    ffmpeg -nostdin -loglevel error -y -i "$data/video/webcam/video14.wmv" \
      -vf "select=not(mod(n\\,6)),crop=640:360,scale=${size%x*}:${size#*x},setpts=N/30/TB" \
      -frames:v 10 -r 30 -an -c:v mjpeg -q:v 3 -pix_fmt yuvj422p "$refs/mjpeg-$size.mkv" ||
      die "cannot make the $size MJPEG clip"
    ffmpeg -nostdin -loglevel error -y -i "$refs/mjpeg-$size.mkv" -f rawvideo -pix_fmt bgr24 \
      "$refs/mjpeg-$size.bgr" || die "cannot decode the $size MJPEG clip"
  done
fi

# The service group (guest.sh test_service): this build installed as
# `sudo cmake --install build` would, staged here at native speed under
# service-root/ (the prefix /usr/local, the config in /etc/toonface, the
# unit in /usr/local/lib/systemd/system); the guest copies it onto its
# writable root and starts the unit with systemctl.
rm -rf "$refs/service-root"
if [[ " $tests " == *" all "* || " $tests " == *" service "* ]]; then
  env DESTDIR="$refs/service-root" cmake --install "$build" --prefix /usr/local >/dev/null ||
    die "cmake --install of $build (staged in $refs/service-root) failed"
  [ -f "$refs/service-root/usr/local/lib/systemd/system/toonface.service" ] ||
    die "cmake --install made no toonface.service"
  # As if it had run before: the model caches made above, where the unit's
  # CacheDirectory= is for a dynamic user (systemd gives them to that user).
  # Under emulation the first start spent a minute making them.
  mkdir -p "$refs/service-root/var/cache"
  mkdir -m 0700 "$refs/service-root/var/cache/private"
  cp -R "$refs/cache/toonface" "$refs/service-root/var/cache/private/toonface"
fi

# The initramfs: busybox, /init, and the modules that reach the host root
# (and overlay: the writable root the service group boots systemd on).
work=$(mktemp -d "${TMPDIR:-/tmp}/toonface-v4l2.XXXXXX")
qemu=""
# (a stopped run, e.g. ctest's own timeout, takes its guest with it)
trap '[ -n "$qemu" ] && kill -KILL "$qemu" 2>/dev/null; rm -rf "$work"' EXIT
trap 'exit 143' TERM INT
initrd_root="$work/initramfs"
mkdir -p "$initrd_root"/{bin,modules}
cp "$busybox_bin" "$initrd_root/bin/busybox"
cp "$here/init.sh" "$initrd_root/init"
chmod +x "$initrd_root/init"
: >"$initrd_root/modules.list"
for m in virtio_pci 9pnet_virtio 9p overlay; do
  modprobe -d "$modules" -S "$abi" --show-depends "$m" | awk '$1 == "insmod" {print $2}'
done | awk '!seen[$0]++' | while read -r ko; do
  cp "$ko" "$initrd_root/modules/"
  basename "$ko" >>"$initrd_root/modules.list"
done
cat >"$initrd_root/tf.env" <<EOF
TF_BUILD='$build'
TF_SOURCE='$source_dir'
TF_MODULES='$modules'
TF_TESTS='$tests'
TF_DATA='$data'
TF_REFS='$refs'
TF_VCAM_FORMATS='${TF_VCAM_FORMATS:-}'
TF_VCAM_SIZES='${TF_VCAM_SIZES:-}'
TF_VCAM_DEVICES='${TF_VCAM_DEVICES:-}'
TF_GUEST_ENV='${TF_GUEST_ENV:-}'
TF_SPEED_VARIANTS='${TF_SPEED_VARIANTS:-}'
TF_SPEED_S='${TF_SPEED_S:-}'
TF_SPEED_BENCH='${TF_SPEED_BENCH:-}'
TF_SPEED_SIZES='${TF_SPEED_SIZES:-}'
TF_SPEED_INPUT_FPS='${TF_SPEED_INPUT_FPS:-}'
EOF
# Every other TF_* setting (TF_CAPTURE_FILTER, TF_COMPLIANCE_FORMATS,
# TF_FACE_SETTLE_S, ...) reaches guest.sh too: init.sh copies this file to
# the guest's /tmp and guest.sh reads it.
for name in $(compgen -e | grep '^TF_'); do
  printf '%s=%q\n' "$name" "${!name}"
done >>"$initrd_root/tf.env"
(cd "$initrd_root" && find . | "$busybox_bin" cpio -o -H newc 2>/dev/null | gzip -1) >"$work/initrd.gz"

log="$build/v4l2-guest.log"
: >"$log"
echo "v4l2 rig: booting (hung when silent for ${silence_s} s, at most ${timeout_s} s; serial log $log)"
boot=$(date +%s)
qemu-system-x86_64 \
  -machine q35 -accel "${TF_QEMU_ACCEL:-tcg,thread=multi}" -cpu "${TF_QEMU_CPU:-max}" \
  -smp "${TF_QEMU_SMP:-2}" -m "${TF_QEMU_MEM:-3072}" \
  -display none -monitor none -serial "file:$log" -net none -no-reboot \
  -kernel "$modules/boot/vmlinuz-$abi" -initrd "$work/initrd.gz" \
  -append "console=ttyS0 panic=-1 loglevel=4 rdinit=/init" \
  -virtfs "local,path=/,mount_tag=hostroot,security_model=none,readonly=on,multidevs=remap" &
qemu=$!
# The watchdog: the guest beats every 20 s (init.sh) and prints as it goes,
# so a serial log that stops growing is a hung guest, however busy this
# host is; TF_V4L2_TIMEOUT_S bounds the whole run.
killed=""
last_size=0
last_growth=$boot
while kill -0 "$qemu" 2>/dev/null; do
  sleep 2
  now=$(date +%s)
  size=$(stat -c %s "$log" 2>/dev/null || echo 0)
  if [ "$size" != "$last_size" ]; then
    last_size=$size
    last_growth=$now
  fi
  if [ $((now - last_growth)) -ge "$silence_s" ]; then
    killed="hung: nothing on its console for ${silence_s} s"
  elif [ $((now - boot)) -ge "$timeout_s" ]; then
    killed="still running after ${timeout_s} s (TF_V4L2_TIMEOUT_S)"
  fi
  if [ -n "$killed" ]; then
    kill -TERM "$qemu" 2>/dev/null
    sleep 5
    kill -KILL "$qemu" 2>/dev/null
    break
  fi
done
wait "$qemu"
rc=$?
qemu=""
elapsed=$(($(date +%s) - boot))

sed -n 's/^.*\(TFTEST .*\)$/\1/p' "$log" | tr -d '\r' | grep -v '^TFTEST ALIVE'
if [ -n "$killed" ]; then
  echo "v4l2 rig: FAIL: guest killed after ${elapsed} s, $killed; last lines of $log:" >&2
  tail -n 30 "$log" >&2
  exit 1
fi
[ "$rc" -eq 0 ] || {
  tail -n 30 "$log" >&2
  die "qemu exited with $rc"
}
grep -q 'TFTEST DONE' "$log" || {
  tail -n 30 "$log" >&2
  die "guest stopped without reporting (no TFTEST DONE); see $log"
}
pass=$(grep -c 'TFTEST PASS' "$log")
fail=$(grep -c 'TFTEST FAIL' "$log")
skip=$(grep -c 'TFTEST SKIP' "$log")
echo "v4l2 rig: guest ran ${elapsed} s; $pass passed, $fail failed, $skip skipped"
if [ "$fail" -ne 0 ] || [ "$pass" -eq 0 ]; then
  echo "v4l2 rig: guest log tail:" >&2
  grep -v TFTEST "$log" | tail -n 40 >&2
  exit 1
fi
exit 0
