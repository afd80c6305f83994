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
# The heartbeat run-qemu.sh watches: a guest that stops beating is hung; a
# slow one (a busy host) keeps beating and is given the time it needs.
(while :; do
  sleep 20
  echo "TFTEST ALIVE $(cut -d' ' -f1 /proc/uptime)"
done) &
heartbeat=$!
chroot /host /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/tmp \
  TF_BUILD="$TF_BUILD" TF_SOURCE="$TF_SOURCE" TF_MODULES="$TF_MODULES" TF_TESTS="$TF_TESTS" \
  TF_DATA="$TF_DATA" TF_REFS="$TF_REFS" TF_VCAM_FORMATS="${TF_VCAM_FORMATS:-}" TF_VCAM_SIZES="${TF_VCAM_SIZES:-}" \
  TF_VCAM_DEVICES="${TF_VCAM_DEVICES:-}" TF_GUEST_ENV="${TF_GUEST_ENV:-}" \
  TF_SPEED_VARIANTS="${TF_SPEED_VARIANTS:-}" TF_SPEED_S="${TF_SPEED_S:-}" TF_SPEED_BENCH="${TF_SPEED_BENCH:-}" \
  TF_SPEED_SIZES="${TF_SPEED_SIZES:-}" TF_SPEED_INPUT_FPS="${TF_SPEED_INPUT_FPS:-}" /bin/bash "$TF_SOURCE/tests/v4l2/guest.sh"
echo "TFTEST GUEST_EXIT $?"

# Group "service": the installed unit under systemd, which must be PID 1 for
# that. The root it boots is the host's again, made writable by an overlay
# (a tmpfs over the read-only 9p mount), so installing and systemd's own
# state change nothing on the host. systemd starts only tf-guest.target:
# guest.sh's service group, whose unit prints the last TFTEST lines and
# powers the guest off (guest.sh service-done). The devices stay as the
# groups above left them (the modules are loaded).
case " $TF_TESTS " in
  *" all "* | *" service "*)
    new=/newroot
    mkdir -p /overlay "$new"
    mount -t tmpfs -o size=1024m overlay /overlay && mkdir -p /overlay/upper /overlay/work &&
      mount -t overlay overlay -o lowerdir=/host,upperdir=/overlay/upper,workdir=/overlay/work "$new" ||
      fatal "cannot make the writable root for systemd (overlay on 9p)"
    units="$new/etc/systemd/system"
    mkdir -p "$units"
    cat >"$units/tf-guest.target" <<EOF
[Unit]
Description=toonface V4L2 guest: the service group
Requires=tf-guest.service
After=tf-guest.service
AllowIsolate=yes
EOF
    # StandardOutput=tty: the TFTEST lines go to the serial console.
    cat >"$units/tf-guest.service" <<EOF
[Unit]
Description=toonface V4L2 guest: tests/v4l2/guest.sh service
[Service]
Type=oneshot
ExecStart=/bin/bash "$TF_SOURCE/tests/v4l2/guest.sh" service
ExecStopPost=/bin/bash "$TF_SOURCE/tests/v4l2/guest.sh" service-done
StandardInput=null
StandardOutput=tty
StandardError=inherit
TTYPath=/dev/console
TimeoutStartSec=${TF_SERVICE_TIMEOUT_S:-$((200 * ${TF_TIME_SCALE:-3}))}
EOF
    # What this boot does not need and would spend emulated seconds on (a
    # start of each generator, of each modprobe; 46 s from here to the test
    # unit with them): only journald and what the units ask for stay.
    # tmpfiles' boot pass would also empty /tmp, where the checkout may be.
    for unit in systemd-tmpfiles-setup.service systemd-tmpfiles-setup-dev.service \
      systemd-timesyncd.service systemd-pstore.service timers.target modprobe@.service \
      kmod-static-nodes.service systemd-binfmt.service proc-sys-fs-binfmt_misc.automount \
      systemd-sysusers.service systemd-random-seed.service systemd-update-utmp.service \
      systemd-modules-load.service systemd-sysctl.service systemd-journal-flush.service \
      systemd-repart.service systemd-firstboot.service systemd-machine-id-commit.service \
      systemd-ask-password-console.path dev-hugepages.mount dev-mqueue.mount \
      sys-kernel-debug.mount sys-kernel-tracing.mount sys-kernel-config.mount \
      sys-fs-fuse-connections.mount; do
      ln -sf /dev/null "$units/$unit"
    done
    mkdir -p "$new/etc/systemd/system-generators"
    for generator in "$new"/lib/systemd/system-generators/*; do
      ln -sf /dev/null "$new/etc/systemd/system-generators/${generator##*/}"
    done
    cp /tf.env "$new/tmp/tf.env"
    # The host may be a container: systemd would take the guest for one too.
    rm -f "$new/.dockerenv" "$new/run/.containerenv"
    # (its sleep is this initramfs's busybox, which switch_root deletes;
    # guest.sh beats under systemd)
    kill "$heartbeat"
    echo "TFTEST INFO booting systemd at $(cut -d' ' -f1 /proc/uptime) s"
    exec switch_root "$new" /lib/systemd/systemd --unit=tf-guest.target --show-status=error
    ;;
esac
echo "TFTEST DONE"
sync
poweroff -f
