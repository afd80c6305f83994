#!/usr/bin/env bash
# One library per folder: tracker/, avatar/ and portrait/ know nothing of each
# other or of daemon/; daemon/io/ knows nothing of the stages. Prints each offending
# include and fails when there is one.
set -u
cd "$(dirname "$0")/.."
status=0
check() {  # folder, forbidden include prefixes...
  local folder=$1
  shift
  for prefix in "$@"; do
    if hits=$(grep -rnE "#include +\"$prefix/" "$folder" --include='*.cpp' --include='*.hpp'); then
      echo "layering: $folder must not include $prefix/:"
      echo "$hits"
      status=1
    fi
  done
}
check tracker avatar portrait daemon
check avatar tracker portrait daemon
check portrait tracker avatar daemon
check common tracker avatar portrait daemon
check daemon/io tracker avatar
[ $status -eq 0 ] && echo "layering: ok"
exit $status
