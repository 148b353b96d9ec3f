#!/usr/bin/env bash
# End-to-end tests of the real `granary` binary: help, clear errors with exit code 2 for bad
# arguments, no half-written output folder when generation fails or is killed, and the store
# commands (convert, info, verify, pathlines, export). Usage: cli_test.sh GRANARY WORK SCHEMA
set -u
granary=$1
work=$2
schema=${3:-}  # schemas/store-manifest.schema.json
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

# A check this machine cannot run (no OpenGL context): a skip, or under GRANARY_REQUIRE_ALL=1 (CI)
# a failure, as tests/support/skip_policy.h rules for the gtests.
skip() {  # skip <name> <reason>
    if [[ "${GRANARY_REQUIRE_ALL:-}" == 1 ]]; then
        failed=$((failed + 1))
        printf 'FAIL %s: GRANARY_REQUIRE_ALL=1 forbids skipping, and it would skip: %s\n' "$1" "$2"
    else
        echo "SKIP $1: $2"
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

# The store: convert, info, verify, pathlines, export; clear errors; schema-valid manifest.
"$granary" generate conveyor conv --particles 3000 --steps 6 --quiet >/dev/null
check convert 0 "6 of 6 steps written" -- "$granary" convert conv/conveyor.case conv.granary
check convert-help 0 "--ids" -- "$granary" convert --help
check convert-exists 2 "already exists" -- "$granary" convert conv/conveyor.case conv.granary
check convert-order-refused 2 "same particle count" -- "$granary" convert conv/conveyor.case \
    o.granary --ids order
expect no-store-after-error test ! -e o.granary
check convert-no-case 1 "missing.case" -- "$granary" convert missing.case m.granary
check store-info 0 "attribute  velocity" -- "$granary" info conv.granary
check store-info-json 0 '"compression_ratio"' -- "$granary" info conv.granary --json
expect manifest-matches-schema /usr/bin/python3 -c "import json, jsonschema, sys
jsonschema.validate(json.load(open('conv.granary/manifest.json')), json.load(open(sys.argv[1])))" \
    "$schema"
check verify 0 "" -- "$granary" verify conv.granary
check pathlines-csv 0 "lines of 3 particles" -- "$granary" pathlines conv.granary --ids 1,2,3 \
    -o p.csv
expect csv-header bash -c 'head -1 p.csv | grep -q "^id,step,time,x,y,z,radius,velocity_0"'
# A store with tracks: the same pathlines, byte for byte; info says so; the manifest still fits.
check convert-tracks 0 "6 of 6 steps written" -- "$granary" convert conv/conveyor.case \
    tracks.granary --tracks
check store-info-tracks 0 "tracks     yes" -- "$granary" info tracks.granary
check verify-tracks 0 "" -- "$granary" verify tracks.granary
check pathlines-csv-tracks 0 "lines of 3 particles" -- "$granary" pathlines tracks.granary \
    --ids 1,2,3 -o p-tracks.csv
expect pathlines-tracks-equal cmp p.csv p-tracks.csv
expect manifest-tracks-matches-schema /usr/bin/python3 -c "import json, jsonschema, sys
m = json.load(open('tracks.granary/manifest.json')); assert m['tracks'] is True
jsonschema.validate(m, json.load(open(sys.argv[1])))" "$schema"
check pathlines-box 0 "lines of" -- "$granary" pathlines conv.granary --steps 1:4 --every 2 \
    --select box:-10,-10,-10,10,10,10@1 -o box.vtp
check pathlines-bad-box 2 "six numbers" -- "$granary" pathlines conv.granary --select box:1,2@0 \
    -o x.vtp
check pathlines-none 2 "choose particles" -- "$granary" pathlines conv.granary -o x.vtp
check pathlines-bad-attr 2 "has no attribute 'speed'" -- "$granary" pathlines conv.granary \
    --all --attributes speed -o x.csv
check export-step 0 "surface files" -- "$granary" export conv.granary --step 2 -o s2.vtp
expect export-surface bash -c 'ls s2_*.vtp >/dev/null'
check export-all 0 "6 steps" -- "$granary" export conv.granary --all -o run.pvd
expect pvd-written test -f run.pvd
check export-bad-step 2 "out of range" -- "$granary" export conv.granary --step 99 -o s.vtp
check not-a-store 1 "no manifest.json" -- "$granary" info conv
# Damage: a flipped byte is named by verify and by the reader.
cp -r conv.granary bad.granary
chunk=$(ls bad.granary/chunks/*.gch | head -1)
# The middle of the file: particle columns, which every export reads (the ID index at its start
# is read only for trajectories and verify).
middle=$(($(stat -c %s "$chunk") / 2))
printf '\xff\xff\xff\xff' | dd of="$chunk" bs=1 seek="$middle" conv=notrunc status=none
check verify-damage 1 "checksum" -- "$granary" verify bad.granary
check export-damage 1 "checksum" -- "$granary" export bad.granary --all -o d.pvd

# compare: arguments and unreadable files (comparisons of real EXR files: compare_command_test).
check compare-help 0 "--max-id-mismatch" -- "$granary" compare --help
check compare-one-file 2 "candidate" -- "$granary" compare a.exr
check compare-missing 1 "absent.exr" -- "$granary" compare absent.exr absent.exr
echo "not an image" >text.exr
check compare-not-exr 1 "text.exr: not an OpenEXR file" -- "$granary" compare text.exr text.exr
check compare-bad-threshold 2 "--max-off-share" -- "$granary" compare text.exr text.exr \
    --max-off-share 3

# render: a step to PNG and EXR through the Embree backend; the saved camera reproduces the
# view exactly, so a second render compares equal; sequences write numbered frames.
check render-help 0 "--opacity-by" -- "$granary" render --help
check render-png 0 "1 frame of 160×120" -- "$granary" render conv.granary --step 2 --width 160 \
    --height 120 --colorbar -o r.png --save-camera cam.json
expect render-png-written test -s r.png
check render-exr 0 "1 frame" -- "$granary" render conv.granary --step 2 --width 160 \
    --height 120 -o r1.exr --camera cam.json
check render-exr-again 0 "1 frame" -- "$granary" render conv.granary --step 2 --width 160 \
    --height 120 -o r2.exr --camera cam.json
check render-same-view 0 "" -- "$granary" compare r1.exr r2.exr
check render-sequence 0 "3 frames" -- "$granary" render conv.granary --steps 1:3 --width 64 \
    --height 48 --opacity-by velocity -o seq.png
expect render-sequence-frames test -s seq_0001.png -a -s seq_0003.png
check render-type 0 "1 frame" -- "$granary" render conv.granary --color-by type --width 32 \
    --height 24 -o type.png
check render-bad-attribute 2 "no attribute 'speed'" -- "$granary" render conv.granary \
    --color-by speed -o x.png
check render-bad-backend 2 "unknown backend 'embre'" -- "$granary" render conv.granary \
    --backend embre -o x.png
check render-bad-output 2 "write .png or .exr" -- "$granary" render conv.granary -o x.jpg

# render --backend opengl: exact impostors to EXR and PNG; Embree renders the same step from the
# same saved camera, and `granary compare` holds the two to its default thresholds (320 × 240: at
# 160 × 120 the thin belts cover so few pixels that the handful on shared triangle edges, which
# the two may give to either triangle, exceed the 0.5 % allowed). A bad mode is a usage error
# naming the valid ones. Skipped where the backend is compiled out or no headless OpenGL context
# can be made (a tiny probe render says which; under GRANARY_REQUIRE_ALL=1 a failure). Processes
# holding Mesa run without the leak check under the sanitizers (see granary_add_test's LOADS_MESA
# in tests/CMakeLists.txt).
with_mesa() { ASAN_OPTIONS="${ASAN_OPTIONS:-}${ASAN_OPTIONS:+:}detect_leaks=0" "$@"; }
probe=$(with_mesa "$granary" render conv.granary --step 2 --width 8 --height 8 --backend opengl \
    -o gl-probe.png 2>&1)
if [[ $? -ne 0 && ("$probe" == *"is not available"* || "$probe" == *"no headless OpenGL"*) ]]; then
    skip render-opengl "$probe"
else
    check render-opengl-exr 0 "1 frame of 320×240 (opengl" -- with_mesa "$granary" render \
        conv.granary --step 2 --width 320 --height 240 --backend opengl --mode exact -o gl.exr \
        --save-camera gl-cam.json
    check render-opengl-png 0 "1 frame of 320×240 (opengl" -- with_mesa "$granary" render \
        conv.granary --step 2 --width 320 --height 240 --backend opengl --mode exact -o gl.png \
        --camera gl-cam.json
    expect render-opengl-png-written test -s gl.png
    check render-embree-same-camera 0 "1 frame of 320×240 (embree" -- "$granary" render \
        conv.granary --step 2 --width 320 --height 240 --backend embree -o embree.exr \
        --camera gl-cam.json
    check render-opengl-agrees 0 "" -- "$granary" compare embree.exr gl.exr
    check render-opengl-bad-mode 2 "valid: sprite, flat, exact" -- with_mesa "$granary" \
        render conv.granary --backend opengl --mode bogus --width 16 --height 12 -o x.png
    expect render-opengl-bad-mode-no-file test ! -e x.png
fi

echo "$passed passed, $failed failed"
[[ $failed -eq 0 ]]
