#!/usr/bin/env bash
# Instructions per unit of every engine bench shape, counted by callgrind, and (given its path)
# the same for BehaviorTree.CPP's reference bench, with the ratios.
#
# Usage: executive/benches/instructions.sh [BTBENCH] [SHAPE...]
#   BTBENCH  BehaviorTree.CPP's reference bench binary (`executive/benches/btcpp/build.sh
#            BTCPP_GIT_DIR OUT_DIR` builds it as OUT_DIR/btbench); its shapes are counted with
#            `btbench cg SHAPE N` beside ours
# Example: executive/benches/instructions.sh /tmp/btcpp/btbench flat load   (from any directory)
#   SHAPE    any of the example's shapes (default: all of them):
#            flat flat-bare deep deep-bare reactive reactive-bare ports ports-bare
#            load load-mixed phase-events phase-read phase-load_str phase-build
# Environment: CG_OUT=DIR keeps the callgrind files there (cg.SHAPE.N, btcpp.SHAPE.N) for
#   `callgrind_annotate`; otherwise they go to a temporary directory that is removed.
#
# For each shape it builds `examples/engine_shapes.rs` (release), runs it under
# `valgrind --tool=callgrind --collect-atstart=no --toggle-collect='*measured_*'` at two N (20 and
# 40 ticks; 100 and 200 for reactive, whole runs of its action; 1 and 2 loads), so only the
# measured function is counted, and prints (Ir(N2) - Ir(N1)) / (units(N2) - units(N1)): the setup
# and the call cancel. Ir(N2) / Ir(N1) is printed too: about N2 / N1 when the count is linear in N.
# Instruction counts do not move with the machine's load (timings on a shared VM do, by a third).
# Times side by side and memory: `engine_shapes time RUNS` and `engine_shapes mem` beside
# `btbench time RUNS` and `btbench mem` (see examples/engine_shapes.rs and BENCHMARKS.md).
set -euo pipefail

root=$(cd "$(dirname "$0")/../.." && pwd)
btbench=""
shapes=()
for a in "$@"; do
  if [[ -f $a && -x $a ]]; then btbench=$a; else shapes+=("$a"); fi
done
[[ ${#shapes[@]} -gt 0 ]] || shapes=(flat flat-bare deep deep-bare reactive reactive-bare ports
  ports-bare load load-mixed phase-events phase-read phase-load_str phase-build)
command -v valgrind >/dev/null || { echo "instructions.sh: valgrind is needed" >&2; exit 2; }

if [[ -n ${CG_OUT:-} ]]; then
  out=$CG_OUT
  mkdir -p "$out"
else
  out=$(mktemp -d)
  trap 'rm -rf "$out"' EXIT
fi

(cd "$root" && cargo build --release -q -p rosie-executive --example engine_shapes)
example="${CARGO_TARGET_DIR:-$root/target}/release/examples/engine_shapes"

# callgrind FILE TOGGLE COMMAND...: runs COMMAND under callgrind into FILE, counting only inside
# the functions TOGGLE names (or where COMMAND's client requests say, for TOGGLE "-"); prints
# "IR UNITS", or nothing when the run gave no count.
callgrind() {
  local file=$1 toggle=$2
  shift 2
  local opts=(--tool=callgrind --collect-atstart=no --callgrind-out-file="$file")
  [[ $toggle == - ]] || opts+=(--toggle-collect="$toggle")
  local said ir units
  said=$(valgrind "${opts[@]}" "$@" 2>/dev/null) || return 0
  ir=$(awk '/^summary:/ { print $2 }' "$file")
  # "... 20000 units (divide Ir by this)" (ours and btbench's ticks), "(divide Ir by 2)" (btbench load)
  units=$(sed -nE 's/.* ([0-9.]+) units.*/\1/p; s/.*divide Ir by ([0-9.]+)\).*/\1/p' <<<"$said" | head -n1)
  [[ -z $ir || -z $units ]] || echo "$ir $units"
}

# per_unit FILE1 FILE2 TOGGLE N1 N2 COMMAND...: runs "COMMAND N1" and "COMMAND N2" under callgrind;
# prints "IR1 IR2 PER_UNIT", PER_UNIT = (IR2 - IR1) / (UNITS2 - UNITS1); fails without a count.
per_unit() {
  local f1=$1 f2=$2 toggle=$3 n1=$4 n2=$5
  shift 5
  local r1 r2
  r1=$(callgrind "$f1" "$toggle" "$@" "$n1")
  r2=$(callgrind "$f2" "$toggle" "$@" "$n2")
  [[ -n $r1 && -n $r2 ]] || { echo "instructions.sh: no count from: $* ($n1, $n2)" >&2; exit 1; }
  awk -v r1="$r1" -v r2="$r2" 'BEGIN {
    split(r1, a, " "); split(r2, b, " ")
    printf "%s %s %.1f\n", a[1], b[1], (b[1] - a[1]) / (b[2] - a[2]) }'
}

# The two N of a shape, ours and BehaviorTree.CPP's (its reactive action runs 101 ticks).
counts() {
  case $1 in
    reactive*) echo "100 200 101 202" ;;
    load* | phase-*) echo "1 2 1 2" ;;
    *) echo "20 40 20 40" ;;
  esac
}

# BehaviorTree.CPP's shape for ours (none for the mixed load and its phases).
btcpp_shape() {
  case $1 in
    flat* | deep* | reactive* | ports*) echo "${1%-bare}" ;;
    load) echo load ;;
    *) echo "" ;;
  esac
}

declare -A btcpp_per=()
printf '%-15s %5s %5s %14s %14s %7s %12s' shape N1 N2 'Ir(N1)' 'Ir(N2)' ratio 'Ir/unit'
[[ -z $btbench ]] || printf ' %13s %7s' 'BT.CPP Ir/u' 'BT/ours'
printf '\n'
toggle='*measured_*'
for shape in "${shapes[@]}"; do
  read -r n1 n2 b1 b2 <<<"$(counts "$shape")"
  ours=$(per_unit "$out/cg.$shape.$n1" "$out/cg.$shape.$n2" "$toggle" "$n1" "$n2" "$example" "$shape")
  read -r ir1 ir2 per <<<"$ours"
  printf '%-15s %5s %5s %14s %14s %7.3f %12s' "$shape" "$n1" "$n2" "$ir1" "$ir2" \
    "$(awk -v a="$ir1" -v b="$ir2" 'BEGIN { print b / a }')" "$per"
  bt=$(btcpp_shape "$shape")
  if [[ -n $btbench && -n $bt ]]; then
    if [[ -z ${btcpp_per[$bt]:-} ]]; then
      theirs=$(per_unit "$out/btcpp.$bt.$b1" "$out/btcpp.$bt.$b2" - "$b1" "$b2" "$btbench" cg "$bt")
      read -r _ _ "btcpp_per[$bt]" <<<"$theirs"
    fi
    bper=${btcpp_per[$bt]}
    printf ' %13s %6.2fx' "$bper" "$(awk -v a="$bper" -v b="$per" 'BEGIN { print a / b }')"
  fi
  printf '\n'
done
