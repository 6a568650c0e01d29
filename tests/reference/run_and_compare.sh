#!/usr/bin/env bash
# Run a case with overrides and tube-compare the result with its stored reference.
# usage: run_and_compare.sh DELTASIM CASE REFERENCE OUTPUT [KEY=VALUE ...]
set -euo pipefail
exe=$1 case=$2 reference=$3 output=$4
shift 4
sets=()
for o in "$@"; do sets+=(--set "$o"); done
"$exe" run "$case" -o "$output" --quiet "${sets[@]}"
"$exe" compare "$output" "$reference"
