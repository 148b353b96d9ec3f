#!/usr/bin/env bash
# Runs each fuzzer for SECONDS seconds on the kept corpus tests/fuzz/corpus/TARGET (small,
# minimised; read only) plus a working corpus in build/fuzz-corpus/TARGET seeded from the real
# samples (when ../shared is there) and from generated runs (EnSight files, and the manifests and
# chunk files of stores converted from them). Usage: tests/fuzz/run.sh SECONDS [GRANARY [TARGET...]]
# The fuzzers are taken from build/fuzz (the fuzz preset), or from $GRANARY_FUZZ_BUILD.
# tests/fuzz/minimise.sh folds what a long run found back into the kept corpus.
set -euo pipefail
seconds=${1:-60}
granary=${2:-build/release/tools/granary/granary}
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${GRANARY_FUZZ_BUILD:-$root/build/fuzz}
out=$root/build/fuzz-corpus
samples=$root/../shared/ensight-samples
mkdir -p "$out/case_file" "$out/geometry" "$out/variable" "$out/store_manifest" "$out/store_chunk"

if [[ -d $samples ]]; then
    find "$samples" -type f \( -iname '*.case' -o -iname '*.encas' \) -exec cp -t "$out/case_file" {} +
    find "$samples" -type f \( -iname '*.geo' -o -iname '*geo*' \) -size -600k \
        -exec cp -t "$out/geometry" {} + 2>/dev/null || true
    find "$samples" -type f ! -iname '*.case' ! -iname '*.geo' ! -iname '*.md' -size -300k \
        -exec cp -t "$out/variable" {} + 2>/dev/null || true
fi
if [[ -x $granary ]]; then
    for variant in "6 ascii little" "6 cbinary big" "gold fbinary little" "gold cbinary big"; do
        read -r format encoding endian <<<"$variant"
        dir=$(mktemp -d)
        "$granary" generate spouted-bed "$dir/run" --particles 1200 --steps 1 --format "$format" \
            --encoding "$encoding" --endian "$endian" --quiet >/dev/null
        tag="$format-$encoding-$endian"
        cp "$dir/run/spouted-bed.case" "$out/case_file/generated-$tag.case"
        cp "$dir/run/spouted-bed.geo" "$out/geometry/generated-$tag.geo"
        for f in "$dir"/run/spouted-bed.00000.*; do
            cp "$f" "$out/variable/generated-$tag-$(basename "$f")"
        done
        rm -rf "$dir"
    done
    # Stores: changing counts (presence blocks), moving parts, node variables; one and two
    # steps per chunk, bricks of 64 rows so that columns have several bricks.
    for variant in "conveyor 120 3 2" "ribbon-blender 150 2 1" "spouted-bed 1200 1 1"; do
        read -r name particles steps per_chunk <<<"$variant"
        dir=$(mktemp -d)
        "$granary" generate "$name" "$dir/run" --particles "$particles" --steps "$steps" \
            --quiet >/dev/null
        "$granary" convert "$dir/run/$name.case" "$dir/run.granary" --steps-per-chunk \
            "$per_chunk" --brick-rows 64 --quiet
        cp "$dir/run.granary/manifest.json" "$out/store_manifest/generated-$name.json"
        for f in "$dir"/run.granary/chunks/*.gch; do
            cp "$f" "$out/store_chunk/generated-$name-$(basename "$f")"
        done
        rm -rf "$dir"
    done
fi

status=0
targets=("${@:3}")
[[ ${#targets[@]} -gt 0 ]] || targets=(case_file geometry variable store_manifest store_chunk)
for target in "${targets[@]}"; do
    corpus=$out/$target
    kept=$root/tests/fuzz/corpus/$target
    echo "fuzz: ${target}_fuzzer for ${seconds} s on $(ls "$corpus" | wc -l) seeds" \
        "and $(ls "$kept" | wc -l) kept inputs"
    mkdir -p "$root/build/fuzz-findings/$target"
    if ! "$build/tests/fuzz/${target}_fuzzer" "$corpus" "$kept" -max_total_time="$seconds" \
        -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 \
        -artifact_prefix="$root/build/fuzz-findings/$target/" 2>"$root/build/fuzz-$target.log"; then
        echo "fuzz: ${target}_fuzzer FOUND A PROBLEM, see build/fuzz-$target.log"
        tail -40 "$root/build/fuzz-$target.log"
        status=1
    fi
    grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$root/build/fuzz-$target.log" || true
done
exit $status
