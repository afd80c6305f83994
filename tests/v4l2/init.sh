#!/bin/busybox sh
# /init of the V4L2 test guest (busybox-static). Mounts the host's root
# read-only over virtio-9p, chroots into it and runs tests/v4l2/guest.sh
# there, so toonface runs from the build tree with the host's libraries.
# Everything goes to the serial console; the host reads the TFTEST lines.
/bin/busybox --install -s /bin
export PATH=/bin

mkdir -p /proc /sys /dev /host
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
. /tf.env

fatal() {
  echo "TFTEST FAIL rig $*"
  echo "TFTEST DONE"
  poweroff -f
}

for m in $(cat /modules.list); do
  insmod "/modules/$(basename "$m")" || fatal "insmod $m failed"
done
mount -t 9p -o trans=virtio,version=9p2000.L,ro,msize=262144,cache=loose hostroot /host ||
  fatal "cannot mount the host root over virtio-9p"
# The guest's /tmp must be writable, but the checkout, the build tree or the
# data may live under the host's /tmp (CI clones there): keep those folders
# visible by binding them back over the tmpfs.
kept=""
n=0
for dir in "$TF_SOURCE" "$TF_BUILD" "$TF_DATA" "$TF_REFS" "$TF_MODULES"; do
  case "$dir" in
    /tmp/*)
      n=$((n + 1))
      mkdir -p "/keep/$n"
      mount --bind "/host$dir" "/keep/$n" || fatal "cannot keep $dir"
      kept="$kept $n:$dir"
      ;;
  esac
done
mount -t tmpfs -o size=1024m tmp /host/tmp || fatal "cannot mount tmpfs on /tmp"
for entry in $kept; do
  dir="${entry#*:}"
  mkdir -p "/host$dir"
  mount --bind "/keep/${entry%%:*}" "/host$dir" || fatal "cannot restore $dir"
done
mount -t tmpfs run /host/run
cp /tf.env /host/tmp/tf.env
mount --bind /dev /host/dev
mkdir -p /dev/shm && mount -t tmpfs shm /host/dev/shm
mount -t proc proc /host/proc
mount -t sysfs sys /host/sys

echo "TFTEST BOOTED $(cut -d' ' -f1 /proc/uptime)"
chroot /host /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/tmp \
  TF_BUILD="$TF_BUILD" TF_SOURCE="$TF_SOURCE" TF_MODULES="$TF_MODULES" TF_TESTS="$TF_TESTS" \
  TF_DATA="$TF_DATA" TF_REFS="$TF_REFS" TF_VCAM_FORMATS="${TF_VCAM_FORMATS:-}" TF_VCAM_SIZES="${TF_VCAM_SIZES:-}" \
  TF_VCAM_DEVICES="${TF_VCAM_DEVICES:-}" TF_GUEST_ENV="${TF_GUEST_ENV:-}" \
  TF_SPEED_VARIANTS="${TF_SPEED_VARIANTS:-}" TF_SPEED_S="${TF_SPEED_S:-}" TF_SPEED_BENCH="${TF_SPEED_BENCH:-}" \
  TF_SPEED_SIZES="${TF_SPEED_SIZES:-}" TF_SPEED_INPUT_FPS="${TF_SPEED_INPUT_FPS:-}" /bin/bash "$TF_SOURCE/tests/v4l2/guest.sh"
echo "TFTEST GUEST_EXIT $?"
echo "TFTEST DONE"
sync
poweroff -f
