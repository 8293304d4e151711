# Accuracy / scaling harness of tests/bench/run_benchmarks.sh (sourced by it; uses its variables
# here, build, data, gss, tmp, quick, full, check, write_doc and its conf()).
#
# Per case: every implemented `gssrtk solve` mode and rnx2rtkp forward and -c with the same
# settings (kinematic, L1+L2, elevation mask 15 deg, ratio 3, continuous AR, same systems, base
# position given), each timed by /usr/bin/time and evaluated by `gssrtk eval --json`; one markdown
# table per case. Then the scaling series. Results go to stdout and to $md (for --write-doc).

floors="${FLOORS:-$here/tests/bench/floors.txt}"  # FLOORS: another floors file (tests of --check)
md="$tmp/harness.md"
results="$tmp/results.tsv"   # case solver status fix avail hrms hp95 vrms vp95 fep fhrms fhp95 fvrms fvp95 wrong s MB
failures="$tmp/failures.txt"
: > "$md"; : > "$results"; : > "$failures"
SEED="${SEED:-1}"
c_extra=()  # per-case solve flags for the gssrtk modes (preset_case: GLONASS AR where rnx2rtkp has gloarmode on)
emit() { tee -a "$md"; }

# Modes the CLI lists ("[--mode spp|forward|...]"); a mode answering "not yet implemented" is skipped.
harness_modes() { "$gss" solve --help 2>/dev/null | grep -o -e '--mode [a-z|-]*' | head -1 | cut -d' ' -f2 | tr '|' ' '; }
skipped=""

# timed OUT.time cmd...: runs cmd with wall time and peak RSS into OUT.time ("s KB"); returns its status.
timed() {
  local out=$1; shift
  local rc=0
  /usr/bin/time -f "%e %M" -o "$out" "$@" || rc=$?
  tail -1 "$out" > "$out.t" && mv "$out.t" "$out"
  return $rc
}

# JSON of `gssrtk eval` -> tab-separated fields of results.tsv (jq, else python3).
json_fields() {
  if command -v jq >/dev/null; then
    jq -r '[.fix_rate_pct, .availability_pct, .all.horizontal.rms_m, .all.horizontal.p95_m, .all.vertical.rms_m,
            .all.vertical.p95_m, .float.epochs, .float.horizontal.rms_m, .float.horizontal.p95_m,
            .float.vertical.rms_m, .float.vertical.p95_m, .wrong_fixes] | @tsv' "$1"
  else
    python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); a,f=d["all"],d["float"]
print("\t".join(str(x) for x in [d["fix_rate_pct"], d["availability_pct"], a["horizontal"]["rms_m"], a["horizontal"]["p95_m"],
  a["vertical"]["rms_m"], a["vertical"]["p95_m"], f["epochs"], f["horizontal"]["rms_m"], f["horizontal"]["p95_m"],
  f["vertical"]["rms_m"], f["vertical"]["p95_m"], d["wrong_fixes"]]))' "$1"
  fi
}

# record CASE SOLVER POS TIMEFILE: evaluates POS against $c_truth and appends a results row.
record() {
  local case=$1 solver=$2 pos=$3 tf=$4 t kb
  read -r t kb < "$tf"
  local mb; mb=$(awk -v k="$kb" 'BEGIN{printf "%.1f", k/1024}')
  if "$gss" eval --sol "$pos" --truth "$c_truth" --json > "$pos.json" 2> "$pos.eval.err"; then
    printf '%s\t%s\tok\t%s\t%s\t%s\n' "$case" "$solver" "$(json_fields "$pos.json")" "$t" "$mb" >> "$results"
  else
    printf '%s\t%s\tno epochs with truth\n' "$case" "$solver" >> "$results"
  fi
}

# run_case CASE: solves with $c_rover $c_base $c_bxyz (array) $c_sys $c_conf $c_truth, navs / rtknavs arrays.
run_case() {  # c_extra: more solve flags for the gssrtk modes but spp (equivalent settings)
  local case=$1 w="$tmp/case-$1" m
  mkdir -p "$w"
  local navargs=() n; for n in "${navs[@]}"; do navargs+=(--nav "$n"); done
  local base_pos="${c_bxyz[0]},${c_bxyz[1]},${c_bxyz[2]}"
  for m in $MODES; do
    local extra=(--ratio 3 --freqs 2 --armode continuous "${c_extra[@]}")
    [ "$m" = spp ] && extra=()
    if timed "$w/$m.time" "$gss" solve --mode "$m" --rover "$c_rover" --base "$c_base" "${navargs[@]}" \
         --base-pos "$base_pos" --systems "$c_sys" --elmask 15 "${extra[@]}" --out "$w/$m.pos" >/dev/null 2>"$w/$m.err"; then
      record "$case" "gssrtk-$m" "$w/$m.pos" "$w/$m.time"
    elif grep -q "not yet implemented" "$w/$m.err"; then
      case " $skipped " in *" $m "*) ;; *) skipped="$skipped $m" ;; esac
    else
      printf '%s\t%s\tfailed: %s\n' "$case" "gssrtk-$m" "$(tail -1 "$w/$m.err" | head -c 100 | tr '\t|' '  ')" >> "$results"
      echo "$case gssrtk-$m failed (see $(tail -1 "$w/$m.err" | head -c 200))" >> "$failures"
    fi
  done
  local common=(-k "$c_conf" -p 2 -f 2 -m 15 -v 3 -e -r "${c_bxyz[@]}")
  local tag opt
  for tag in rnx2rtkp rnx2rtkp-c; do
    opt=(); [ "$tag" = rnx2rtkp-c ] && opt=(-c)
    if timed "$w/$tag.time" rnx2rtkp "${common[@]}" "${opt[@]}" -o "$w/$tag.pos" "$c_rover" "$c_base" "${rtknavs[@]}" \
         >/dev/null 2>&1 && [ -s "$w/$tag.pos" ]; then
      record "$case" "$tag" "$w/$tag.pos" "$w/$tag.time"
    else
      printf '%s\t%s\tfailed\n' "$case" "$tag" >> "$results"
    fi
  done
}


# case_table CASE DESCRIPTION: the markdown table of one case from results.tsv.
case_table() {
  local case=$1 desc=$2
  {
    echo
    echo "#### $case: $desc"
    echo
    echo "| solver | fix % | avail % | H RMS m | H 95% m | V RMS m | V 95% m | float H RMS m | float H 95% m | float V RMS m | float V 95% m | wrong fixes | time s | peak MB | vs | fix pts | H RMS x | V RMS x | time x | MB x |"
    echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    awk -F'\t' -v c="$case" '
      function num(x) { return x + 0 }
      function ratio(a, b) { return (b + 0 > 0 && a != "-") ? sprintf("%.2f", a / b) : "-" }
      function f3(x) { return (x == "" || x == "null") ? "-" : sprintf("%.3f", x) }
      function peer(s) { if (s ~ /^gssrtk-(forward|backward)$/) return "rnx2rtkp"; if (s == "gssrtk-spp") return ""; if (s ~ /^gssrtk-/) return "rnx2rtkp-c"; return "" }
      function label(s) { if (s ~ /^gssrtk-/) return "gssrtk " substr(s, 8); if (s == "rnx2rtkp-c") return "rnx2rtkp -c"; return s }
      $1 == c { n++; s[n] = $2; st[$2] = $3; for (i = 4; i <= NF; i++) v[$2, i] = $i }
      END {
        for (k = 1; k <= n; k++) {
          x = s[k]
          if (st[x] != "ok") { printf "| %s | %s | | | | | | | | | | | | | | | | | | |\n", label(x), st[x]; continue }
          fl = v[x, 10] + 0 > 0
          line = sprintf("| %s | %.1f | %.1f | %s | %s | %s | %s | %s | %s | %s | %s | %d | %.2f | %.1f |", label(x), v[x, 4], v[x, 5],
                 f3(v[x, 6]), f3(v[x, 7]), f3(v[x, 8]), f3(v[x, 9]), fl ? f3(v[x, 11]) : "-", fl ? f3(v[x, 12]) : "-",
                 fl ? f3(v[x, 13]) : "-", fl ? f3(v[x, 14]) : "-", v[x, 15], v[x, 16], v[x, 17])
          p = peer(x)
          if (p != "" && st[p] == "ok")
            line = line sprintf(" %s | %+.1f | %s | %s | %s | %s |", label(p), v[x, 4] - v[p, 4], ratio(v[x, 6], v[p, 6]),
                   ratio(v[x, 8], v[p, 8]), ratio(v[x, 16], v[p, 16]), ratio(v[x, 17], v[p, 17]))
          else line = line " | | | | | |"
          print line
        }
      }' "$results"
  } | emit
}

# ---- cases ------------------------------------------------------------------------------------
# Every case sets c_rover c_base c_bxyz c_sys c_conf c_truth navs rtknavs, then run_case + case_table.
spirent_dir="$data/sim-spirent-stuttgart-2023"
spirent_nav() {  # G+E; rnx2rtkp gets the Galileo nav with SISA / data source patched (datasets README)
  navs=("$spirent_dir/RINEX_GN_Spirent.23N" "$spirent_dir/RINEX_EN_Spirent.23L")
  sed -e 's/^     2\.500000000000D+01/     3.120000000000D+00/' \
      -e 's/^\(.\{23\}\) 2\.630000000000D+02/\1 5.170000000000D+02/' "$spirent_dir/RINEX_EN_Spirent.23L" > "$tmp/galileo_for_rtklib.23L"
  rtknavs=("$spirent_dir/RINEX_GN_Spirent.23N" "$tmp/galileo_for_rtklib.23L")
  c_sys=G,E c_conf=$(conf 9)
}
dataset_case() {  # dataset_case NAME DESCRIPTION: prepared by dataset_setup
  run_case "$1"; case_table "$1" "$2"
}
# A dataset without independent truth: truth = rnx2rtkp -c's fixed epochs (agreement, not accuracy).
truth_from_rtklib() {
  rnx2rtkp -k "$c_conf" -p 2 -f 2 -m 15 -v 3 -e -r "${c_bxyz[@]}" -c -o "$tmp/ref-$1.pos" "$c_rover" "$c_base" "${rtknavs[@]}" >/dev/null 2>&1
  c_truth="$tmp/ref-$1.pos"
}
header_xyz() { awk '/APPROX POSITION XYZ/{print $1, $2, $3; exit}' "$1"; }
# fixed_epochs_to_truth_csv REF.pos OUT.csv: the Q=1 epochs of an rnx2rtkp ECEF .pos (GPST as
# week tow, or yyyy/mm/dd hh:mm:ss with -t) as the simulator's truth CSV gps_week,tow_s,x,y,z (the
# degrader's input).
fixed_epochs_to_truth_csv() {
  awk 'function days(y, m, d,   era, yoe, doy) {  # days since 1970-01-01 (civil calendar)
         y -= (m <= 2); era = int(y / 400); yoe = y - era * 400
         doy = int((153 * (m + (m > 2 ? -3 : 9)) + 2) / 5) + d - 1
         return era * 146097 + yoe * 365 + int(yoe / 4) - int(yoe / 100) + doy - 719468 }
       BEGIN { print "# gps_week,tow_s,x,y,z (fixed epochs of a reference solution)" }
       /^%/ || $6 != 1 { next }
       $1 !~ /\// { printf "%d,%.3f,%s,%s,%s\n", $1, $2, $3, $4, $5; next }
       { split($1, D, "/"); split($2, T, ":")
         g = days(D[1] + 0, D[2] + 0, D[3] + 0) - days(1980, 1, 6)
         printf "%d,%.3f,%s,%s,%s\n", int(g / 7), (g % 7) * 86400 + T[1] * 3600 + T[2] * 60 + T[3], $3, $4, $5 }' "$1" > "$2"
}

run_datasets() {
  local want=$1  # "all" or a space-separated list of case names
  sel() { [ "$want" = all ] || case " $want " in *" $1 "*) return 0 ;; *) return 1 ;; esac; }
  if sel spirent-dynamic; then
    spirent_nav; c_rover="$spirent_dir/Rover-dynamic_MO_Spirent.obs" c_base="$spirent_dir/Base-static_MO_Spirent.obs" c_truth="$spirent_dir/truth-dynamic.csv"
    read -r -a c_bxyz < "$spirent_dir/base.xyz"; dataset_case spirent-dynamic "Spirent drive (G,E), truth 10 Hz CSV"
  fi
  if sel spirent-static-2km; then
    spirent_nav; c_rover="$spirent_dir/Rover-static-2km-east_MO_Spirent.obs" c_base="$spirent_dir/Base-static_MO_Spirent.obs" c_truth="$spirent_dir/truth-static.xyz"
    read -r -a c_bxyz < "$spirent_dir/base.xyz"; dataset_case spirent-static-2km "Spirent static 2 km (G,E), truth point"
  fi
  if sel spirent-degraded; then
    spirent_nav
    "$gss" degrade "$spirent_dir/Rover-dynamic_MO_Spirent.obs" --truth "$spirent_dir/truth-dynamic.csv" --nav "${navs[@]}" --seed "$SEED" \
      --scenario "$here/config/scenarios/urban-canyon.ini" --out-dir "$tmp/degraded" --quiet
    c_rover="$tmp/degraded/Rover-dynamic_MO_Spirent.obs" c_base="$spirent_dir/Base-static_MO_Spirent.obs" c_truth="$spirent_dir/truth-dynamic.csv"
    read -r -a c_bxyz < "$spirent_dir/base.xyz"; dataset_case spirent-degraded "Spirent drive made urban-canyon by \`gssrtk degrade\` (seed $SEED)"
  fi
  local N="$data/static-1m-nagoya-2024" FS="$data/static-5km-fujisawa-2021" FK="$data/kinematic-5km-fujisawa-2021" GE="$data/static-3km-geonet-2005"
  if sel nagoya; then
    navs=("$N/base.nav") rtknavs=("$N/base.nav") c_sys=G,E,J c_conf=$(conf 25)
    c_rover="$N/rover.obs" c_base="$N/base.obs" c_truth="$N/truth.xyz"; read -r -a c_bxyz < "$N/base.xyz"
    dataset_case nagoya "Nagoya 1 m static (G,E,J), truth point"
  fi
  if sel fujisawa-static; then
    navs=("$FS/SEPT078M.21P") rtknavs=("${navs[@]}") c_sys=G,E,J c_conf=$(conf 25)
    c_rover="$FS/SEPT078M1.21O" c_base="$FS/3034078M1.21O" c_truth="$FS/truth.xyz"; read -r -a c_bxyz < "$FS/base.xyz"
    dataset_case fujisawa-static "Fujisawa static 5 km (G,E,J), truth point"
  fi
  if sel fujisawa-kinematic; then
    navs=("$FK/SEPT2650.21P") rtknavs=("${navs[@]}") c_sys=G,E,J c_conf=$(conf 25)
    c_rover="$FK/SEPT265G.21O" c_base="$FK/3034265G.21O"; read -r -a c_bxyz < "$FK/base.xyz"
    truth_from_rtklib fujisawa-kinematic
    dataset_case fujisawa-kinematic "Fujisawa drive 5 km (G,E,J); no truth: reference = rnx2rtkp -c fixed epochs (agreement)"
  fi
  if sel fujisawa-degraded; then
    # Issue 6's real float-heavy case: the drive made urban-canyon by `gssrtk degrade`, against the
    # strongest configuration's fixed epochs on the clean drive: our fbkf G,E,J (100 % fixed; its
    # fixed epochs agree with rnx2rtkp -c's to 0.0 / 0.001 m H / V RMS, but rnx2rtkp -c fixes only
    # 49 of the 356 epochs, too few for a reference).
    navs=("$FK/SEPT2650.21P") rtknavs=("${navs[@]}") c_sys=G,E,J c_conf=$(conf 25)
    c_rover="$FK/SEPT265G.21O" c_base="$FK/3034265G.21O"; read -r -a c_bxyz < "$FK/base.xyz"
    "$gss" solve --mode fbkf --rover "$c_rover" --base "$c_base" --nav "${navs[@]}" --base-pos "${c_bxyz[0]},${c_bxyz[1]},${c_bxyz[2]}" \
      --systems G,E,J --elmask 15 --ratio 3 --freqs 2 --armode continuous --out "$tmp/fujisawa-clean-fbkf.pos" --quiet
    fixed_epochs_to_truth_csv "$tmp/fujisawa-clean-fbkf.pos" "$tmp/fujisawa-reference.csv"
    "$gss" degrade "$FK/SEPT265G.21O" --truth "$tmp/fujisawa-reference.csv" --nav "${navs[@]}" --seed "$SEED" \
      --scenario "$here/config/scenarios/urban-canyon.ini" --out-dir "$tmp/fujisawa-degraded" --quiet
    c_rover="$tmp/fujisawa-degraded/SEPT265G.21O" c_truth="$tmp/fujisawa-reference.csv"
    dataset_case fujisawa-degraded "Fujisawa drive made urban-canyon by \`gssrtk degrade\` (seed $SEED); reference = our fbkf's fixed epochs (G,E,J, 100 %) on the clean drive"
  fi
  if sel geonet-2005; then
    navs=("$GE/07590920.05n") rtknavs=("${navs[@]}") c_sys=G c_conf=$(conf 1)
    c_rover="$GE/07590920.05o" c_base="$GE/30400920.05o"; read -r -a c_bxyz <<< "$(header_xyz "$c_base")"
    truth_from_rtklib geonet-2005
    dataset_case geonet-2005 "GEONET 3 km static 2005 (GPS, 30 s); no truth: reference = rnx2rtkp -c fixed epochs; base = header position"
  fi
}

# preset_case NAME: simulate config/scenarios/NAME.ini (seed $SEED) and run it.
preset_case() {
  local p=$1 d="$tmp/sim-$1"
  "$gss" simulate --scenario "$here/config/scenarios/$p.ini" --seed "$SEED" --out-dir "$d" --quiet
  navs=("$d/nav.rnx") rtknavs=("$d/nav.rnx") c_sys=G,E c_conf="$d/rnx2rtkp.conf"
  c_rover="$d/rover.obs" c_base="$d/base.obs" c_truth="$d/truth.csv"; read -r -a c_bxyz < "$d/base.xyz"
  # the simulator writes pos1-navsys for rnx2rtkp; our --systems says the same
  c_sys=$(awk -F= '/^pos1-navsys=/{m=$2; s=""; if (m%2) s="G"; if (int(m/4)%2) s=s",R"; if (int(m/8)%2) s=s",E"; if (int(m/16)%2) s=s",J"; if (int(m/32)%2) s=s",C"; sub(/^,/, "", s); print s}' "$c_conf")
  # equivalent settings: GLONASS AR where the preset turns rnx2rtkp's gloarmode on
  c_extra=(); grep -q '^pos2-gloarmode=on' "$c_conf" && c_extra=(--set rtk.glonass_ar=on)
  run_case "$p"
  c_extra=()
  case_table "$p" "simulated preset config/scenarios/$p.ini, seed $SEED, $(grep -c '^>' "$c_rover") epochs, systems $c_sys"
}

# ---- scaling ----------------------------------------------------------------------------------
scaling() {
  # --full: the 24 h 1 Hz point is the static-24h case just run (a second 24 h simulation and
  # eight more 24 h solves would add ~7 minutes for the same growth figure).
  local points=("1000:10") ; [ $quick -eq 0 ] && points+=("10000:10" "100000:10")
  {
    echo
    echo "### Scaling: time and peak memory per mode (simulated open-sky, seed $SEED; whole process, one run)"
    echo
    printf '| epochs | rate Hz |'; for m in $MODES_OK; do printf ' gssrtk %s s / MB |' "$m"; done; echo ' rnx2rtkp s / MB | rnx2rtkp -c s / MB |'
    printf '|---|---|'; for m in $MODES_OK rnx2rtkp rnx2rtkp-c; do printf -- '---|'; done; echo
  } | emit
  local pt n rate d m
  for pt in "${points[@]}"; do
    IFS=: read -r n rate <<< "$pt"; d="$tmp/scale-$n"
    "$gss" simulate --scenario "$here/config/scenarios/open-sky.ini" --seed "$SEED" --out-dir "$d" --quiet \
      --rate "$rate" --duration "$(awk -v n="$n" -v r="$rate" 'BEGIN{print (n - 1) / r}')"
    local bx by bz; read -r bx by bz < "$d/base.xyz"
    local row="| $n | $rate |"
    for m in $MODES_OK; do
      local extra=(--ratio 3 --freqs 2 --armode continuous); [ "$m" = spp ] && extra=()
      if timed "$d/$m.time" "$gss" solve --mode "$m" --rover "$d/rover.obs" --base "$d/base.obs" --nav "$d/nav.rnx" \
           --base-pos "$bx,$by,$bz" --systems G,E --elmask 15 "${extra[@]}" --out "$d/$m.pos" >/dev/null 2>"$d/$m.err"; then
        row="$row $(awk '{printf "%.2f / %.0f", $1, $2/1024}' "$d/$m.time") |"
      else
        row="$row failed |"; echo "scaling $n gssrtk-$m failed" >> "$failures"
      fi
    done
    for opt in "" "-c"; do
      if timed "$d/r$opt.time" rnx2rtkp -k "$d/rnx2rtkp.conf" -p 2 -f 2 -m 15 -v 3 -e -r "$bx" "$by" "$bz" $opt \
           -o "$d/r$opt.pos" "$d/rover.obs" "$d/base.obs" "$d/nav.rnx" >/dev/null 2>&1; then
        row="$row $(awk '{printf "%.2f / %.0f", $1, $2/1024}' "$d/r$opt.time") |"
      else row="$row failed |"; fi
    done
    echo "$row" | emit
    rm -rf "$d"
  done
  [ $full -eq 1 ] && scaling_row_of_case static-24h "86400 (static-24h case above)" 1
  return 0
}

# scaling_row_of_case CASE LABEL RATE: a scaling row from the time / peak MB columns of a case already run.
scaling_row_of_case() {
  grep -q "^$1	" "$results" || return 0
  local row="| $2 | $3 |" s
  for s in $(for m in $MODES_OK; do echo "gssrtk-$m"; done) rnx2rtkp rnx2rtkp-c; do
    row="$row $(awk -F'\t' -v c="$1" -v s="$s" '$1 == c && $2 == s { if ($3 == "ok") printf "%.2f / %.0f", $16, $17; else printf "failed"; f = 1 }
                                                  END { if (!f) printf "-" }' "$results") |"
  done
  echo "$row" | emit
}

# ---- floors -----------------------------------------------------------------------------------
# value CASE SOLVER METRIC from results.tsv ("" if missing)
value_of() {
  awk -F'\t' -v c="$1" -v s="$2" -v m="$3" '$1 == c && $2 == s && $3 == "ok" {
    if (m == "fix_pct") print $4; else if (m == "h_rms_m") print $6; else if (m == "v_rms_m") print $8; else if (m == "avail_pct") print $5; else if (m == "wrong_fixes") print $15 }' "$results"
}
check_floors() {
  local c ours metric op f o peer a b ok
  {
    echo
    echo "### Floors (tests/bench/floors.txt, checked by \`--check\`)"
    echo
    echo "| case | rule | ours | peer | limit | result |"
    echo "|---|---|---|---|---|---|"
  } | emit
  while read -r c ours metric op f o peer; do
    case "$c" in ''|'#'*) continue ;; esac
    grep -q "^$c	" "$results" || continue  # case not run in this selection
    a=$(value_of "$c" "$ours" "$metric"); b=$(value_of "$c" "$peer" "$metric")
    if [ -z "$a" ] || [ -z "$b" ]; then
      ok="FAIL (no value)"
    else
      ok=$(awk -v a="$a" -v b="$b" -v f="$f" -v o="$o" -v op="$op" 'BEGIN{l = f * b + o; p = (op == ">=") ? (a >= l - 1e-9) : (a <= l + 1e-9); print p ? "pass" : "FAIL"}')
    fi
    local lim; lim=$([ -n "$b" ] && awk -v b="$b" -v f="$f" -v o="$o" 'BEGIN{printf "%.3f", f * b + o}')
    echo "| $c | $ours $metric $op $f x $peer + $o | $a | $b | $lim | $ok |" | emit
    case "$ok" in pass) ;; *) echo "$c: $ours $metric $op $f x $peer + $o failed: $a vs $b" >> "$failures" ;; esac
  done < "$floors"
}

write_doc_section() {
  local doc="$here/doc/benchmarks.md" begin='<!-- harness:begin -->' end='<!-- harness:end -->'
  { echo "$begin"; cat "$md"; echo "$end"; } > "$tmp/section.md"
  if grep -qF "$begin" "$doc" && grep -qF "$end" "$doc"; then
    awk -v b="$begin" -v e="$end" -v f="$tmp/section.md" '
      $0 == b { while ((getline l < f) > 0) print l; skip = 1; next }
      $0 == e { skip = 0; next }
      !skip' "$doc" > "$tmp/doc.md"
  else
    { cat "$doc"; echo; cat "$tmp/section.md"; } > "$tmp/doc.md"
  fi
  cat "$tmp/doc.md" > "$doc"
  echo "wrote the harness section into $doc" >&2
}

harness_main() {
  local t0; t0=$(date +%s)
  MODES="${MODES:-$(harness_modes)}"
  local set=all; [ $full -eq 1 ] && set=full; [ $quick -eq 1 ] && set=quick
  {
    echo "### Accuracy and cost per case: every \`gssrtk solve\` mode and rnx2rtkp vs truth (\`gssrtk eval\`)"
    echo
    echo "\`tests/bench/run_benchmarks.sh\` ($set set), $(date -u +%Y-%m-%d), commit $(git -C "$here" rev-parse --short HEAD 2>/dev/null || echo unknown)$(git -C "$here" diff --quiet HEAD 2>/dev/null || echo ' with local changes'), $(nproc) cores, load average $(cut -d' ' -f1 /proc/loadavg) at the start. Both sides: kinematic,"
    echo "L1+L2, elevation mask 15 deg, ratio 3, continuous AR, same systems, base position given. fix %: Q=1 /"
    echo "reference epochs; avail %: reference epochs with a solution; H/V: horizontal / vertical error of all"
    echo "epochs and of float (Q=2) epochs only (RMS and 95th percentile, m); wrong fixes: Q=1 > 10 cm 3-D;"
    echo "time / peak MB: whole process (\`/usr/bin/time\`), one run. Ratio columns: ours / the rnx2rtkp run"
    echo "named in 'vs' (forward, backward: rnx2rtkp; fbkf and smoothers: rnx2rtkp -c); fix pts: difference."
  } | emit
  local cases_quick; cases_quick=$(awk '!/^#/ && NF {print $1}' "$floors" | sort -u | tr '\n' ' ')
  local p
  if [ $quick -eq 1 ]; then
    for p in $cases_quick; do
      if [ -f "$here/config/scenarios/$p.ini" ]; then preset_case "$p"; else run_datasets "$p"; fi
    done
  else
    run_datasets all
    for f in "$here"/config/scenarios/*.ini; do
      p=$(basename "$f" .ini)
      if [ $full -eq 0 ] && { [ "$p" = static-24h ] || [ "$p" = kinematic-10hz-1h ]; }; then continue; fi
      preset_case "$p"
    done
  fi
  MODES_OK=""; for p in $MODES; do case " $skipped " in *" $p "*) ;; *) MODES_OK="$MODES_OK $p" ;; esac; done
  [ -n "$skipped" ] && echo -e "\nNot yet implemented, skipped: --mode$skipped." | emit
  scaling
  check_floors
  echo -e "\nHarness wall time: $(( $(date +%s) - t0 )) s; load average $(cut -d' ' -f1-3 /proc/loadavg | tr ' ' '/') (1/5/15 min) at the end." | emit
  [ $write_doc -eq 1 ] && write_doc_section
  if [ -s "$failures" ]; then
    echo "run_benchmarks.sh: problems:" >&2; cat "$failures" >&2
    [ $check -eq 1 ] && exit 1
  fi
  return 0
}
