#!/usr/bin/env bash
# Side-by-side benchmark on the simulator's scenario presets: simulates each preset (seed 1 unless
# SEED is set), runs Debian's rnx2rtkp (-p 2 -f 2 -m 15 -v 3, combined forward-backward -c) and every
# `gssrtk solve --mode` that the built gssrtk offers besides spp, and prints a markdown table of
# fix rate and RMS against the exact truth.
#
# usage: tests/bench/run_side_by_side.sh [PRESET...]     (default: all presets but the long ones)
# env:   GSSRTK=path/to/gssrtk   SIMULATE="cmd"  (default "$GSSRTK simulate")   WORK=/tmp/gss_bench
#        SEED=1  DURATION=S (override every preset's duration)  MODES="rtk ..." (default: from --help)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GSSRTK="${GSSRTK:-$root/build/apps/gssrtk/gssrtk}"
SIMULATE="${SIMULATE:-$GSSRTK simulate}"
WORK="${WORK:-/tmp/gss_bench}"
SEED="${SEED:-1}"
presets=("$@")
[ ${#presets[@]} -eq 0 ] && presets=(open-sky suburban urban-canyon severe long-baseline-20km)
if [ -z "${MODES:-}" ]; then
  # "[--mode spp|forward|backward|...]" in the help: every mode but spp.
  MODES="$("$GSSRTK" solve --help 2>/dev/null | grep -o -e '--mode [a-z|-]*' | head -1 | cut -d' ' -f2 | tr '|' '\n' \
           | grep -v -e '^spp$' -e '^$' || true)"
fi
eval_py="$here/sim_pos_vs_truth.py"
echo "| scenario / solver | epochs | fix | 3-D RMS m | H RMS m | V RMS m | fixed 3-D RMS m | worst fixed m |"
echo "|---|---|---|---|---|---|---|---|"
for p in "${presets[@]}"; do
  d="$WORK/$p"
  extra=()
  [ -n "${DURATION:-}" ] && extra+=(--duration "$DURATION")
  $SIMULATE --scenario "$root/config/scenarios/$p.ini" --seed "$SEED" --out-dir "$d" --quiet "${extra[@]}"
  read -r bx by bz < "$d/base.xyz"
  navs=("$d"/nav.rnx)
  if command -v rnx2rtkp >/dev/null; then
    rnx2rtkp -k "$d/rnx2rtkp.conf" -p 2 -f 2 -m 15 -v 3 -e -r "$bx" "$by" "$bz" -c -o "$d/rnx2rtkp.pos" \
      "$d/rover.obs" "$d/base.obs" "${navs[@]}" 2>/dev/null
    python3 "$eval_py" "$d/rnx2rtkp.pos" "$d/truth.csv" --markdown "$p / rnx2rtkp -c"
  fi
  for m in $MODES; do
    if "$GSSRTK" solve --mode "$m" --rover "$d/rover.obs" --base "$d/base.obs" --nav "${navs[@]}" \
         --base-pos "$bx,$by,$bz" --out "$d/gssrtk-$m.pos" >/dev/null 2>"$d/gssrtk-$m.err"; then
      python3 "$eval_py" "$d/gssrtk-$m.pos" "$d/truth.csv" --markdown "$p / gssrtk $m"
    else
      echo "| $p / gssrtk $m | failed: $(head -c 80 "$d/gssrtk-$m.err" | tr '\n|' '  ') | | | | | | |"
    fi
  done
done
