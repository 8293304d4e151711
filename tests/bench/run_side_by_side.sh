#!/usr/bin/env bash
# Side-by-side benchmark: every `gssrtk solve --mode` and Debian's `rnx2rtkp -c` on the simulator's
# scenario presets (seed 1 unless SEED is set) and on the Spirent drive made hard by the degrader
# (urban-canyon settings), evaluated against the exact truth by tests/bench/bench_eval (the
# gss::io::SolutionEvaluator of `gssrtk demo`). Prints one markdown table.
#
# usage: tests/bench/run_side_by_side.sh [--long] [SCENARIO...]
#        SCENARIO: a preset name (config/scenarios/NAME.ini) or spirent-degraded. Default: every preset
#        but static-24h and kinematic-10hz-1h (added by --long), then spirent-degraded.
# env:   GSSRTK=path/to/gssrtk  BENCH_EVAL=path/to/bench_eval  WORK=/tmp/gss_bench  SEED=1
#        DURATION=S (override every preset's duration)  MODES="spp forward ..." (default: from --help)
#        SHARED=path/to/shared (the datasets, default ../shared next to the repository)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GSSRTK="${GSSRTK:-$root/build/apps/gssrtk/gssrtk}"
BENCH_EVAL="${BENCH_EVAL:-$(dirname "$GSSRTK")/../../tests/bench/bench_eval}"
WORK="${WORK:-/tmp/gss_bench}"
SEED="${SEED:-1}"
SHARED="${SHARED:-$root/../shared}"
spirent="$SHARED/datasets/sim-spirent-stuttgart-2023"

long=0
scenarios=()
for a in "$@"; do
  case "$a" in
    --long) long=1 ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) scenarios+=("$a") ;;
  esac
done
if [ ${#scenarios[@]} -eq 0 ]; then
  for f in "$root"/config/scenarios/*.ini; do
    p="$(basename "$f" .ini)"
    if [ $long -eq 0 ] && { [ "$p" = static-24h ] || [ "$p" = kinematic-10hz-1h ]; }; then continue; fi
    scenarios+=("$p")
  done
  scenarios+=(spirent-degraded)
fi
for tool in "$GSSRTK" "$BENCH_EVAL"; do
  [ -x "$tool" ] || { echo "run_side_by_side.sh: $tool not built (set GSSRTK / BENCH_EVAL)" >&2; exit 2; }
done
if [ -z "${MODES:-}" ]; then
  # "[--mode spp|forward|backward|...]" in the help; modes that say "not yet implemented" are skipped below.
  MODES="$("$GSSRTK" solve --help 2>/dev/null | grep -o -e '--mode [a-z|-]*' | head -1 | cut -d' ' -f2 | tr '|' ' ')"
fi
have_rtklib=0
command -v rnx2rtkp >/dev/null && have_rtklib=1
now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.2f", b - a }'; }

# Prepares $d for scenario $1: rover.obs base.obs truth, nav files, base position, rnx2rtkp conf/nav.
prepare() {
  local s="$1"
  rover="$d/rover.obs" base="$d/base.obs" truth="$d/truth.csv" conf="$d/rnx2rtkp.conf"
  if [ "$s" = spirent-degraded ]; then
    [ -f "$spirent/Rover-dynamic_MO_Spirent.obs" ] || { echo "no Spirent data under $spirent (set SHARED)" >&2; return 1; }
    "$GSSRTK" simulate --degrade "$spirent/Rover-dynamic_MO_Spirent.obs" --truth "$spirent/truth-dynamic.csv" \
      --nav "$spirent/RINEX_GN_Spirent.23N" "$spirent/RINEX_EN_Spirent.23L" --seed "$SEED" \
      --scenario "$root/config/scenarios/urban-canyon.ini" --out-dir "$d" --quiet 2>"$d/simulate.err"
    rover="$d/Rover-dynamic_MO_Spirent.obs" base="$spirent/Base-static_MO_Spirent.obs" truth="$spirent/truth-dynamic.csv"
    navs=("$spirent/RINEX_GN_Spirent.23N" "$spirent/RINEX_EN_Spirent.23L")
    read -r bx by bz < "$spirent/base.xyz"
    # rnx2rtkp 2.4.3 drops these Galileo satellites (SISA 25 m, F/NAV data source 263): give it a copy
    # with SISA 3.12 m and data source 517, signals unchanged (shared/datasets/README.md).
    sed -e 's/^     2\.500000000000D+01/     3.120000000000D+00/' \
        -e 's/^\(.\{23\}\) 2\.630000000000D+02/\1 5.170000000000D+02/' \
        "$spirent/RINEX_EN_Spirent.23L" > "$d/galileo_for_rtklib.23L"
    rtknavs=("$spirent/RINEX_GN_Spirent.23N" "$d/galileo_for_rtklib.23L")
    printf 'pos1-navsys=9\npos1-ionoopt=brdc\npos1-tropopt=saas\npos1-elmask=15\npos2-armode=continuous\n' > "$conf"
  else
    local extra=()
    [ -n "${DURATION:-}" ] && extra+=(--duration "$DURATION")
    "$GSSRTK" simulate --scenario "$root/config/scenarios/$s.ini" --seed "$SEED" --out-dir "$d" --quiet "${extra[@]}"
    read -r bx by bz < "$d/base.xyz"
    navs=("$d"/nav.rnx)
    rtknavs=("${navs[@]}")
  fi
}

skipped=""
"$BENCH_EVAL" --header
for s in "${scenarios[@]}"; do
  d="$WORK/$s"
  mkdir -p "$d"
  if ! prepare "$s"; then
    echo "| $s | (not prepared) | | | | | | | | |"
    continue
  fi
  for m in $MODES; do
    t0="$(now)"
    navargs=()
    for n in "${navs[@]}"; do navargs+=(--nav "$n"); done
    if "$GSSRTK" solve --mode "$m" --rover "$rover" --base "$base" "${navargs[@]}" \
         --base-pos "$bx,$by,$bz" --out "$d/gssrtk-$m.pos" >/dev/null 2>"$d/gssrtk-$m.err"; then
      "$BENCH_EVAL" "$d/gssrtk-$m.pos" "$truth" --scenario "$s" --solver "gssrtk $m" --seconds "$(elapsed "$t0")"
    elif grep -q "not yet implemented" "$d/gssrtk-$m.err"; then
      case " $skipped " in *" $m "*) ;; *) skipped="$skipped $m" ;; esac
    else
      echo "| $s | gssrtk $m | failed: $(head -c 80 "$d/gssrtk-$m.err" | tr '\n|' '  ') | | | | | | | |"
    fi
  done
  if [ $have_rtklib -eq 1 ]; then
    t0="$(now)"
    if rnx2rtkp -k "$conf" -p 2 -f 2 -m 15 -v 3 -e -r "$bx" "$by" "$bz" -c -o "$d/rnx2rtkp.pos" \
         "$rover" "$base" "${rtknavs[@]}" 2>/dev/null && [ -s "$d/rnx2rtkp.pos" ]; then
      "$BENCH_EVAL" "$d/rnx2rtkp.pos" "$truth" --scenario "$s" --solver "rnx2rtkp -c" --seconds "$(elapsed "$t0")"
    else
      echo "| $s | rnx2rtkp -c | failed | | | | | | | |"
    fi
  fi
done
echo
echo "epochs: reference epochs with a solution / reference epochs (1 Hz grid); fix %: Q=1 / reference epochs;"
echo "float: Q=2 epochs only; wrong fixes: fixed epochs > 10 cm (3-D) from truth; time: wall clock of the solver."
[ -n "$skipped" ] && echo "Not yet implemented, skipped: --mode$skipped."
[ $have_rtklib -eq 0 ] && echo "rnx2rtkp not installed: its rows are missing."
exit 0
