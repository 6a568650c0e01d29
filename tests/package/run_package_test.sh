#!/usr/bin/env bash
# Install the build tree into a scratch prefix, move the prefix (the package must be
# relocatable), then build a consumer project against it and check that its run of the report's
# robot, built in code, equals the installed CLI's run of the installed cases/report-pd.toml to
# the bit (h5diff without tolerances, dataset by dataset). Then build examples/four_bar (a user's
# own mechanism) against it, run it (it checks its derivatives, constraints and energy) and
# read its run file with the installed `deltasim compare`.
set -euo pipefail
build_dir=$1 source_dir=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
cmake --install "$build_dir" --prefix "$work/installed" >/dev/null
mv "$work/installed" "$work/prefix"
if grep -rq "$work/installed" "$work/prefix/lib/cmake/deltasim"; then
  echo "the installed CMake package names its install prefix: not relocatable" >&2
  exit 1
fi
cmake -S "$source_dir/tests/package" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/build" >/dev/null
"$work/build/consumer" "$work/consumer.h5"
"$work/prefix/bin/deltasim" run "$work/prefix/share/deltasim/cases/report-pd.toml" -q -o "$work/cli.h5" >/dev/null
for d in /time /state/q /state/v /state/lambda /input/tau /diagnostics/constraint /diagnostics/constraint_velocity \
         /diagnostics/energy /solver/order /solver/step_size /reference/q; do
  h5diff "$work/cli.h5" "$work/consumer.h5" "$d" "$d" || { echo "$d differs" >&2; exit 1; }
done
echo "consumer: every dataset equals the CLI's to the bit"
cmake -S "$source_dir/examples/four_bar" -B "$work/four_bar" -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/four_bar" >/dev/null
"$work/four_bar/four_bar" "$work/four_bar.h5"
"$work/prefix/bin/deltasim" compare "$work/four_bar.h5" "$work/four_bar.h5" >/dev/null
echo "four_bar: built against the installed package, its checks pass, compare reads its run"
