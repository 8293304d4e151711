#include "spp_settings.h"

#include <cmath>
#include <functional>
#include <map>

#include "gss/gnss/constants.h"
#include "settings_table.h"

namespace gss::app {

namespace {

using Table = SettingsTable<gnss::SppOptions>;
constexpr auto number = Table::number;
constexpr auto flag = Table::flag;

const Table::Table& setters() {
  static const Table::Table s = {
      {"elmask", number(0, 89.999, [](gnss::SppOptions& o, double d) { o.elevationMask_rad = d * gnss::kDegToRad; })},
      {"systems",
       [](gnss::SppOptions& o, const std::string& v, std::string& problem) {
         gnss::SystemMask m = 0;
         if (!gnss::parseSystemMask(v, m) || m == 0) problem = "expected letters of G,R,E,C,J";
         else o.systems = m;
       }},
      {"exclude",
       [](gnss::SppOptions& o, const std::string& v, std::string& problem) {
         std::string bad;
         if (!o.excludedSatellites.parse(v, &bad)) problem = "expected satellite ids like G01 R05, not '" + bad + "'";
       }},
      {"min_redundancy", number(0, 10, [](gnss::SppOptions& o, double d) { o.minRedundancy = int(d); })},
      {"err_a", number(0, 100, [](gnss::SppOptions& o, double d) { o.errorA_m = d; })},
      {"err_b", number(0, 100, [](gnss::SppOptions& o, double d) { o.errorB_m = d; })},
      {"el_weight_power",
       [](gnss::SppOptions& o, const std::string& v, std::string& problem) {
         if (v == "1" || v == "2") o.elevationWeightPower = v[0] - '0';
         else problem = "expected 1 (RTKLIB) or 2";
       }},
      {"glonass_err_factor", number(0.1, 100, [](gnss::SppOptions& o, double d) { o.glonassErrorFactor = d; })},
      {"iono", flag([](gnss::SppOptions& o, bool b) { o.useIonosphere = b; })},
      {"trop", flag([](gnss::SppOptions& o, bool b) { o.useTroposphere = b; })},
      {"beidou_klobuchar", flag([](gnss::SppOptions& o, bool b) { o.useBeidouKlobuchar = b; })},
      {"qzss_own_clock", flag([](gnss::SppOptions& o, bool b) { o.qzssSharesGpsClock = !b; })},
      {"residual_test", flag([](gnss::SppOptions& o, bool b) { o.residualTest = b; })},
      {"max_exclusions", number(0, 10, [](gnss::SppOptions& o, double d) { o.maxExclusions = int(d); })},
      {"max_gdop", number(1, 1e6, [](gnss::SppOptions& o, double d) { o.maxGdop = d; })},
  };
  return s;
}

}  // namespace

gnss::SppOptions sppOptionsFromConfig(IniConfig& cfg) {
  gnss::SppOptions o;
  Table::read(cfg, "spp", setters(), o, "gssrtk solve --help");
  return o;
}

const char* sppSettingsHelp() {
  return "  [spp] keys (INI file or --set spp.KEY=VALUE):\n"
         "    elmask = 15            elevation mask [deg]\n"
         "    systems = G,R,E,C,J    systems used\n"
         "    exclude = G01 R05      satellites never used (blank or comma separated)\n"
         "    err_a = 0.3, err_b = 0.3  code sigma^2 = a^2 + b^2/sin^p(el) [m]\n"
         "    el_weight_power = 1    p above (1 as RTKLIB 2.4.3, 2 textbook)\n"
         "    glonass_err_factor = 1.5\n"
         "    iono = on, trop = on   Klobuchar / Saastamoinen corrections\n"
         "    beidou_klobuchar = on  BeiDou's own Klobuchar when broadcast\n"
         "    qzss_own_clock = off   separate QZSS receiver clock\n"
         "    residual_test = on, max_exclusions = 3, max_gdop = 30\n"
         "    min_redundancy = 1     fewest redundant satellites of a solution (0 as RTKLIB: unverifiable\n"
         "                           solutions with as many satellites as unknowns are accepted)\n";
}

}  // namespace gss::app
