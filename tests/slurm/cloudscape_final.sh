#!/bin/sh
# The Slurm test's final step: merges the job array's cloudscape bricks, makes the same
# cloudscape in one process, and compares the two by vdb_digest (topology and bits of every grid).
#
# Usage: cloudscape_final.sh VDBNOISE VDB_DIGEST DIR N ARGS...
#   DIR holds part_0.vdb .. part_(N-1).vdb, written by `VDBNOISE cloudscape ARGS --brick auto`.
set -eu
cli="$1" digest="$2" dir="$3" n="$4"
shift 4
parts=""
k=0
while [ "$k" -lt "$n" ]; do
  parts="$parts $dir/part_$k.vdb"
  k=$((k + 1))
done
# shellcheck disable=SC2086  # the part names have no spaces (a mktemp directory)
"$cli" merge $parts -o "$dir/merged.vdb"
"$cli" cloudscape "$@" --quiet -o "$dir/single.vdb"
merged=$("$digest" "$dir/merged.vdb")
single=$("$digest" "$dir/single.vdb")
echo "merged: $merged"
echo "single: $single"
if [ "$merged" != "$single" ]; then
  echo "cloudscape_final: the merged bricks differ from the single-process cloudscape" >&2
  exit 1
fi
echo "cloudscape_final: $n bricks merged equal the single-process cloudscape"
