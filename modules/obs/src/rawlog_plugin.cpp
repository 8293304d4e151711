#include "gss/obs/rawlog_plugin.h"

#include "gss/obs/solution_mrpt_writers.h"

namespace gss::obs {
namespace {

class RawlogEpochSource final : public GnssEpochSource {
 public:
  explicit RawlogEpochSource(const std::string& path) : reader_(path) {}
  bool next(GnssRawlogEpoch& out) override { return reader_.next(out); }
  const gss::gnss::RinexObsHeader* header(StationRole role) const override { return reader_.header(role); }
  const gss::gnss::NavigationData& navigation() const override { return reader_.navigation(); }
  std::size_t epochsRead() const override { return reader_.epochsRead(); }

 private:
  GnssRawlogReader reader_;
};

std::unique_ptr<GnssEpochSource> openRawlog(const std::string& path) { return std::make_unique<RawlogEpochSource>(path); }

}  // namespace
}  // namespace gss::obs

extern "C" __attribute__((visibility("default"))) const gss::obs::RawlogPluginApi* gss_obs_rawlog_plugin_api() {
  static const gss::obs::RawlogPluginApi api = [] {
    gss::obs::RawlogPluginApi a;
    a.rinexToRawlog = &gss::obs::convertRinexToRawlog;
    a.rawlogToRinex = &gss::obs::convertRawlogToRinex;
    a.openRawlog = &gss::obs::openRawlog;
    a.openSolutionWriter = &gss::obs::openMrptSolutionWriter;
    return a;
  }();
  return &api;
}
