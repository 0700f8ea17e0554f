#!/usr/bin/env bash
# Side-by-side speed of rosie's perception and the PCL reference pipeline on the same frames, in
# one run, pinned to one core (issue 12: ">= 5x faster than PCL with a 1 cm voxel grid on the
# median frame, the slowest frame's ratio reported too, and the 12-object frame under 2.8 ms").
#
# Usage: skills/benches/pcl/compare.sh [OUT_DIR]      (default OUT_DIR: a new temp dir, printed)
#
# What it does:
#  1. Builds, in release, the binary `rosie` (-p rosie), the example `perceive_timing`
#     (-p rosie-skills; `perceive_cloud` with its defaults, the camera pose from the PCD's
#     VIEWPOINT) and the PCL harness (build.sh, into OUT_DIR/bin). Cargo's target dir is
#     $CARGO_TARGET_DIR, else the workspace's `target/`.
#  2. Writes the frames as PCD with `rosie sim frame --scene S.yaml --seed N --format pcd` into
#     OUT_DIR/frames (the VIEWPOINT is the camera in the robot base as the robot believes it; a
#     frame without one, or with the identity, is refused):
#     - the two frames of skills/benches/perception.rs: `generate: { count: 6|12, seed: 7,
#       clutter: true }`, noise seed 1 (bench-6, bench-12);
#     - the clutter benchmark's layout (LAYOUT and REGION of skills/tests/support/
#       perception_score.rs: a 1.1 m table, head tilt 0.75, no pose variation), SEEDS scenes each
#       of spread (6 objects), clutter (6 and 12 objects) and touching pairs (6 objects), from
#       seed FIRST_SEED on (perception_sweep's 1000), the seed being both the generator's and the
#       simulation's as in `perception_score::render`; seeds whose scene cannot be generated are
#       skipped, as `perception_score::scenes` skips them.
#  3. ROUNDS rounds; in each, every frame in turn, interleaved:
#       taskset -c CPU pcl_pipeline FRAME.pcd OUT.txt --runs RUNS                 (no voxel grid)
#       taskset -c CPU pcl_pipeline FRAME.pcd OUT.txt --runs RUNS --voxel 0.01    (1 cm voxel grid)
#       taskset -c CPU perceive_timing FRAME.pcd --runs RUNS
#     Each prints one JSON line (median of its runs in ms, clusters); they are kept, tagged with
#     tool, frame and round, in OUT_DIR/results.jsonl.
#  4. Prints a Markdown table: per frame the median over rounds of each tool's median, the
#     clusters found, PCL/rosie and PCL-voxel/rosie; then the median frame's ratios, the least
#     favourable frame's, and the 12-object bench frame's rosie time, with the two targets.
#
# Settings (environment): ROUNDS (3), RUNS (20), SEEDS (5), FIRST_SEED (1000), CPU (0).
# Needs: cargo, g++, taskset, jq and libpcl-dev 1.13 (refuses to start without them; it does
# not install anything). Takes a few minutes on a 2-core VM; run nothing else on CPU meanwhile.
set -euo pipefail

ROUNDS=${ROUNDS:-3}
RUNS=${RUNS:-20}
SEEDS=${SEEDS:-5}
FIRST_SEED=${FIRST_SEED:-1000}
CPU=${CPU:-0}

die() { echo "compare.sh: $*" >&2; exit 1; }

for v in ROUNDS RUNS SEEDS FIRST_SEED CPU; do
  [[ ${!v} =~ ^[0-9]+$ ]] || die "$v must be a whole number (got '${!v}')"
done
((ROUNDS > 0 && RUNS > 0 && SEEDS > 0)) || die "ROUNDS, RUNS and SEEDS must be > 0"

missing=()
for tool in cargo g++ taskset jq; do
  command -v "$tool" >/dev/null 2>&1 || missing+=("$tool")
done
if ! pkg-config --exists pcl_segmentation-1.13 2>/dev/null && ! compgen -G '/usr/include/pcl-1.*' >/dev/null; then
  missing+=("libpcl-dev (PCL 1.13 headers)")
fi
((${#missing[@]} == 0)) || die "missing: ${missing[*]}; install them first (nothing is installed for you)"
taskset -c "$CPU" true 2>/dev/null || die "cannot pin to CPU $CPU (taskset -c $CPU failed)"

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
[[ -f $root/Cargo.toml && -f $root/skills/examples/perceive_timing.rs ]] || die "$root is not the rosie workspace"
out=${1:-$(mktemp -d)}
mkdir -p "$out/bin" "$out/frames" "$out/clusters"
out=$(cd "$out" && pwd)
results=$out/results.jsonl
: >"$results"

log() { echo "$*" >&2; }
log "compare.sh: output in $out"

# 1. Build. The executables' paths come from cargo's own messages.
build() {
  (cd "$root" && cargo build --release --message-format=json-render-diagnostics "$@") |
    jq -r 'select(.reason == "compiler-artifact" and .executable != null) | .executable'
}
log "building rosie and perceive_timing (release)..."
rosie=$(build -p rosie --bin rosie | grep '/rosie$' | tail -n 1) || true
timing=$(build -p rosie-skills --example perceive_timing | grep '/perceive_timing$' | tail -n 1) || true
[[ -x ${rosie:-} ]] || die "the build did not produce the rosie binary"
[[ -x ${timing:-} ]] || die "the build did not produce the perceive_timing example"
log "building the PCL harness..."
pcl=$("$here/build.sh" "$out/bin" | tail -n 1)
[[ -x $pcl ]] || die "build.sh did not produce pcl_pipeline"

# 2. Frames. Names in order; objects placed per frame.
frames=()
declare -A placed
write_frame() { # NAME SEED YAML
  local name=$1 seed=$2 yaml=$3 err
  printf '%s' "$yaml" >"$out/frames/$name.yaml"
  if ! err=$("$rosie" sim frame --scene "$out/frames/$name.yaml" --seed "$seed" --format pcd \
      --out "$out/frames" --name "$name" --scale 1 2>&1 >/dev/null); then
    log "  $name: not generated: $err"
    rm -f "$out/frames/$name.yaml"
    return 1
  fi
  local vp
  vp=$(head -c 4096 "$out/frames/$name.pcd" | grep -a -m1 '^VIEWPOINT' || true)
  [[ -n $vp ]] || die "$name.pcd has no VIEWPOINT: perceive_timing needs the camera pose"
  [[ $vp != "VIEWPOINT 0 0 0 1 0 0 0" ]] || die "$name.pcd has the identity VIEWPOINT (no camera pose)"
  frames+=("$name")
}
log "writing frames..."
for n in 6 12; do
  write_frame "bench-$n" 1 "generate: { count: $n, seed: 7, clutter: true }"$'\n' ||
    die "cannot write the bench frame of $n objects"
  placed[bench-$n]=$n
done
layout=$'table: { center: [0.95, 0.0], size: [1.1, 1.2], height: 0.75 }\nrobot: { tilt: 0.75 }\nvariation: { position_radius: 0.0, yaw_deg: 0.0 }\n'
region='[0.55, -0.4, 1.35, 0.4]'
for kind in spread:6:"clutter: false" clutter:6:"clutter: true" clutter:12:"clutter: true" \
    touching:6:"clutter: true, touching: true"; do
  IFS=: read -r label count spec <<<"$kind"
  got=0
  for ((seed = FIRST_SEED; seed < FIRST_SEED + 10 * SEEDS && got < SEEDS; seed++)); do
    name="$label-$count-s$seed"
    if write_frame "$name" "$seed" \
        "${layout}generate: { count: $count, seed: $seed, $spec, region: $region }"$'\n'; then
      placed[$name]=$count
      got=$((got + 1))
    fi
  done
  ((got == SEEDS)) || die "only $got of $SEEDS $label-$count scenes could be generated"
done
log "${#frames[@]} frames"

# Every frame must be readable by both tools before the timing starts.
for f in "${frames[@]}"; do
  "$timing" "$out/frames/$f.pcd" --runs 1 >/dev/null || die "perceive_timing refuses $f.pcd"
  "$pcl" "$out/frames/$f.pcd" "$out/clusters/$f-check.txt" --runs 0 >/dev/null || die "pcl_pipeline refuses $f.pcd"
done

# 3. Timing: rounds x frames x (PCL, PCL + voxel grid, rosie), pinned, interleaved.
json_line() { grep -a '^{' | tail -n 1; }
record() { # TOOL FRAME ROUND  (JSON line on stdin)
  local line
  line=$(json_line) || true
  [[ -n $line ]] || die "$1 printed no JSON line on $2 (round $3)"
  jq -c --arg tool "$1" --arg frame "$2" --argjson round "$3" '. + {tool: $tool, frame: $frame, round: $round}' \
    <<<"$line" >>"$results"
}
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
log "load average before: $load_before"
for ((r = 1; r <= ROUNDS; r++)); do
  log "round $r of $ROUNDS..."
  for f in "${frames[@]}"; do
    pcd=$out/frames/$f.pcd
    taskset -c "$CPU" "$pcl" "$pcd" "$out/clusters/$f-pcl.txt" --runs "$RUNS" | record pcl "$f" "$r"
    taskset -c "$CPU" "$pcl" "$pcd" "$out/clusters/$f-pclv.txt" --runs "$RUNS" --voxel 0.01 | record pclv "$f" "$r"
    taskset -c "$CPU" "$timing" "$pcd" --runs "$RUNS" | record rosie "$f" "$r"
  done
done
load_after=$(cut -d' ' -f1-3 /proc/loadavg)
log "load average after: $load_after"

# 4. The table and the summary.
order=$(printf '%s\n' "${frames[@]}" | jq -R . | jq -s .)
placed_json=$(for f in "${frames[@]}"; do printf '%s %s\n' "$f" "${placed[$f]}"; done |
  jq -R 'split(" ") | {(.[0]): (.[1] | tonumber)}' | jq -s add)
echo
echo "rounds: $ROUNDS, runs per measurement: $RUNS, CPU $CPU; load average before $load_before, after $load_after"
echo "results: $results"
echo
jq -rs --argjson order "$order" --argjson placed "$placed_json" '
  def median: sort | if length % 2 == 1 then .[(length - 1) / 2] else (.[length / 2 - 1] + .[length / 2]) / 2 end;
  def fixed(d): (pow(10; d)) as $p | (. * $p | round) as $n
    | "\($n / $p | floor).\("000\($n % $p)" | .[-d:])";
  def f2: fixed(2);
  def f1: fixed(1);
  def clusters: map(.clusters) | unique | map(tostring) | join("/");
  . as $all
  | [$order[] as $f
     | ($all | map(select(.frame == $f))) as $rows
     | {frame: $f, placed: $placed[$f],
        pcl: ($rows | map(select(.tool == "pcl"))), pclv: ($rows | map(select(.tool == "pclv"))),
        rosie: ($rows | map(select(.tool == "rosie")))}
     | .pcl_ms = (.pcl | map(.median_ms) | median)
     | .pclv_ms = (.pclv | map(.median_ms) | median)
     | .rosie_ms = (.rosie | map(.median_ms) | median)
     | .rosie_range = [(.rosie | map(.median_ms) | min), (.rosie | map(.median_ms) | max)]
     | .ratio = .pcl_ms / .rosie_ms | .ratio_v = .pclv_ms / .rosie_ms] as $t
  | ($t | map(.ratio) | median) as $med
  | ($t | map(.ratio_v) | median) as $medv
  | ($t | min_by(.ratio)) as $worst
  | ($t | min_by(.ratio_v)) as $worstv
  | ($t | map(select(.frame == "bench-12")) | first) as $b12
  | "| frame | objects | PCL, ms | PCL + 1 cm voxel grid, ms | rosie, ms (rounds min-max) | clusters PCL / voxel / rosie | PCL / rosie | PCL voxel / rosie |",
    "|---|---|---|---|---|---|---|---|",
    ($t[] | "| \(.frame) | \(.placed) | \(.pcl_ms | f2) | \(.pclv_ms | f2) | \(.rosie_ms | f2) (\(.rosie_range[0] | f2)-\(.rosie_range[1] | f2)) | \(.pcl | clusters) / \(.pclv | clusters) / \(.rosie | clusters) | \(.ratio | f1)x | \(.ratio_v | f1)x |"),
    "",
    "Median frame (median of the \($t | length) per-frame ratios): PCL / rosie \($med | f1)x, PCL with the 1 cm voxel grid / rosie \($medv | f1)x (target >= 5x: \(if $medv >= 5 then "met" else "NOT met" end)).",
    "Least favourable frame: PCL / rosie \($worst.ratio | f1)x (\($worst.frame)), PCL voxel / rosie \($worstv.ratio_v | f1)x (\($worstv.frame)).",
    "12-object bench frame (bench-12): rosie \($b12.rosie_ms | f2) ms, median of rounds \($b12.rosie | map(.median_ms | f2) | join(" / ")) ms (target < 2.8 ms: \(if $b12.rosie_ms < 2.8 then "met" else "NOT met" end))."
' "$results"
