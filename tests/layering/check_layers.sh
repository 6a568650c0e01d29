#!/usr/bin/env bash
# The layers point down (docs/api.md): each folder of include/deltasim and src may include only
# the folders below it, plus error.hpp and version.hpp. Fails naming every include that points up.
set -euo pipefail
root=$1
declare -A allowed=(
  [model]="model"
  [formulation]="model formulation"
  [integrator]="model formulation integrator"
  [simulation]="model formulation integrator simulation"
  [output]="model formulation integrator simulation output"
)
status=0
for layer in "${!allowed[@]}"; do
  for dir in "$root/include/deltasim/$layer" "$root/src/$layer"; do
    [ -d "$dir" ] || continue
    while IFS= read -r line; do
      file=${line%%:*}
      target=$(sed -E 's/.*#include [<"]deltasim\/([a-z_]+)\/.*/\1/' <<<"${line#*:}")
      if [[ " ${allowed[$layer]} " != *" $target "* ]]; then
        echo "${file#$root/}: includes deltasim/$target/ from $layer/" >&2
        status=1
      fi
    done < <(grep -rHE '#include [<"]deltasim/[a-z_]+/' "$dir" || true)
    if [[ $layer == model || $layer == formulation || $layer == integrator || $layer == simulation ]]; then
      if grep -rlE '#include <hdf5\.h>' "$dir"; then
        echo "$layer/ includes HDF5 (only output/ and compare/ may)" >&2
        status=1
      fi
    fi
  done
done
[ $status -eq 0 ] && echo "layers point down"
exit $status
