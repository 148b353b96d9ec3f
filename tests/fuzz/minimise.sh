#!/usr/bin/env bash
# Folds what tests/fuzz/run.sh found (build/fuzz-corpus/TARGET) into the kept corpus
# tests/fuzz/corpus/TARGET: libFuzzer's -merge keeps the smallest set of inputs that covers every
# feature of both. Inputs over 64 KiB are left out (the samples and generated runs that run.sh
# seeds again on every run are larger), so the kept corpus stays small.
# Usage: tests/fuzz/minimise.sh TARGET...   (fuzzers from build/fuzz or $GRANARY_FUZZ_BUILD)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${GRANARY_FUZZ_BUILD:-$root/build/fuzz}
for target in "$@"; do
    kept=$root/tests/fuzz/corpus/$target
    found=$root/build/fuzz-corpus/$target
    small=$(mktemp -d)
    merged=$(mktemp -d)
    mkdir -p "$kept"
    find "$kept" "$found" -type f -size -65k -exec cp -t "$small" {} + 2>/dev/null || true
    "$build/tests/fuzz/${target}_fuzzer" -merge=1 -rss_limit_mb=2048 -timeout=10 \
        "$merged" "$small" 2>"$root/build/fuzz-merge-$target.log"
    rm -rf "$kept" "$small"
    mv "$merged" "$kept"
    echo "minimise: $target keeps $(ls "$kept" | wc -l) inputs, $(du -sh "$kept" | cut -f1)"
done
