#!/usr/bin/env bash
# Prepares what the V4L2 test rig (tests/v4l2/) boots: Debian's own kernel,
# its modules (vivid among them) and v4l2loopback built from Debian's
# v4l2loopback-dkms source against the headers of that same kernel.
#
#   scripts/v4l2-prepare.sh CACHE_DIR
#
# Packages are fetched with `apt-get download` and unpacked with `dpkg -x`
# into CACHE_DIR (nothing is installed on this machine). The kernel image,
# headers, -common headers and kbuild of one version are kept together under
# CACHE_DIR/<version>/; a finished tree is reused, so a second run is offline.
# On success the last line printed is the prepared tree's path; it holds
#   boot/vmlinuz-<abi>, lib/modules/<abi>/ (depmod'ed, v4l2loopback under
#   updates/), and the file ABI with the kernel release.
set -euo pipefail

die() {
  echo "v4l2-prepare: $*" >&2
  exit 1
}

[ $# -eq 1 ] || die "usage: v4l2-prepare.sh CACHE_DIR"
cache=$1
mkdir -p "$cache"
cache=$(cd "$cache" && pwd)

for tool in apt-get apt-cache dpkg depmod make gcc; do
  command -v "$tool" >/dev/null || die "$tool not found (run scripts/install-deps.sh)"
done

# The kernel the linux-image-amd64 metapackage points at now (the metapackage
# has the image's version). Without apt's lists (or offline) fall back on the
# newest tree already prepared.
meta=$(apt-cache show --no-all-versions linux-image-amd64 2>/dev/null || true)
abi=$(echo "$meta" | sed -n 's/^Depends:.*linux-image-\([0-9][^ ,]*-amd64\).*/\1/p' | head -n1)
version=$(echo "$meta" | sed -n 's/^Version: //p' | head -n1)
if [ -z "$abi" ] || [ -z "$version" ]; then
  newest=$(ls -d "$cache"/*/done 2>/dev/null | sort -V | tail -n1 || true)
  [ -n "$newest" ] || die "apt-cache knows no linux-image-amd64 and nothing is cached in $cache (run apt-get update)"
  echo "v4l2-prepare: apt metadata unavailable, reusing $(dirname "$newest")" >&2
  dirname "$newest"
  exit 0
fi

tree="$cache/$abi"
if [ -f "$tree/done" ] && [ "$(cat "$tree/done")" = "$version" ]; then
  echo "$tree"
  exit 0
fi

echo "v4l2-prepare: kernel $abi ($version)" >&2
rm -rf "$tree"
mkdir -p "$tree/debs" "$tree/root"
# linux-kbuild-X.Y is shared by every ABI of a series: pin it to the same
# version as the image, or its modpost may not match the headers.
series=$(echo "$abi" | sed -n 's/^\([0-9]*\.[0-9]*\)\..*/\1/p')
common="linux-headers-${abi%-amd64}-common"
(cd "$tree/debs" &&
  apt-get download -q "linux-image-$abi=$version" "linux-headers-$abi=$version" \
    "$common=$version" "linux-kbuild-$series=$version" v4l2loopback-dkms \
    >"$tree/download.log" 2>&1) ||
  die "apt-get download failed (see $tree/download.log): $(tail -n1 "$tree/download.log")"
for deb in "$tree"/debs/*.deb; do
  dpkg -x "$deb" "$tree/root"
done

root="$tree/root"
headers="$root/usr/src/linux-headers-$abi"
[ -f "$root/boot/vmlinuz-$abi" ] || die "no boot/vmlinuz-$abi in linux-image-$abi"
[ -f "$headers/Makefile" ] || die "no headers Makefile in linux-headers-$abi"
# Debian's per-flavour Makefile includes the -common tree by an absolute
# /usr/src path, which does not exist here: point it at the unpacked copy.
sed -i "s|^include /usr/src/|include $root/usr/src/|" "$headers/Makefile"

src=$(ls -d "$root"/usr/src/v4l2loopback-* 2>/dev/null | head -n1)
[ -n "$src" ] || die "no v4l2loopback source in v4l2loopback-dkms"
rm -rf "$tree/v4l2loopback"
cp -r "$src" "$tree/v4l2loopback"
make -C "$headers" M="$tree/v4l2loopback" modules >"$tree/v4l2loopback-build.log" 2>&1 ||
  die "building v4l2loopback against $abi failed (see $tree/v4l2loopback-build.log)"
mkdir -p "$root/lib/modules/$abi/updates"
cp "$tree/v4l2loopback/v4l2loopback.ko" "$root/lib/modules/$abi/updates/"
depmod -b "$root" "$abi"

# The debs are no longer needed: keep the cache to what the rig boots.
rm -rf "$tree/debs" "$root/usr/share/doc"
echo "$abi" >"$tree/ABI"
echo "$version" >"$tree/done"
echo "$tree"
