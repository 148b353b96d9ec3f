#!/usr/bin/env bash
# End-to-end tests of the real `granary` binary: help, clear errors with exit code 2 for bad
# arguments, and no half-written output folder when generation fails or is killed.
set -u
granary=$1
work=$2
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
passed=0
failed=0

check() {  # check <name> <expected exit> <text expected in output> -- command...
    local name=$1 want=$2 text=$3
    shift 4
    local out rc
    out=$("$@" 2>&1)
    rc=$?
    if [[ $rc -eq $want && "$out" == *"$text"* ]]; then
        passed=$((passed + 1))
    else
        failed=$((failed + 1))
        printf 'FAIL %s: exit %s (wanted %s), output:\n%s\n' "$name" "$rc" "$want" "$out"
    fi
}

expect() {  # expect <name> <condition...>
    local name=$1
    shift
    if "$@"; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL $name"; fi
}

check help 0 "generate" -- "$granary" --help
check generate-help 0 "--encoding" -- "$granary" generate --help
check no-command 2 "" -- "$granary"
check typo 2 "did you mean 'generate'" -- "$granary" genrate
check unknown-case 2 "ribbon-blender" -- "$granary" generate blender out
check bad-encoding 2 "utf8" -- "$granary" generate conveyor out --encoding utf8
check bad-steps 2 "--steps" -- "$granary" generate conveyor out --steps 0
check bad-dt 2 "--dt" -- "$granary" generate conveyor out --dt -1
check too-many 2 "holds at most" -- "$granary" generate ribbon-blender out --particles 9000000
expect nothing-written-on-error test ! -e out

check small-run 0 '"steps": 3' -- "$granary" generate spouted-bed out --particles 2000 --steps 3 \
    --format 6 --encoding fbinary --endian big --json
expect case-file test -f out/spouted-bed.case
check info 0 "EnSight 6, Fortran binary, big-endian" -- "$granary" info out/spouted-bed.case
check info-json 0 '"particle_counts"' -- "$granary" info out/spouted-bed.case --json
check info-help 0 "--json" -- "$granary" info --help
check info-missing 1 "nope.case" -- "$granary" info nope.case
# A cut geometry file: the error names the file and the byte offset.
mkdir -p cut && cp out/spouted-bed.* cut/
head -c 5000 out/spouted-bed.geo >cut/spouted-bed.geo
check info-truncated 1 "spouted-bed.geo, byte" -- "$granary" info cut/spouted-bed.case
rm -f cut/spouted-bed.00001.mgeo
check info-missing-step 1 "spouted-bed.00001.mgeo" -- "$granary" info cut/spouted-bed.case
check no-overwrite 2 "already exists" -- "$granary" generate spouted-bed out --steps 2
expect old-kept test -f out/spouted-bed.00002.mgeo
check force 0 "spouted-bed" -- "$granary" generate spouted-bed out --steps 2 --force --quiet
expect replaced test ! -e out/spouted-bed.00002.mgeo

# A kill in the middle of writing leaves no folder under the final name.
"$granary" generate ribbon-blender killed --particles 20000 --steps 50000 --quiet >/dev/null 2>&1 &
pid=$!
sleep 2
kill -9 "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
expect killed-not-visible test ! -e killed
expect staging-was-used bash -c 'ls -d .killed.partial-* >/dev/null 2>&1'

echo "$passed passed, $failed failed"
[[ $failed -eq 0 ]]
