#!/usr/bin/env bash
# `mpirun -n 2 deltasim sweep` (and `size`) writes the study file one process writes, to the byte (without
# /runs/wall_s, the machine's time); so does a shard run under mpirun. With wall_s the tables agree.
set -euo pipefail
exe=$1 source_dir=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
study="$source_dir/cases/studies/forearm-gear.toml"
mpirun=(mpirun --allow-run-as-root --oversubscribe -n 2)
"$exe" sweep "$study" -q -j 1 --no-wall-time -o "$work/single.h5" >/dev/null
timeout 300 "${mpirun[@]}" "$exe" sweep "$study" -q --no-wall-time -o "$work/mpi.h5"
cmp "$work/single.h5" "$work/mpi.h5"
"$exe" sweep "$study" -q --shard 1/3 --no-wall-time -o "$work/shard-single.h5" >/dev/null
timeout 300 "${mpirun[@]}" "$exe" sweep "$study" -q --shard 1/3 --no-wall-time -o "$work/shard-mpi.h5" >/dev/null
cmp "$work/shard-single.h5" "$work/shard-mpi.h5"
"$exe" sweep "$study" -q -j 2 -o "$work/timed.h5" >/dev/null
timeout 300 "${mpirun[@]}" "$exe" sweep "$study" -q -o "$work/timed-mpi.h5" >/dev/null
h5diff --exclude-path /runs/wall_s "$work/timed.h5" "$work/timed-mpi.h5"
# A sizing search likewise: the ranking and the pruned designs too.
pp="$source_dir/cases/pick-and-place.toml"
"$exe" size "$pp" -q -j 1 --no-wall-time --ratios 25,40 -o "$work/size-single.h5" >/dev/null
timeout 300 "${mpirun[@]}" "$exe" size "$pp" -q --no-wall-time --ratios 25,40 -o "$work/size-mpi.h5" >/dev/null
cmp "$work/size-single.h5" "$work/size-mpi.h5"
echo "mpirun -n 2 sweep and size equal the single-process study files"
