#!/usr/bin/env bash
# `mpirun -n 2 deltasim sweep` writes the study file one process writes (only /runs/wall_s, the
# machine's time, may differ); so does a shard run under mpirun.
set -euo pipefail
exe=$1 source_dir=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
study="$source_dir/cases/studies/forearm-gear.toml"
mpirun=(mpirun --allow-run-as-root --oversubscribe -n 2)
"$exe" sweep "$study" -q -j 1 -o "$work/single.h5" >/dev/null
timeout 300 "${mpirun[@]}" "$exe" sweep "$study" -q -o "$work/mpi.h5"
h5diff --exclude-path /runs/wall_s "$work/single.h5" "$work/mpi.h5"
"$exe" sweep "$study" -q --shard 1/3 -o "$work/shard-single.h5" >/dev/null
timeout 300 "${mpirun[@]}" "$exe" sweep "$study" -q --shard 1/3 -o "$work/shard-mpi.h5" >/dev/null
h5diff --exclude-path /runs/wall_s "$work/shard-single.h5" "$work/shard-mpi.h5"
echo "mpirun -n 2 sweep equals the single-process study file"
