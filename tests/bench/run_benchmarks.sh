#!/usr/bin/env bash
# Measures gssrtk against rnx2rtkp on the shared datasets and the simulator's scenario presets and
# prints markdown tables for doc/benchmarks.md (build with ./scripts/setup.sh first).
#
# usage: tests/bench/run_benchmarks.sh [--quick | --full] [--check] [--write-doc] [build-dir]
#   (default)    speed tables (parsing, SPP, RTK, rawlog), then the harness: every implemented
#                `gssrtk solve` mode and rnx2rtkp (forward and -c, same settings) on every shared
#                dataset and scenario preset but static-24h / kinematic-10hz-1h, each evaluated
#                against truth by `gssrtk eval --json`; a scaling series (1k, 10k, 100k epochs)
#   --full       adds the static-24h and kinematic-10hz-1h presets and a 24 h 1 Hz scaling point
#   --quick      only the cases named in tests/bench/floors.txt and the 1k scaling point (CI)
#   --check      exit 1 if a gssrtk mode fails or a floor of tests/bench/floors.txt is not met
#   --write-doc  write the harness section into doc/benchmarks.md between the marker comments
#                <!-- harness:begin --> and <!-- harness:end --> (appended if absent)
# env:   SEED (simulator seed, default 1), GSS_SHARED_DIR (folder holding datasets/)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
quick=0 full=0 check=0 write_doc=0 build=""
for a in "$@"; do
  case "$a" in
    --quick) quick=1 ;;
    --full) full=1 ;;
    --check) check=1 ;;
    --write-doc) write_doc=1 ;;
    -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
    -*) echo "run_benchmarks.sh: unknown option $a (see --help)" >&2; exit 2 ;;
    *) build="$a" ;;
  esac
done
[ $quick -eq 1 ] && [ $full -eq 1 ] && { echo "run_benchmarks.sh: --quick and --full exclude each other" >&2; exit 2; }
build="${build:-$here/build}"
data="${GSS_SHARED_DIR:-$here/../shared}/datasets"
gss="$build/apps/gssrtk/gssrtk"
bench="$build/tests/bench/bench_gnss_io"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
[ -x "$gss" ] && { [ $quick -eq 1 ] || [ -x "$bench" ]; } || { echo "build first: cmake --build $build -j2" >&2; exit 2; }
command -v rnx2rtkp >/dev/null || { echo "rnx2rtkp missing (apt-get install rtklib)" >&2; exit 2; }

# best_of N cmd...: best wall time [s] of N runs, and the peak RSS [MB] of the last one.
best_of() {
  local n=$1; shift; local best=1e9 t rss
  for _ in $(seq "$n"); do
    /usr/bin/time -f "%e %M" -o "$tmp/time" "$@" >/dev/null 2>&1 || true
    read -r t rss < "$tmp/time"
    best=$(awk -v a="$t" -v b="$best" 'BEGIN{print (a<b)?a:b}')
  done
  echo "$best $(awk -v k="$rss" 'BEGIN{printf "%.1f", k/1024}')"
}
conf() {  # conf <navsys mask>: a -k file for b34 (no blanks around '=': b34 ignores such values)
  printf 'pos1-navsys=%s\npos1-ionoopt=brdc\npos1-tropopt=saas\npos1-elmask=15\n' "$1" > "$tmp/k$1.conf"
  echo "$tmp/k$1.conf"
}


# ---- speed tables (issues 2-4): parsing, SPP, RTK, rawlogs ------------------------------------
speed_sections() {
echo "Machine: $(nproc) cores, $(awk '/MemTotal/{printf "%.0f GiB", $2/1048576}' /proc/meminfo); $(date -u +%Y-%m-%d)"
echo
echo "### Observation parsing and SPP throughput (bench_gnss_io, best of 5, file in page cache)"
echo
echo "| file | MB | epochs | plain MB/s | plain epochs/s | CRX MB | CRX encode MB/s | CRX read MB/s (RINEX-equiv.) | CRX epochs/s | SPP read+solve epochs/s |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for pair in "sim-spirent-stuttgart-2023/Rover-dynamic_MO_Spirent.obs:sim-spirent-stuttgart-2023/RINEX_GN_Spirent.23N:sim-spirent-stuttgart-2023/RINEX_EN_Spirent.23L" \
            "static-1m-nagoya-2024/rover.obs:static-1m-nagoya-2024/base.nav"; do
  IFS=: read -r obs nav1 nav2 <<< "$pair"
  navs=("$data/$nav1"); [ -n "${nav2:-}" ] && navs+=("$data/$nav2")
  "$bench" "$data/$obs" "${navs[@]}" > "$tmp/b.txt"
  v() { awk -v k="$1" '$1==k{print $2}' "$tmp/b.txt"; }
  echo "| $obs | $(v size_MB) | $(v epochs) | $(v parse_plain_MBps) | $(v parse_plain_epochsps) | $(v crx_size_MB) | $(v crx_encode_MBps) | $(v parse_crx_MBps_rinex_equivalent) | $(v parse_crx_epochsps) | $(v spp_read_and_solve_epochsps) |"
done

echo
echo "### SPP end to end: \`gssrtk solve --mode spp\` vs \`rnx2rtkp -p 0\` (whole process, best of 3)"
echo
echo "| dataset | systems | epochs | rnx2rtkp s | gssrtk s | speed-up | rnx2rtkp peak MB | gssrtk peak MB |"
echo "|---|---|---|---|---|---|---|---|"
run_spp() {  # run_spp <label> <systems letters> <navsys mask> <obs> <nav...>
  local label=$1 sys=$2 mask=$3 obs=$4; shift 4
  local navargs=() n; for n in "$@"; do navargs+=(--nav "$n"); done
  local ep; ep=$(grep -c '^>' "$obs" || true); [ "$ep" -gt 0 ] || ep=$(awk 'NR>h && /^ [0-9][0-9] [ 0-9][0-9] [ 0-9][0-9]/{c++} /END OF HEADER/{h=NR} END{print c}' "$obs")
  read -r tr mr <<< "$(best_of 3 rnx2rtkp -k "$(conf "$mask")" -p 0 -m 15 -e -o "$tmp/r.pos" "$obs" "$@")"
  read -r tg mg <<< "$(best_of 3 "$gss" solve --mode spp --systems "$sys" --elmask 15 --rover "$obs" "${navargs[@]}" --out "$tmp/g.pos")"
  echo "| $label | $sys | $ep | $tr | $tg | $(awk -v a="$tr" -v b="$tg" 'BEGIN{printf "%.1fx", (b>0)?a/b:0}') | $mr | $mg |"
}
run_spp "Spirent dynamic rover" G 1 "$data/sim-spirent-stuttgart-2023/Rover-dynamic_MO_Spirent.obs" "$data/sim-spirent-stuttgart-2023/RINEX_GN_Spirent.23N"
run_spp "Nagoya rover" G,R,E,C,J 61 "$data/static-1m-nagoya-2024/rover.obs" "$data/static-1m-nagoya-2024/base.nav"
run_spp "Fujisawa kinematic rover" G,E,J 25 "$data/kinematic-5km-fujisawa-2021/SEPT265G.21O" "$data/kinematic-5km-fujisawa-2021/SEPT2650.21P"
run_spp "GEONET 2005 rover" G 1 "$data/static-3km-geonet-2005/07590920.05o" "$data/static-3km-geonet-2005/07590920.05n"

echo
echo "### RTK: \`gssrtk solve --mode forward|fbkf\` vs \`rnx2rtkp -p 2 -f 2 -m 15 -v 3\` (forward | \`-c\`), whole process, best of 3"
echo
echo "| dataset | systems | epochs | rnx2rtkp fwd s | gssrtk fwd s | rnx2rtkp -c s | gssrtk fbkf s | speed-up fwd / comb. | peak MB rnx2rtkp -c / gssrtk fbkf | fix % rnx2rtkp -c / gssrtk fbkf |"
echo "|---|---|---|---|---|---|---|---|---|---|"
qcol() {  # fix rate from the Q column: rnx2rtkp -e rows (calendar time: Q is field 6) and ours (week tow: field 6)
  awk '!/^%/ && NF>=6 {n++; if ($6==1) f++} END{if(n) printf "%.1f", 100*f/n; else print "-"}' "$1"
}
run_rtk() {  # run_rtk <label> <systems> <navsys mask> <rover> <base> <base.xyz> <nav...>
  local label=$1 sys=$2 mask=$3 rover=$4 base=$5 bxyz=$6; shift 6
  local navargs=() n; for n in "$@"; do navargs+=(--nav "$n"); done
  local bx by bz; read -r bx by bz < "$bxyz"
  local k; k=$(conf "$mask")
  local ep; ep=$(grep -c '^>' "$rover" || true)
  [ "$ep" -gt 0 ] || ep=$(awk 'NR>h && /^ [0-9][0-9] [ 0-9][0-9] [ 0-9][0-9]/{c++} /END OF HEADER/{h=NR} END{print c}' "$rover")
  local common=(-k "$k" -p 2 -f 2 -m 15 -v 3 -e -r "$bx" "$by" "$bz")
  read -r trf _ <<< "$(best_of 3 rnx2rtkp "${common[@]}" -o "$tmp/rf.pos" "$rover" "$base" "$@")"
  read -r trc mrc <<< "$(best_of 3 rnx2rtkp "${common[@]}" -c -o "$tmp/rc.pos" "$rover" "$base" "$@")"
  local g=("$gss" solve --rover "$rover" --base "$base" "${navargs[@]}" --base-pos "$bx,$by,$bz" --systems "$sys" --elmask 15 --ratio 3 --freqs 2)
  read -r tgf _ <<< "$(best_of 3 "${g[@]}" --mode forward --out "$tmp/gf.pos")"
  read -r tgc mgc <<< "$(best_of 3 "${g[@]}" --mode fbkf --out "$tmp/gc.pos")"
  echo "| $label | $sys | $ep | $trf | $tgf | $trc | $tgc | $(awk -v a="$trf" -v b="$tgf" -v c="$trc" -v d="$tgc" 'BEGIN{printf "%.1fx / %.1fx", (b>0)?a/b:0, (d>0)?c/d:0}') | $mrc / $mgc | $(qcol "$tmp/rc.pos") / $(qcol "$tmp/gc.pos") |"
}
S=sim-spirent-stuttgart-2023
run_rtk "Spirent dynamic (GPS)" G 1 "$data/$S/Rover-dynamic_MO_Spirent.obs" "$data/$S/Base-static_MO_Spirent.obs" "$data/$S/base.xyz" "$data/$S/RINEX_GN_Spirent.23N"
run_rtk "Nagoya 1 m (G,E,J)" G,E,J 25 "$data/static-1m-nagoya-2024/rover.obs" "$data/static-1m-nagoya-2024/base.obs" "$data/static-1m-nagoya-2024/base.xyz" "$data/static-1m-nagoya-2024/base.nav"
run_rtk "Fujisawa static 5 km (G,E,J)" G,E,J 25 "$data/static-5km-fujisawa-2021/SEPT078M1.21O" "$data/static-5km-fujisawa-2021/3034078M1.21O" "$data/static-5km-fujisawa-2021/base.xyz" "$data/static-5km-fujisawa-2021/SEPT078M.21P"
run_rtk "Fujisawa kinematic 5 km (G,E,J)" G,E,J 25 "$data/kinematic-5km-fujisawa-2021/SEPT265G.21O" "$data/kinematic-5km-fujisawa-2021/3034265G.21O" "$data/kinematic-5km-fujisawa-2021/base.xyz" "$data/kinematic-5km-fujisawa-2021/SEPT2650.21P"

echo
echo "### MRPT rawlogs: conversion and solving from a rawlog vs from RINEX (whole process, best of 3)"
echo
echo "| dataset | RINEX MB (rover+base) | rawlog MB | size ratio | convert s | convert MB/s | spp RINEX s / rawlog s | fbkf RINEX s / rawlog s | fbkf peak MB RINEX / rawlog |"
echo "|---|---|---|---|---|---|---|---|---|"
run_rawlog() {  # run_rawlog <label> <systems> <rover> <base> <base.xyz> <nav...>
  local label=$1 sys=$2 rover=$3 base=$4 bxyz=$5; shift 5
  local navargs=() n; for n in "$@"; do navargs+=(--nav "$n"); done
  local bx by bz; read -r bx by bz < "$bxyz"
  read -r tc _ <<< "$(best_of 3 "$gss" convert --rover "$rover" --base "$base" "${navargs[@]}" --out "$tmp/x.rawlog")"
  local mb_in mb_out
  mb_in=$(awk -v a="$(stat -c %s "$rover")" -v b="$(stat -c %s "$base")" 'BEGIN{printf "%.2f", (a+b)/1e6}')
  mb_out=$(awk -v a="$(stat -c %s "$tmp/x.rawlog")" 'BEGIN{printf "%.2f", a/1e6}')
  local r=(--base-pos "$bx,$by,$bz" --systems "$sys" --elmask 15)
  read -r tsr _ <<< "$(best_of 3 "$gss" solve --mode spp --rover "$rover" "${navargs[@]}" "${r[@]}" --out "$tmp/a.pos")"
  read -r tsl _ <<< "$(best_of 3 "$gss" solve --mode spp --rawlog "$tmp/x.rawlog" "${r[@]}" --out "$tmp/b.pos")"
  read -r tfr mfr <<< "$(best_of 3 "$gss" solve --mode fbkf --rover "$rover" --base "$base" "${navargs[@]}" "${r[@]}" --out "$tmp/c.pos")"
  read -r tfl mfl <<< "$(best_of 3 "$gss" solve --mode fbkf --rawlog "$tmp/x.rawlog" "${r[@]}" --out "$tmp/d.pos")"
  echo "| $label | $mb_in | $mb_out | $(awk -v a="$mb_out" -v b="$mb_in" 'BEGIN{printf "%.2f", a/b}') | $tc | $(awk -v a="$mb_in" -v b="$tc" 'BEGIN{printf "%.1f", (b>0)?a/b:0}') | $tsr / $tsl | $tfr / $tfl | $mfr / $mfl |"
}
run_rawlog "Spirent dynamic" G,E "$data/$S/Rover-dynamic_MO_Spirent.obs" "$data/$S/Base-static_MO_Spirent.obs" "$data/$S/base.xyz" "$data/$S/RINEX_GN_Spirent.23N" "$data/$S/RINEX_EN_Spirent.23L"
run_rawlog "Nagoya 1 m" G,E,J "$data/static-1m-nagoya-2024/rover.obs" "$data/static-1m-nagoya-2024/base.obs" "$data/static-1m-nagoya-2024/base.xyz" "$data/static-1m-nagoya-2024/base.nav"
}

source "$here/tests/bench/harness_lib.sh"
if [ $quick -eq 0 ]; then
  speed_sections
  echo
fi
harness_main
