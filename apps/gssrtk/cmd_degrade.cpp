// gssrtk degrade: the degrader's own subcommand. Parsing and running are shared with
// `gssrtk simulate --degrade` (cmd_simulate.cpp); this file holds the help and faults.json.
#include "cmd_degrade.h"

#include <cstdio>
#include <fstream>
#include <map>
#include <stdexcept>

#include "cli_args.h"
#include "cmd_simulate.h"
#include "gss/gnss/line_reader.h"
#include "json_writer.h"

namespace gss::app {

namespace {

/** Splits a CSV line at commas (faults.csv has no quoted fields). */
std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> f(1);
  for (const char c : line) {
    if (c == ',') f.emplace_back();
    else if (c != '\r') f.back() += c;
  }
  return f;
}

/** Fault rows `gps_week,tow_s,receiver,sat,signal,kind,value,lli` of faults.csv into `faults`,
 *  counting each kind into `counts`. */
void writeFaults(JsonWriter& json, const std::string& faultsCsv, std::map<std::string, std::size_t>& counts) {
  gnss::FileLineReader in(faultsCsv);
  std::string line;
  json.beginArray("faults");
  while (in.getLine(line)) {
    if (line.empty() || line[0] == '#' || line.rfind("gps_week", 0) == 0) continue;
    const std::vector<std::string> f = splitCsv(line);
    if (f.size() != 8) continue;  // our own file: never happens, but a short line must not crash
    ++counts[f[5]];
    json.beginObject()
        .numberText("gps_week", f[0])
        .numberText("tow_s", f[1])
        .value("receiver", f[2])
        .value("sat", f[3])
        .value("signal", f[4])
        .value("kind", f[5])
        .numberText("value", f[6])
        .value("lli", f[7] == "1")
        .endObject();
  }
  json.endArray();
}

}  // namespace

void writeDegradeManifest(const std::string& jsonPath, const DegradeManifest& m, const sim::ScenarioConfig& cfg) {
  JsonWriter json;
  json.beginObject().value("format", "gssrtk-degrade-manifest-1");
  json.beginObject("input").value("rover_obs", m.roverIn).value("truth_csv", m.truthCsv);
  json.beginArray("nav");
  for (const std::string& n : m.nav) json.value(nullptr, n);
  json.endArray().value("scenario", m.scenario).endObject();
  json.beginObject("output").value("rover_obs", m.roverOut).value("faults_csv", m.faultsCsv).endObject();
  json.value("seed", static_cast<long long>(m.seed));
  json.beginObject("settings");  // the keys the degrader read (std::map: sorted, so deterministic)
  for (const auto& [key, entry] : cfg.entries())
    if (entry.used) json.value(key.c_str(), entry.value);
  json.endObject();
  const sim::DegraderStats& s = m.stats;
  json.beginObject("stats")
      .value("epochs_in", s.epochsIn)
      .value("epochs_out", s.epochsOut)
      .value("epochs_without_truth", s.epochsWithoutTruth)
      .value("canyon_epochs", s.canyonEpochs)
      .value("median_sats_in", s.medianSatsIn, 1)
      .value("median_sats_out", s.medianSatsOut, 1)
      .value("median_sats_out_canyon", s.medianSatsOutCanyon, 1)
      .endObject();
  std::map<std::string, std::size_t> counts;
  writeFaults(json, m.faultsCsv, counts);
  json.beginObject("counts");
  for (const auto& [kind, n] : counts) json.value(kind.c_str(), n);
  json.endObject().endObject();

  std::ofstream out(jsonPath, std::ios::binary | std::ios::trunc);
  out << json.str();
  if (!out.flush()) throw std::runtime_error("cannot write " + jsonPath);
}

void printDegradeHelp() {
  std::printf(
      "usage: gssrtk degrade ROVER.obs --truth T.csv --nav NAV... --scenario FILE.ini --out-dir DIR [options]\n"
      "\n"
      "Makes a real rover recording hard, epoch by epoch, along its known trajectory: urban-canyon\n"
      "masking and satellite limits, NLOS delays, multipath, losses of lock, cycle slips with and\n"
      "without LLI, code outliers, outages (the [canyon], [errors], [faults], [outages] sections of\n"
      "config/scenarios/*.ini; doc/simulator.md). Same implementation as 'gssrtk simulate --degrade'.\n"
      "Deterministic: the same inputs and --seed give the same bytes.\n"
      "\n"
      "Writes into DIR: the degraded ROVER.obs (same name, uncompressed), faults.csv (one line per\n"
      "injected fault: gps_week,tow_s,receiver,sat,signal,kind,value,lli) and faults.json (manifest:\n"
      "inputs, settings read, seed, statistics, counts per kind and every fault). For evaluation only:\n"
      "solvers must never read them.\n"
      "\n"
      "Options:\n"
      "  ROVER.obs | --rover ROVER.obs   the real rover recording (RINEX 2/3, Hatanaka, .gz)\n"
      "  --truth CSV       rover truth gps_week,tow_s,x,y,z (epochs without truth pass unchanged)\n"
      "  --nav FILE...     RINEX nav file(s): satellite directions for masking\n"
      "  --scenario FILE   scenario INI giving the degradation settings (e.g. urban-canyon.ini)\n"
      "  --out-dir DIR     output folder (created)\n"
      "  --seed K          random seed (overrides scenario.seed)\n"
      "  --set SEC.KEY=V   override any scenario key (repeatable)\n"
      "  --quiet           no summary\n"
      "\n"
      "Exit codes: 0 ok, 2 usage, 3 input error, 1 output error.\n"
      "\n"
      "Example:\n"
      "  gssrtk degrade Rover-dynamic_MO_Spirent.obs --truth truth-dynamic.csv \\\n"
      "      --nav RINEX_GN_Spirent.23N RINEX_EN_Spirent.23L --scenario config/scenarios/urban-canyon.ini \\\n"
      "      --out-dir /tmp/deg --seed 7\n");
}

int runDegradeCommand(const std::vector<std::string>& args) {
  for (const std::string& a : args)
    if (a == "--help" || a == "-h") {
      printDegradeHelp();
      return kExitOk;
    }
  // `degrade ROVER.obs ...` and `degrade --rover ROVER.obs ...` are `simulate --degrade ROVER.obs ...`.
  std::vector<std::string> sim;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (i == 0 && !a.empty() && a[0] != '-') sim.insert(sim.end(), {"--degrade", a});
    else if (a == "--rover") sim.push_back("--degrade");
    else if (a.rfind("--rover=", 0) == 0) sim.push_back("--degrade=" + a.substr(8));
    else sim.push_back(a);
  }
  return runSimulate(sim, "degrade");
}

}  // namespace gss::app
