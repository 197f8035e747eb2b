#!/usr/bin/env bash
# An interrupted run keeps what it finished (docs/FORMATS.md, "Output files"):
# a run is stopped by SIGTERM or SIGINT between two output times, and must
# exit 128 + the signal number with one line naming the last complete output
# time, leave that time's files whole (the grid has its rows and values,
# every CSV row its fields, a PNG its chunks), hold no file of a later time
# and no temporary file. Every wait is bounded: nothing here can hang.
#   test_interrupt.sh LAVAFLOW
set -u
LAVAFLOW="$1"
T=$(mktemp -d)
pid=
trap '[ -n "$pid" ] && kill -KILL "$pid" 2>/dev/null; rm -rf "$T"' EXIT
. "$(dirname "$0")/checks.sh"
export LAVAFLOW_VALIDATION=1

# The shared 80 m x 60 m plane (2 m3/s): the first output at 10 s, the second
# at 4000 s, far beyond the signal. Time advances in pieces of end_s / 20 =
# 200 s, so a signal after t = 10 s stops the run at t = 200 s at the latest.
S="$(cd "$(dirname "$0")" && pwd)/data/plane.ini"
LONG="--set run.end_s=4000 --set run.output_times_s=10,4000"

# start NAME ARGS...: runs lavaflow in the background (killed after 120 s
# whatever happens), stderr to $T/NAME.err
start() {
    local name="$1"
    shift
    timeout -s KILL 120 "$LAVAFLOW" run "$S" "$@" 2>"$T/$name.err" &
    pid=$!
}
# wait_for TEST: polls TEST every 0.05 s for at most 60 s while the run lives
wait_for() {
    for _ in $(seq 1200); do
        eval "$1" && return 0
        kill -0 "$pid" 2>/dev/null || return 1
        sleep 0.05
    done
    return 1
}
# finish: waits for the run (bounded by start's timeout), rc in $rc
finish() {
    wait "$pid"
    rc=$?
    pid=
}
# no_debris DIR: nothing but the listed names, no temporary file
only_files() {
    local dir="$1"
    shift
    [ "$(ls -A "$dir" | sort | tr '\n' ' ')" = "$(printf '%s\n' "$@" | sort | tr '\n' ' ')" ]
}
# asc_whole FILE NX NY: the six header lines, then NY rows of NX numbers
asc_whole() {
    awk -v nx="$2" -v ny="$3" '
        NR == 1 { ok = ($1 == "ncols" && $2 == nx) }
        NR == 2 { ok = ok && ($1 == "nrows" && $2 == ny) }
        NR > 6 { rows++; if (NF != nx) ok = 0; for (i = 1; i <= NF; i++) if ($i !~ /^-?[0-9.]+(e[-+]?[0-9]+)?$/) ok = 0 }
        END { exit !(ok && rows == ny) }' "$1"
}
# csv_whole FILE [N]: ends in a newline, and every row has N fields (default:
# as many as the header names)
csv_whole() {
    [ "$(tail -c 1 "$1" | od -An -c | tr -d ' ')" = '\n' ] &&
        awk -F, -v n="${2:-0}" 'NR == 1 && n == 0 { n = NF } NF != n { bad = 1 } END { exit bad || NR < 1 }' "$1"
}

# 1. SIGTERM between the output times 10 s and 4000 s
start a $LONG --out "$T/a" --quiet
if wait_for "[ -e $T/a/stats.csv ]"; then kill -TERM "$pid"; else echo "FAILED: the first output time never appeared"; fail=1; fi
finish
check "SIGTERM: exit status 143" "[ $rc -eq 143 ]"
check "SIGTERM: one line on stderr" "[ \$(wc -l < $T/a.err) -eq 1 ]"
check "SIGTERM: the line names the signal and the last complete time" \
    "grep -qE '^lavaflow: interrupted by SIGTERM at t = [0-9.]+ s; outputs up to t = 10 s are complete in $T/a\$' $T/a.err"
check "SIGTERM: only the first output time's files, no temporary file" \
    "only_files $T/a stats.csv thickness_10.asc particles_10.csv"
check "SIGTERM: thickness_10.asc is 80 x 60 numbers" "asc_whole $T/a/thickness_10.asc 80 60"
check "SIGTERM: stats.csv is the header and one whole row, for t = 10 s" \
    "csv_whole $T/a/stats.csv && [ \$(wc -l < $T/a/stats.csv) -eq 2 ] && awk -F, 'NR == 2 { exit !(\$1 == 10) }' $T/a/stats.csv"
check "SIGTERM: particles_10.csv has every particle of stats.csv, whole" \
    "csv_whole $T/a/particles_10.csv 9 && [ \$((\$(wc -l < $T/a/particles_10.csv) - 1)) -eq \$(awk -F, 'NR == 2 { print \$3 }' $T/a/stats.csv) ]"
check "SIGTERM: the lava of particles_10.csv is in thickness_10.asc (1 m cells)" \
    "awk -v v=\$(awk -F, 'NR > 1 { s += \$3 } END { print s }' $T/a/particles_10.csv) 'NR > 6 { for (i = 1; i <= NF; i++) s += \$i } END { exit !(v > 1 && s > 0.8 * v && s < 1.2 * v) }' $T/a/thickness_10.asc"

# 2. SIGINT before the first output time: DIR, which the run created, is gone
start b --set run.end_s=4000 --set run.output_times_s=1000,4000 --out "$T/b/c"
if wait_for "grep -q ' on ' $T/b.err"; then kill -INT "$pid"; else echo "FAILED: run b never started"; fail=1; fi
finish
check "SIGINT: exit status 130" "[ $rc -eq 130 ]"
check "SIGINT: the line says no output time was reached" \
    "tail -n 1 $T/b.err | grep -qE '^lavaflow: interrupted by SIGINT at t = [0-9.]+ s; no output time reached \\(the first is t = 1000 s\\), none written to $T/b/c\$'"
check "SIGINT: the directories it created are removed" "[ ! -e $T/b ]"

# 3. SIGTERM with thermal, solidify and --frames into another directory: the
# grids of the first time and the frames so far are whole
TH="--set effects.thermal=on --set effects.solidify=on --set lava.viscosity_model=exponential --set thermal.solidus_k=1405 --set thermal.convection_wm2k=200"
start c $LONG $TH --out "$T/c" --quiet --frames "$T/cf" --frame-every 5 --size 32x24
if wait_for "[ -e $T/c/stats.csv ] && [ -e $T/cf/frame_00003.png ]"; then kill -TERM "$pid"; else echo "FAILED: run c never reached its first output"; fail=1; fi
finish
check "frames: exit status 143" "[ $rc -eq 143 ]"
check "frames: the line names the last complete time and the frames" \
    "[ \$(wc -l < $T/c.err) -eq 1 ] && grep -qE '^lavaflow: interrupted by SIGTERM at t = [0-9.]+ s; outputs up to t = 10 s are complete in $T/c; [0-9]+ frames in $T/cf\$' $T/c.err"
check "frames: the thermal grids of t = 10 s, no temporary file" \
    "only_files $T/c stats.csv thickness_10.asc particles_10.csv temperature_10.asc deposit_10.asc"
for f in thickness_10.asc temperature_10.asc deposit_10.asc; do
    check "frames: $f is 80 x 60 numbers" "asc_whole $T/c/$f 80 60"
done
n=$(sed -n 's/.*; \([0-9]*\) frames in .*/\1/p' "$T/c.err")
check "frames: as many frames as the line says, numbered from 0, no temporary file" \
    "[ -n \"$n\" ] && [ \"$n\" -ge 4 ] && only_files $T/cf \$(for k in \$(seq 0 \$(($n - 1))); do printf 'frame_%05d.png ' \$k; done)"
command -v python3 >/dev/null && check "frames: every frame decodes as a 32 x 24 RGB PNG" "python3 -c 'import sys, zlib, struct
for p in sys.argv[1:]:
    d = open(p, \"rb\").read(); assert d[:8] == b\"\\x89PNG\\r\\n\\x1a\\n\"; i = 8; z = b\"\"; end = False
    while i < len(d):
        n, t = struct.unpack(\">I4s\", d[i:i + 8]); z += d[i + 8:i + 8 + n] if t == b\"IDAT\" else b\"\"; end = t == b\"IEND\"; i += 12 + n
    assert end and len(zlib.decompress(z)) == 24 * (1 + 32 * 3)' $T/cf/*.png"
checks_done
