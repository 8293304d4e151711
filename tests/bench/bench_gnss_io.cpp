// Parsing and SPP throughput of the gnss module on one observation file.
// usage: bench_gnss_io OBS NAV [NAV...]   prints "key value" lines (MB/s, epochs/s) for run_benchmarks.sh.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "gss/gnss/ephemeris_store.h"
#include "gss/gnss/hatanaka.h"
#include "gss/gnss/rinex_nav.h"
#include "gss/gnss/rinex_obs.h"
#include "gss/gnss/spp.h"

using namespace gss::gnss;
using Clock = std::chrono::steady_clock;

namespace {
double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

/** Best of `reps` full reads; returns seconds and the epoch count. */
double timeRead(const std::string& path, int reps, std::size_t& epochs) {
  double best = 1e30;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = Clock::now();
    RinexObsReader reader(path);
    ObservationEpoch e;
    epochs = 0;
    while (reader.next(e)) ++epochs;
    best = std::min(best, seconds(t0, Clock::now()));
  }
  return best;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench_gnss_io OBS NAV [NAV...]\n");
    return 2;
  }
  try {
    const std::string obs = argv[1];
    const double mb = double(std::filesystem::file_size(obs)) / 1e6;
    const int reps = 5;
    std::size_t epochs = 0;

    const double tPlain = timeRead(obs, reps, epochs);
    std::printf("file %s\nsize_MB %.3f\nepochs %zu\n", obs.c_str(), mb, epochs);
    std::printf("parse_plain_MBps %.1f\nparse_plain_epochsps %.0f\n", mb / tPlain, double(epochs) / tPlain);

    const std::string crx = (std::filesystem::temp_directory_path() / "gss_bench.crx").string();
    auto t0 = Clock::now();
    compressRinexFile(obs, crx);
    const double tEnc = seconds(t0, Clock::now());
    const double crxMb = double(std::filesystem::file_size(crx)) / 1e6;
    const double tCrx = timeRead(crx, reps, epochs);
    std::printf("crx_size_MB %.3f\ncrx_encode_MBps %.1f\n", crxMb, mb / tEnc);
    std::printf("parse_crx_MBps_rinex_equivalent %.1f\nparse_crx_epochsps %.0f\n", mb / tCrx, double(epochs) / tCrx);
    std::filesystem::remove(crx);

    NavigationData nav;
    for (int i = 2; i < argc; ++i) readRinexNav(argv[i], nav);
    const EphemerisStore store(nav);
    double best = 1e30;
    std::size_t solved = 0;
    for (int r = 0; r < reps; ++r) {
      t0 = Clock::now();
      RinexObsReader reader(obs);
      SppSolver spp;
      ObservationEpoch e;
      Eigen::Vector3d x = reader.header().hasApproxPosition ? reader.header().approxPosition_m : Eigen::Vector3d::Zero();
      solved = 0;
      while (reader.next(e)) {
        const SppSolution& s = spp.solve(e, store, x);
        if (s.ok()) {
          x = s.position_m;
          ++solved;
        }
      }
      best = std::min(best, seconds(t0, Clock::now()));
    }
    std::printf("spp_read_and_solve_epochsps %.0f\nspp_solutions %zu\n", double(epochs) / best, solved);
  } catch (const std::exception& ex) {
    std::fprintf(stderr, "bench_gnss_io: %s\n", ex.what());
    return 3;
  }
  return 0;
}
