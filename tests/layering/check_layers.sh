#!/usr/bin/env bash
# The layers point down (docs/api.md): each folder of include/deltasim and src may include only
# the folders below it, plus the top-level headers (error.hpp, enum_names.hpp, version.hpp).
# Every folder has a place in the order; a folder missing from it fails the check, so a new one
# must be given its place. Fails naming every include that points up.
set -euo pipefail
root=$1
# Bottom to top: the engine (model .. simulation), what is built on runs (analysis), files
# (output), the case-file compiler (config), regression (compare), studies (study), the
# library's commands (app) and the executable (cli).
order=(model formulation integrator simulation analysis output config compare study app cli)
status=0
declare -A rank=()
for i in "${!order[@]}"; do rank[${order[$i]}]=$i; done
for dir in "$root"/include/deltasim/*/ "$root"/src/*/; do
  layer=$(basename "$dir")
  if [[ -z ${rank[$layer]+set} ]]; then
    echo "${dir#$root/}: a folder with no place in the layer order (tests/layering/check_layers.sh)" >&2
    status=1
    continue
  fi
  while IFS= read -r line; do
    file=${line%%:*}
    target=$(sed -E 's/.*#include [<"](deltasim\/|(\.\.\/)+)([a-z_]+)\/.*/\3/' <<<"${line#*:}")
    if [[ -z ${rank[$target]+set} ]] || (( rank[$target] > rank[$layer] )); then
      echo "${file#$root/}: includes $target/ from $layer/" >&2
      status=1
    fi
  done < <(grep -rHE '#include [<"](deltasim/|(\.\./)+)[a-z_]+/' "$dir" || true)
  if (( rank[$layer] < rank[output] )) && grep -rlE '#include <(hdf5|H5[A-Za-z]*)\.h>' "$dir"; then
    echo "$layer/ includes HDF5 (only output/ and the layers above it may)" >&2
    status=1
  fi
done
# The top-level headers (error.hpp, enum_names.hpp) sit below every folder.
if grep -HE '#include [<"]deltasim/[a-z_]+/' "$root"/include/deltasim/*.hpp >&2; then
  echo "include/deltasim/*.hpp: a top-level header includes a folder's header" >&2
  status=1
fi
[ $status -eq 0 ] && echo "layers point down: ${order[*]}"
exit $status
