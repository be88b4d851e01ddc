#!/usr/bin/env bash
# impasto farm on a real Slurm: a one-node cluster brought up on localhost in a temporary folder (munged,
# slurmctld and slurmd, no systemd), validation on in every task. A clip with sound painted with
# `farm --scheduler slurm --wait` while one task is killed mid-way and requeued; the film has the input's
# frame count, rate and sound, and is the same bytes as `--scheduler local` makes of the same plan; the
# same command again submits only the join; a chunk that fails fails the farm with one line; no sbatch
# is said. Everything it started is shut down by process id, on failure too.
# Usage: farm_slurm_test.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
impasto=$build/impasto
fail() { echo "FAIL: $*" >&2; exit 1; }
no_validation() { if grep -q "vulkan validation" "$@"; then grep -h "vulkan validation" "$@" | head -3; fail "validation messages in $*"; fi; }
if [ "$(id -u)" -ne 0 ]; then echo "farm_slurm: skipped: a Slurm cluster of one's own needs root (SlurmUser=root, munged as munge)"; exit 77; fi
for p in munged slurmctld slurmd sbatch scontrol squeue runuser ffmpeg ffprobe python3; do
    command -v "$p" >/dev/null || fail "$p is not installed (bash tests/install_deps.sh)"
done

tmp=$(mktemp -d /tmp/impasto_farm_slurm.XXXXXX)
chmod 755 "$tmp"  # munged wants its socket's folders open to everyone
cluster=$tmp/cluster
work=$tmp/work
mkdir -p "$cluster/munge" "$cluster/munge_key" "$cluster/state" "$cluster/spool" "$cluster/log" "$work"
export SLURM_CONF=$cluster/slurm.conf IMPASTO_VALIDATION=1

pid_of() { [ -s "$1" ] && cat "$1" || true; }
wait_gone() { local i; for i in $(seq 1 50); do kill -0 "$1" 2>/dev/null || return 0; sleep 0.2; done; return 1; }
shutdown_cluster() {
    local status=$? pid
    set +e
    if [ -f "$SLURM_CONF" ]; then
        scancel --full --user=root >/dev/null 2>&1
        for i in $(seq 1 25); do [ -z "$(squeue -h 2>/dev/null)" ] && break; sleep 0.2; done
        scontrol shutdown >/dev/null 2>&1
        for f in "$cluster/slurmctld.pid" "$cluster/slurmd.pid"; do
            pid=$(pid_of "$f")
            [ -n "$pid" ] && ! wait_gone "$pid" && kill -9 "$pid"
        done
    fi
    pid=$(pid_of "$cluster/munge/munged.pid")
    if [ -n "$pid" ]; then kill "$pid"; wait_gone "$pid" || kill -9 "$pid"; fi
    rm -rf "$tmp"
    exit "$status"
}
trap shutdown_cluster EXIT

echo "== a one-node cluster on localhost"
dd if=/dev/urandom of="$cluster/munge_key/munge.key" bs=1024 count=1 status=none
chown -R munge:munge "$cluster/munge" "$cluster/munge_key"
chmod 700 "$cluster/munge_key" && chmod 400 "$cluster/munge_key/munge.key" && chmod 755 "$cluster/munge"
runuser -u munge -- munged --socket="$cluster/munge/munge.socket" --key-file="$cluster/munge_key/munge.key" \
    --pid-file="$cluster/munge/munged.pid" --log-file="$cluster/munge/munged.log" \
    --seed-file="$cluster/munge/munged.seed" || { cat "$cluster/munge/munged.log"; fail "munged did not start"; }
read -r ctld_port slurmd_port < <(python3 -c 'import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')
cat >"$SLURM_CONF" <<CONF
ClusterName=impastofarm
SlurmctldHost=$(hostname -s)(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
AuthType=auth/munge
AuthInfo=socket=$cluster/munge/munge.socket
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
StateSaveLocation=$cluster/state
SlurmdSpoolDir=$cluster/spool
SlurmctldPidFile=$cluster/slurmctld.pid
SlurmdPidFile=$cluster/slurmd.pid
SlurmctldLogFile=$cluster/log/slurmctld.log
SlurmdLogFile=$cluster/log/slurmd.log
$(slurmd -C | head -1) NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=farm Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -f "$SLURM_CONF" || fail "slurmctld did not start"
slurmd -f "$SLURM_CONF" || fail "slurmd did not start"
for i in $(seq 1 50); do [ "$(sinfo -h -o %T 2>/dev/null)" = idle ] && break; sleep 0.2; done
[ "$(sinfo -h -o %T)" = idle ] || { tail -5 "$cluster/log/"*; fail "the node is not idle: $(sinfo -h -o %T)"; }

echo "== a clip with sound: 32 frames of a known walk at 30 fps"
"$build/tests/impasto_known_motion_clip" /usr/share/doc/opencv-doc/examples/data/fruits.jpg 160x120 32 walk \
    "$tmp/in_%05d.png" >/dev/null
ffmpeg -loglevel error -framerate 30 -i "$tmp/in_%05d.png" -f lavfi -i "sine=frequency=440:duration=1.2" \
    -c:v libx264 -qp 0 -pix_fmt yuv444p -c:a aac -shortest "$tmp/clip.mp4"

echo "== farm --scheduler slurm --wait, one task killed mid-way"
"$impasto" farm "$tmp/clip.mp4" "$tmp/slurm.mp4" --chunks 4 --scheduler slurm --wait --work "$work/slurm" \
    >"$tmp/farm.out" 2>"$tmp/farm.err" &
farm=$!
paint_job=""
for i in $(seq 1 100); do
    paint_job=$(sed -n 's/^paint job: \([0-9]*\).*/\1/p' "$tmp/farm.out")
    [ -n "$paint_job" ] && break
    sleep 0.2
done
[ -n "$paint_job" ] || { cat "$tmp/farm.err"; fail "no paint job id printed"; }
grep -q "^join job: [0-9]" "$tmp/farm.out" || fail "no join job id printed"
# Chunk 1 is killed once it has painted two frames (its frames go to a hidden folder until it is whole).
victim=""
for i in $(seq 1 300); do
    partial=$(ls -d "$work/slurm"/.chunk_001.partial-* 2>/dev/null | head -1 || true)
    if [ -n "$partial" ] && [ "$(ls "$partial" | grep -c '^f_.*\.png$')" -ge 2 ]; then
        task_id=$(scontrol show job "${paint_job}_1" | sed -n 's/^JobId=\([0-9]*\) .*/\1/p')
        for pid in $(scontrol listpids "$task_id" 2>/dev/null | awk 'NR > 1 { print $1 }'); do
            [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = impasto ] && victim=$pid
        done
        [ -n "$victim" ] && break
    fi
    sleep 0.1
done
[ -n "$victim" ] || { cat "$tmp/farm.err"; fail "did not catch chunk 1 mid-way"; }
frames_then=$(ls "$partial" | grep -c '^f_.*\.png$')
kill -9 "$victim"
echo "killed chunk 1's painter (pid $victim) after $frames_then of its frames"
# Slurm holds a requeued job back for two minutes; the test lets it start now.
for i in $(seq 1 100); do
    state=$(scontrol show job "${paint_job}_1" | sed -n 's/.*JobState=\([A-Z_]*\) .*/\1/p' | head -1)
    restarts=$(scontrol show job "${paint_job}_1" | sed -n 's/.*Restarts=\([0-9]*\) .*/\1/p' | head -1)
    [ "$state" = PENDING ] && [ "${restarts:-0}" -ge 1 ] && break
    sleep 0.2
done
[ "${restarts:-0}" -ge 1 ] || fail "chunk 1 was not requeued (state $state, restarts ${restarts:-0})"
scontrol update JobId="${paint_job}_1" StartTime=now
wait "$farm" || { cat "$tmp/farm.err"; tail -3 "$work/slurm/logs/"*; fail "farm --wait exited $?"; }
grep -q "died and was requeued (restart 1)" "$tmp/farm.err" || { cat "$tmp/farm.err"; fail "the farm did not say a task was requeued"; }
grep -q "chunk_001 died (exit 137); requeued" "$work/slurm/logs/paint_${paint_job}_1.log" ||
    { cat "$work/slurm/logs/paint_${paint_job}_1.log"; fail "the task's log does not say it was requeued"; }
grep -q "chunk_001 painted" "$work/slurm/logs/paint_${paint_job}_1.log" || fail "the requeued chunk was not painted"
no_validation "$tmp/farm.err" "$work/slurm/logs/"*
[ -z "$(ls -d "$work/slurm"/.chunk_* 2>/dev/null)" ] || fail "partial chunks are left: $(ls -a "$work/slurm")"
for k in 0 1 2 3; do
    n=$(ls "$work/slurm/chunk_00$k" | wc -l)
    want=$(python3 -c "import json; c = json.load(open('$work/slurm/plan.json'))['chunks'][$k]; print(c['end'] - c['first'])")
    [ "$n" -eq "$want" ] || fail "chunk $k holds $n frames, expected $want"
done

echo "== the film: the input's frame count, rate and sound"
probe() { ffprobe -v error -select_streams "$2" -count_frames -show_entries "stream=$3" -of csv=p=0 "$1"; }
# same_film A B: the same frames, and pictures within what the encoder varies by. The joins are
# byte-identical (`impasto join` to PNG gives the same files every time), but libx264 through OpenCV's
# writer on Debian 12 (libavcodec 5.1.9) does not always give the same stream twice from the same
# frames: two runs' frames differ by 37-46 dB PSNR, where a wrong chunk is ~23 dB.
same_film() {
    [ "$(probe "$1" v:0 nb_read_frames)" = "$(probe "$2" v:0 nb_read_frames)" ] || return 1
    [ "$(probe "$1" a:0 nb_read_frames)" = "$(probe "$2" a:0 nb_read_frames)" ] || return 1
    local p
    p=$(ffmpeg -hide_banner -nostats -i "$1" -i "$2" -lavfi "[0:v][1:v]psnr" -f null - 2>&1 |
        sed -n 's/.*PSNR.* min:\([a-z0-9.]*\).*/\1/p')
    echo "PSNR between $1 and $2, the least of any frame: $p dB"
    [ "$p" = inf ] || awk -v p="$p" 'BEGIN { exit !(p >= 32) }'
}
[ "$(probe "$tmp/slurm.mp4" v:0 nb_read_frames)" = 32 ] || fail "$(probe "$tmp/slurm.mp4" v:0 nb_read_frames) frames, expected 32"
[ "$(probe "$tmp/slurm.mp4" v:0 r_frame_rate)" = 30/1 ] || fail "frame rate $(probe "$tmp/slurm.mp4" v:0 r_frame_rate), expected 30/1"
[ "$(probe "$tmp/slurm.mp4" a:0 codec_type)" = audio ] || fail "the sound is lost"

echo "== --scheduler local: the same plan, the same chunks to the byte, the same film"
"$impasto" farm "$tmp/clip.mp4" "$tmp/local.mp4" --chunks 4 --scheduler local --work "$work/local" 2>"$tmp/local.err" ||
    { cat "$tmp/local.err"; fail "farm --scheduler local"; }
no_validation "$tmp/local.err" "$work/local/logs/"*
cmp "$work/slurm/plan.json" "$work/local/plan.json" >/dev/null ||
    python3 - "$work/slurm/plan.json" "$work/local/plan.json" <<'PY' || fail "the plans differ"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
sys.exit(0 if a["chunks"] == b["chunks"] and a["frames"] == b["frames"] else 1)
PY
for k in 0 1 2 3; do
    diff -r "$work/slurm/chunk_00$k" "$work/local/chunk_00$k" >/dev/null || fail "chunk $k differs between Slurm and local"
done
same_film "$tmp/slurm.mp4" "$tmp/local.mp4" || fail "the films differ between Slurm and local"

echo "== the same command again submits only the join"
"$impasto" farm "$tmp/clip.mp4" "$tmp/slurm.mp4" --chunks 4 --scheduler slurm --wait --work "$work/slurm" \
    >"$tmp/again.out" 2>"$tmp/again.err" || { cat "$tmp/again.err"; fail "the rerun failed"; }
grep -q "^paint job" "$tmp/again.out" && fail "the rerun painted again: $(cat "$tmp/again.out")"
grep -q "4 of the chunks are painted already" "$tmp/again.err" || { cat "$tmp/again.err"; fail "the rerun did not say so"; }
same_film "$tmp/slurm.mp4" "$tmp/local.mp4" || fail "the rejoined film differs"

echo "== a chunk that fails fails the farm, and the rerun paints only it"
broken="$impasto farm $tmp/in_%05d.png $tmp/frames_%05d.png --chunks 4 --scheduler slurm --wait --work $work/frames"
$broken >"$tmp/frames.out" 2>"$tmp/frames.err" || { cat "$tmp/frames.err"; fail "farm of a pattern"; }
[ "$(ls "$tmp"/frames_*.png | wc -l)" -eq 32 ] || fail "the pattern film lacks frames"
# A frame of chunk 3 that can no longer be read (the plan is kept, so only the task reads it).
rm -rf "$work/frames/chunk_003"
mv "$tmp/in_00030.png" "$tmp/in_00030.png.saved"
echo "not a png" >"$tmp/in_00030.png"
set +e
$broken >"$tmp/broken.out" 2>"$tmp/broken.err"
code=$?
set -e
[ "$code" -eq 1 ] || { cat "$tmp/broken.err"; fail "a failed chunk exited $code, expected 1"; }
grep -q "^impasto: chunks failed: chunk 3 (see .*paint_[0-9]*_3.log); run the same farm command again" "$tmp/broken.err" ||
    { cat "$tmp/broken.err"; fail "the failed chunk was not named"; }
grep -q "^paint job: [0-9]* (array of chunks 3)$" "$tmp/broken.out" || { cat "$tmp/broken.out"; fail "not only chunk 3 was painted"; }
mv "$tmp/in_00030.png.saved" "$tmp/in_00030.png"
$broken >"$tmp/fixed.out" 2>"$tmp/fixed.err" || { cat "$tmp/fixed.err"; fail "the rerun after the fix"; }
grep -q "^paint job: [0-9]* (array of chunks 3)$" "$tmp/fixed.out" || { cat "$tmp/fixed.out"; fail "the rerun did not paint only chunk 3"; }
[ "$(ls "$tmp"/frames_*.png | wc -l)" -eq 32 ] || fail "the film after the rerun lacks frames"
no_validation "$tmp/frames.err" "$tmp/fixed.err" "$work/frames/logs/"*

echo "== no sbatch: one line, exit 1"
set +e
PATH=/nonexistent "$impasto" farm "$tmp/clip.mp4" "$tmp/none.mp4" --chunks 2 --scheduler slurm 2>"$tmp/nosbatch.err"
code=$?
set -e
[ "$code" -eq 1 ] && grep -q "^impasto: sbatch is not installed or not on PATH" "$tmp/nosbatch.err" ||
    { cat "$tmp/nosbatch.err"; fail "no sbatch: exit $code"; }

echo "farm slurm: all checks passed"
