#!/usr/bin/env bash
# tools/slurm/ on a real one-node Slurm cluster started here, as root: munged
# with a generated key, slurmctld and slurmd with a generated slurm.conf
# (proctrack/linuxproc, task/none, select/cons_tres, two CPUs, ports of their
# own), every socket, key, pid file, state, spool and log in a temporary
# directory. An 8-member ensemble of the V channel runs as a 4-task array, two
# tasks at a time:
#  - task 2 dies in the middle of its second member: its lavaflow is killed
#    with SIGKILL (as on a lost node) once the first member is complete and
#    the process has spent 0.5 s of CPU on the second, still incomplete;
#    the other tasks complete, and the merge job that follows the array
#    builds maps from the 7 complete members and says so: its line names a
#    partial map of 7 of the 8 requested, member 5 incomplete, and so does
#    maps.txt;
#  - task 2 submitted again skips its complete member (its member.csv,
#    wall time included, is unchanged) and runs the other;
#  - the merge then gives every map and maps.txt byte-identical to those of
#    the same ensemble run in one process.
# Every wait is bounded. The daemons are stopped through their pid files when
# the test ends, failed or not. Not root, or slurm-wlm or munge missing: a
# failure naming the reason, never a skip.
#   test_slurm.sh LAVAFLOW TOOLS_SLURM_DIR
set -u
LAVAFLOW=$(realpath "$1")
SLURM_TOOLS=$(realpath "$2")
. "$(dirname "$0")/checks.sh"
die() { echo "FAILED: $*"; exit 1; }

[ "$(id -u)" = 0 ] || die "test_slurm starts munged, slurmctld and slurmd and needs root (uid $(id -u))"
for p in munged mungekey slurmctld slurmd slurmstepd sbatch squeue scontrol sinfo; do
    command -v "$p" >/dev/null || PATH=$PATH:/usr/sbin command -v "$p" >/dev/null ||
        die "no $p: install the Debian packages slurm-wlm and munge (tools/setup.sh does)"
done
export PATH=$PATH:/usr/sbin

T=$(mktemp -d "${TMPDIR:-/tmp}/lf-slurm.XXXXXX")
chmod 700 "$T"
stop_daemons() {
    # jobs first (a daemon stopped under a running job would leave its step)
    if [ -s "$T/slurmctld.pid" ] && [ -n "${SLURM_CONF:-}" ]; then
        timeout 10 scancel --full --user=root 2>/dev/null
        for _ in $(seq 50); do
            [ -z "$(timeout 5 squeue -h -o %i 2>/dev/null)" ] && break
            sleep 0.2
        done
    fi
    local f pid
    for f in slurmd slurmctld munged; do
        pid=$(cat "$T/$f.pid" 2>/dev/null) || continue
        [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null || continue
        kill -TERM "$pid"
        for _ in $(seq 100); do
            kill -0 "$pid" 2>/dev/null || break
            sleep 0.1
        done
        kill -0 "$pid" 2>/dev/null && { echo "$f (pid $pid) did not stop on SIGTERM: SIGKILL"; kill -KILL "$pid"; }
    done
}
cleanup() {
    stop_daemons
    if [ "$fail" != 0 ]; then
        local f
        for f in "$T"/*.log "$T/ens/slurm"/*.out; do
            [ -f "$f" ] && { echo "--- $f (last 15 lines)"; tail -n 15 "$f"; }
        done
    fi
    rm -rf "$T"
}
trap cleanup EXIT
trap 'exit 1' INT TERM HUP

# munged: its own key, socket, pid, seed and log
mungekey --create --keyfile="$T/munge.key" 2>"$T/mungekey.log" ||
    dd if=/dev/urandom of="$T/munge.key" bs=1024 count=1 2>/dev/null || die "cannot make a munge key"
chmod 400 "$T/munge.key"
munged --force --key-file="$T/munge.key" --socket="$T/munge.sock" --pid-file="$T/munged.pid" \
    --seed-file="$T/munge.seed" --log-file="$T/munged.log" 2>>"$T/munged.log" ||
    { fail=1; die "munged did not start: $(tail -n 1 "$T/munged.log")"; }
ok=
for _ in $(seq 100); do
    munge -S "$T/munge.sock" -n 2>/dev/null | unmunge -S "$T/munge.sock" >/dev/null 2>&1 && { ok=1; break; }
    sleep 0.1
done
[ -n "$ok" ] || { fail=1; die "munged: no credential round trip through $T/munge.sock in 10 s"; }

# ports of our own: two free ones from the kernel
read -r ctld_port slurmd_port < <(python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')
mkdir -p "$T/state" "$T/spool"
cat >"$T/slurm.conf" <<EOF
ClusterName=lftest
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$T/munge.sock
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
SwitchType=switch/none
MpiDefault=none
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SlurmdParameters=config_overrides
ReturnToService=2
MinJobAge=600
KillWait=5
NodeName=lfnode NodeAddr=127.0.0.1 NodeHostname=localhost CPUs=2 State=UNKNOWN
PartitionName=lftest Nodes=lfnode Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$T/slurm.conf
slurmctld -f "$SLURM_CONF" 2>>"$T/slurmctld.log" || { fail=1; die "slurmctld did not start: $(tail -n 1 "$T/slurmctld.log")"; }
slurmd -f "$SLURM_CONF" -N lfnode 2>>"$T/slurmd.log" || { fail=1; die "slurmd did not start: $(tail -n 1 "$T/slurmd.log")"; }
state=
for _ in $(seq 300); do
    state=$(timeout 5 sinfo -h -n lfnode -o %T 2>/dev/null)
    [ "$state" = idle ] && break
    sleep 0.2
done
[ "$state" = idle ] || { fail=1; die "the node is '$state', not idle, 60 s after slurmd started"; }
echo "ok: slurmctld and slurmd up (ports $ctld_port, $slurmd_port), node lfnode idle with $(sinfo -h -o %c) CPUs"

# The scene: test_ensemble's V channel, 8 members
cp "$(dirname "$0")/data/channel.asc" "$T/channel.asc"
sed -e 's/^end_s = 120/end_s = 300/' -e 's/^output_times_s = 120/output_times_s = 300/' -e 's/^members = 20/members = 8/' -e 's/^seed = 7/seed = 11/' "$(dirname "$0")/data/channel_ensemble.ini" >"$T/ens.ini"
export LAVAFLOW_VALIDATION=1

# Waits (at most $2 s) until none of the jobs $1 is in the queue; the most
# jobs seen running at once in max_running.
max_running=0
wait_jobs() {
    local t0=$SECONDS q n
    while [ $((SECONDS - t0)) -lt "$2" ]; do
        q=$(timeout 10 squeue -h -j "$1" -o %T 2>/dev/null) || { sleep 0.5; continue; }
        [ -z "$q" ] && return 0
        n=$(grep -c RUNNING <<<"$q")
        [ "$n" -gt "$max_running" ] && max_running=$n
        sleep 0.2
    done
    echo "jobs $1 still queued after $2 s: $(squeue -h -j "$1" -o '%i %T %R' | tr '\n' ';')"
    return 1
}
# The state and exit code of job $1 ("COMPLETED 0:0").
job_state() {
    timeout 10 scontrol -o show job "$1" 2>/dev/null |
        sed -n 's/.*JobState=\([A-Z_]*\).* ExitCode=\([0-9:]*\).*/\1 \2/p' | head -n 1
}

# Array 1: task 2 (members 4 and 5: chunk 2 of 4 of 8 members) dies in the
# middle of member 5. Its LAVAFLOW starts the chunk, waits for member 4's
# marker, then for the process's CPU time (utime + stime of /proc/PID/stat,
# all its threads) to grow by 0.5 s while member 5 has no marker, and kills
# it with SIGKILL, then itself; killed.txt records what it saw.
cat >"$T/dying.sh" <<EOF
#!/usr/bin/env bash
if [ "\$SLURM_ARRAY_TASK_ID" != 2 ]; then exec "$LAVAFLOW" "\$@"; fi
"$LAVAFLOW" "\$@" &
pid=\$!
cpu() { awk '{ print \$14 + \$15 }' /proc/\$pid/stat 2>/dev/null || echo -1; }
for _ in \$(seq 1200); do [ -f "$T/ens/members/0004/member.csv" ] && break; sleep 0.1; done
t0=\$(cpu) hz=\$(getconf CLK_TCK)
for _ in \$(seq 1200); do
    [ -f "$T/ens/members/0005/member.csv" ] && break
    [ "\$(cpu)" -ge \$((t0 + hz / 2)) ] && break
    sleep 0.02
done
t1=\$(cpu)
state=incomplete
[ -f "$T/ens/members/0005/member.csv" ] && state=complete
kill -KILL \$pid
echo "member4 \$([ -f "$T/ens/members/0004/member.csv" ] && echo complete) member5 \$state cpu_s \$(awk -v a=\$t0 -v b=\$t1 -v hz=\$hz 'BEGIN { printf "%.2f", (b - a) / hz }')" >"$T/killed.txt"
wait \$pid
kill -KILL \$\$
EOF
chmod +x "$T/dying.sh"
cd "$T"
ids=$(LAVAFLOW="$T/dying.sh" timeout 30 "$SLURM_TOOLS/submit.sh" --chunks 4 --parallel 2 ens.ini ens)
rc=$?
read -r array merge <<<"$ids"
check "submit.sh: an array and a merge job (rc $rc, ids '$ids')" '[ $rc = 0 ] && [ -n "$array" ] && [ -n "$merge" ]'
wait_jobs "$array,$merge" 240 || fail=1
check "at most two tasks ran at once (--parallel 2, 2 CPUs): saw $max_running" '[ "$max_running" -le 2 ]'
for k in 0 1 3; do
    s=$(job_state "${array}_$k")
    check "array 1 task $k: $s" '[ "$s" = "COMPLETED 0:0" ]'
done
s=$(job_state "${array}_2")
check "array 1 task 2 died: $s" '[ "${s%% *}" = FAILED ]'
s=$(job_state "$merge")
check "the merge after array 1 ran: $s" '[ "$s" = "COMPLETED 0:0" ]'
check "task 2 was killed in member 5: member 4 complete, member 5 not, after CPU on it ($(cat killed.txt 2>/dev/null))" \
    'grep -q "^member4 complete member5 incomplete cpu_s" killed.txt && awk "{ exit !(\$6 >= 0.5) }" killed.txt && [ -f ens/members/0004/member.csv ] && [ ! -e ens/members/0005/member.csv ]'
check "the merge says it holds 7 of the 8 members, 5 missing (log: $(tail -n 1 ens/slurm/merge-"$merge".out))" \
    'grep -q "merged 7 members into ens: a partial map, 7 of the 8 requested (incomplete: 5)" ens/slurm/merge-"$merge".out && [ "$(tail -n +2 ens/members.csv | wc -l)" = 7 ]'
check "maps.txt records the partial merge: members_merged 7, members_requested 8, incomplete 5" \
    'grep -qx "members_merged 7" ens/maps.txt && grep -qx "members_requested 8" ens/maps.txt && grep -qx "incomplete 5" ens/maps.txt'
cp ens/members/0004/member.csv m4.csv

# Task 2 again, then the merge
ids=$(timeout 30 env LAVAFLOW="$LAVAFLOW" "$SLURM_TOOLS/submit.sh" --chunks 4 --tasks 2 ens.ini ens)
rc=$?
read -r array2 merge2 <<<"$ids"
check "submit.sh --tasks 2 (rc $rc, ids '$ids')" '[ $rc = 0 ] && [ -n "$array2" ] && [ -n "$merge2" ]'
wait_jobs "$array2,$merge2" 240 || fail=1
s=$(job_state "${array2}_2")
check "task 2 again: $s" '[ "$s" = "COMPLETED 0:0" ]'
check "task 2 again skipped member 4 and ran member 5 ($(grep "members 2/2" ens/slurm/task-"${array2}"_2.out))" \
    'grep -q "members 2/2 done (1 resumed)" ens/slurm/task-"${array2}"_2.out && cmp -s m4.csv ens/members/0004/member.csv'
s=$(job_state "$merge2")
check "the second merge: $s, 8 members, no longer partial" \
    '[ "$s" = "COMPLETED 0:0" ] && grep -qx "lavaflow: merged 8 members into ens" ens/slurm/merge-"$merge2".out && grep -qx "members_merged 8" ens/maps.txt && ! grep -q incomplete ens/maps.txt'
check "no Vulkan validation message in any task" '! grep -l "validation message" ens/slurm/*.out'

# The same ensemble in one process
timeout -s KILL 120 "$LAVAFLOW" ensemble ens.ini --out one --quiet
rc=$?
check "the single-process ensemble (rc $rc)" '[ $rc = 0 ]'
check "Slurm's merged maps and maps.txt byte-identical to the single-process ones" \
    '(for f in probability.asc probability_stderr.asc arrival_p50.asc maps.txt; do cmp "ens/$f" "one/$f" || exit 1; done)'
check "members.csv equal but for the wall time" 'cmp -s <(cut -d, -f1-11 ens/members.csv) <(cut -d, -f1-11 one/members.csv)'
check "some cells have a probability strictly between 0 and 1" \
    '[ "$(tail -n +7 one/probability.asc | tr " " "\n" | grep -cvE "^(0|1|-9999)?$")" -gt 0 ]'
cd /
checks_done
