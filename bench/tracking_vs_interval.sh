#!/bin/bash
# How many true particle links `granary convert --ids track` recovers as the frame interval grows
# (docs/performance.md, "Tracking: links recovered against frame interval"). Generates one
# rotating-drum run (collisional DEM flow, particle order shuffled every step) at the finest
# interval over DURATION seconds and samples it more coarsely by case files that take every k-th
# of its steps: the case is a pure function of (particles, seed, t), so a coarse sample is
# exactly what `granary generate --dt k*DT` writes (docs/cases/rotating-drum.md; checked with 300
# spheres: every value of t = 0.04 s is the same from --dt 0.0025 and --dt 0.04). Then runs
# tracking_recovery_bench on each (a fresh process each) and on the real LIGGGHTS chute run
# (../shared/real-runs, truth id_n) when present, and prints a markdown table.
#
#   bench/tracking_vs_interval.sh [--dir D] [--particles N] [--duration S] [--reuse] [--clean]
#
# After building granary and tracking_recovery_bench (release). The run stays in D (--reuse takes
# it again instead of generating; --clean removes D at the end). Most of the time is generating.
set -euo pipefail

dir="${TMPDIR:-/tmp}/granary-tracking-interval"
particles=5000
duration=0.4
fine_dt=0.0025
reuse=0
clean=0
while [[ $# -gt 0 ]]; do
    case "$1" in
        --dir) dir="$2"; shift 2 ;;
        --particles) particles="$2"; shift 2 ;;
        --duration) duration="$2"; shift 2 ;;
        --reuse) reuse=1; shift ;;
        --clean) clean=1; shift ;;
        *) echo "usage: $0 [--dir D] [--particles N] [--duration S] [--reuse] [--clean]" >&2
           exit 2 ;;
    esac
done

root="$(cd "$(dirname "$0")/.." && pwd)"
granary="$root/build/release/tools/granary/granary"
bench="$root/build/release/bench/tracking_recovery_bench"
chute="$root/../shared/real-runs/chute/chute.0.case"
for exe in "$granary" "$bench"; do
    if [[ ! -x "$exe" ]]; then
        echo "$0: $exe is missing: /work/bin/gbuild granary tracking_recovery_bench" >&2
        exit 1
    fi
done
command -v jq >/dev/null || { echo "$0: needs jq" >&2; exit 1; }

# Frame intervals as multiples of the finest; a multiple is used only if it divides the steps.
multiples=(1 2 4 8 16 32)
intervals=$(awk -v d="$duration" -v f="$fine_dt" 'BEGIN { printf "%d", d / f + 0.5 }')
fine="$dir/drum-$particles"
mkdir -p "$dir"
start=$SECONDS
stamp="particles $particles, dt $fine_dt, steps $((intervals + 1)), shuffled, seed 1"
if [[ $reuse == 1 && -f "$fine/stamp" && "$(cat "$fine/stamp")" == "$stamp" ]]; then
    echo "reusing $fine ($stamp)" >&2
else
    echo "generating rotating-drum: $stamp ..." >&2
    "$granary" generate rotating-drum "$fine" --particles "$particles" --dt "$fine_dt" \
        --steps $((intervals + 1)) --shuffle --quiet --force >/dev/null
    echo "$stamp" >"$fine/stamp"
fi
generated=$((SECONDS - start))
case_file="$fine/rotating-drum.case"

# A case file beside the run's files that takes every k-th step: the same header, a time set
# with filename increment k and every k-th time value.
every_case() {
    local k=$1 out="$fine/every-$1.case"
    awk -v k="$k" '
        !in_time { print; in_time = /^TIME/; next }
        /^time values:/ { reading = 1; next }
        reading { for (i = 1; i <= NF; ++i) times[n++] = $i }
        END {
            m = 0
            for (i = 0; i < n; i += k) picked[m++] = times[i]
            print "time set: 1"
            print "number of steps: " m
            print "filename start number: 0"
            print "filename increment: " k
            print "time values:"
            for (i = 0; i < m; ++i) printf "%s%s", picked[i], (i % 5 == 4 || i == m - 1) ? "\n" : " "
        }' "$case_file" >"$out"
    echo "$out"
}

results=()
for k in "${multiples[@]}"; do
    if ((intervals % k != 0 || intervals / k < 2)); then
        continue
    fi
    c=$(every_case "$k")
    echo "tracking every $k-th step ($(awk -v k="$k" -v f="$fine_dt" 'BEGIN { print k * f }') s)" >&2
    results+=("$("$bench" "$c" --truth file --json)")
done
if [[ -f "$chute" ]]; then
    echo "tracking the chute run (truth id_n)" >&2
    results+=("$("$bench" "$chute" --truth id_n --json)")
else
    echo "skipping the chute run: $chute is absent" >&2
fi

echo
echo "| run | frame interval | steps | displacement per frame, largest / 99th pct. (median radii) |" \
    "prediction miss, largest (radii) / links beyond the gate | true links | recovered | rate |" \
    "false links | born / ended: true, tracker | ambiguous | expected wrong |" \
    "estimated accuracy | true accuracy | tracker ms / step (median, slowest) |"
echo "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- | ---: | ---: | ---: |" \
    "---: | ---: |"
for r in "${results[@]}"; do
    jq -r '[(if (.case | test("chute")) then "chute (LIGGGHTS), \(.particles)"
             else "rotating-drum, \(.particles)" end),
            .dt_min, .steps, .displacement_max_radii, .displacement_p99_radii,
            .prediction_miss_max_radii, .prediction_miss_over_gate, .true_links,
            .recovered, .rate, .false_links, .true_born, .true_ended, .tracker_born,
            .tracker_ended, .ambiguous, .expected_wrong, .estimated_accuracy, .true_accuracy,
            .tracker_seconds_per_step_median, .tracker_seconds_per_step_max] | @tsv' <<<"$r" |
        awk -F'\t' '{
            printf "| %s | %g s | %d | %.1f / %.1f | %.1f / %d | %d | %d | %.3f %% | %d |" \
                   " %d / %d, %d / %d | %d | %.1f | %.4f %% | %.4f %% | %.1f, %.1f |\n",
                   $1, $2, $3, $4, $5, $6, $7, $8, $9, 100 * $10, $11, $12, $13, $14, $15,
                   $16, $17, 100 * $18, 100 * $19, 1e3 * $20, 1e3 * $21 }'
done
tracker=$(git -C "$root" log -1 --format=%h -- converters/tracking 2>/dev/null || echo unknown)
if [[ -n "$(git -C "$root" status --porcelain -- converters/tracking 2>/dev/null)" ]]; then
    tracker="$tracker + uncommitted changes"
fi
echo
echo "The gate: $(jq -r .search_fraction <<<"${results[0]}") radii (TrackerOptions" \
    "search_fraction). Tracker (converters/tracking) at $tracker."
echo "Generating took $generated s; everything $((SECONDS - start)) s. $(nproc) cores," \
    "$(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'), load average" \
    "$(cut -d' ' -f1 /proc/loadavg) at the end."
if [[ $clean == 1 ]]; then
    rm -rf "$dir"
fi
