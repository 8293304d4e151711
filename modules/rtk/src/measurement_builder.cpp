#include "gss/rtk/measurement_builder.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <new>
#include <type_traits>

#include <sys/mman.h>

#include "gss/gnss/constants.h"
#include "gss/gnss/geodesy.h"
#include "gss/gnss/signal.h"
#include "gss/rtk/sd_measurement.h"

namespace gss::rtk {

using gnss::GnssSystem;

char bandOfSlot(GnssSystem sys, int slot) {
  static const char gps[] = {'1', '2', '5'}, gal[] = {'1', '7', '5'}, bds[] = {'2', '7', '6'}, glo[] = {'1', '2', '3'};
  if (slot < 0 || slot >= kMaxFreqSlots) return 0;
  switch (sys) {
    case GnssSystem::GPS:
    case GnssSystem::QZSS: return gps[slot];
    case GnssSystem::Galileo: return gal[slot];
    case GnssSystem::BeiDou: return bds[slot];
    case GnssSystem::GLONASS: return glo[slot];
    default: return 0;
  }
}

namespace {

/** Frequencies and wavelengths of every system's slots and of the GLONASS channels -7..+6,
 *  computed once with the same expressions the store was built with. */
class SlotFrequencyTable {
 public:
  static constexpr int kMinChannel = -7, kChannels = 14;
  SlotFrequencyTable() {
    for (int s = 0; s < gnss::kNumSystems; ++s)
      for (int f = 0; f < kMaxFreqSlots; ++f) set(freq_[s][f], wavelength_[s][f], GnssSystem(s), f, 0);
    for (int k = 0; k < kChannels; ++k)
      for (int f = 0; f < kMaxFreqSlots; ++f) set(gloFreq_[k][f], gloWavelength_[k][f], GnssSystem::GLONASS, f, k + kMinChannel);
  }
  double frequency_Hz(GnssSystem sys, int slot, int channel) const {
    if (slot < 0 || slot >= kMaxFreqSlots) return 0.0;
    if (sys == GnssSystem::GLONASS) return glonassIndex(channel) >= 0 ? gloFreq_[glonassIndex(channel)][slot] : computed(sys, slot, channel);
    return freq_[int(sys)][slot];
  }
  double wavelength_m(GnssSystem sys, int slot, int channel) const {
    if (slot < 0 || slot >= kMaxFreqSlots) return 0.0;
    if (sys == GnssSystem::GLONASS) {
      if (glonassIndex(channel) >= 0) return gloWavelength_[glonassIndex(channel)][slot];
      const double f = computed(sys, slot, channel);
      return f > 0 ? gnss::kSpeedOfLight_mps / f : 0.0;
    }
    return wavelength_[int(sys)][slot];
  }

 private:
  static int glonassIndex(int channel) {
    return channel >= kMinChannel && channel < kMinChannel + kChannels ? channel - kMinChannel : -1;
  }
  static double computed(GnssSystem sys, int slot, int channel) {
    const char band = bandOfSlot(sys, slot);
    return band ? gnss::carrierFrequency_Hz(sys, band, channel) : 0.0;
  }
  static void set(double& freq, double& wavelength, GnssSystem sys, int slot, int channel) {
    freq = computed(sys, slot, channel);
    wavelength = freq > 0 ? gnss::kSpeedOfLight_mps / freq : 0.0;
  }
  double freq_[gnss::kNumSystems][kMaxFreqSlots], wavelength_[gnss::kNumSystems][kMaxFreqSlots];
  double gloFreq_[kChannels][kMaxFreqSlots], gloWavelength_[kChannels][kMaxFreqSlots];
};

const SlotFrequencyTable& slotFrequencies() {
  static const SlotFrequencyTable table;
  return table;
}

}  // namespace

double slotFrequency_Hz(GnssSystem sys, int slot, int glonassChannel) {
  return slotFrequencies().frequency_Hz(sys, slot, glonassChannel);
}

double slotWavelength_m(GnssSystem sys, int slot, int glonassChannel) {
  return slotFrequencies().wavelength_m(sys, slot, glonassChannel);
}

const char* attributePreference(GnssSystem sys, char band) {
  switch (sys) {
    case GnssSystem::GPS: return band == '1' ? "CWPXLSY" : band == '2' ? "WPCXLSDY" : "QXI";
    case GnssSystem::QZSS: return band == '1' ? "CXSLZ" : band == '2' ? "LXS" : "QXI";
    case GnssSystem::Galileo: return band == '1' ? "CXBAZ" : "QXI";
    case GnssSystem::BeiDou: return "IXQ";
    case GnssSystem::GLONASS: return band == '3' ? "QXI" : "CP";
    default: return "";
  }
}

const gnss::SignalObservation* selectBandSignal(const gnss::ObservationEpoch& ep, const gnss::SatelliteObservation& s,
                                                char band) {
  const gnss::SignalObservation* codeOnly = nullptr;
  for (const char* a = attributePreference(s.sat.sys, band); *a; ++a) {
    const gnss::SignalObservation* o = ep.find(s, gnss::SignalCode{band, *a});
    if (!o) continue;
    if (gnss::hasValue(o->carrierPhase_cyc) && gnss::hasValue(o->pseudorange_m)) return o;
    if (!codeOnly && gnss::hasValue(o->pseudorange_m)) codeOnly = o;
  }
  return codeOnly;
}

namespace {

/** The first code of the satellite's slots, for the transmission time. */
double anyCode_m(const gnss::ObservationEpoch& ep, const gnss::SatelliteObservation& s) {
  for (int f = 0; f < kMaxFreqSlots; ++f) {
    const char band = bandOfSlot(s.sat.sys, f);
    if (!band) continue;
    if (const auto* o = selectBandSignal(ep, s, band)) return o->pseudorange_m;
  }
  return gnss::kNoValue;
}

bool usableSatellite(const RtkOptions& opt, gnss::SatId sat) {
  return (opt.systems & gnss::systemBit(sat.sys)) != 0 && bandOfSlot(sat.sys, 0) != 0 &&
         !opt.excludedSatellites.contains(sat);
}

}  // namespace

MeasurementBuilder::MeasurementBuilder(const RtkOptions& opt, const gnss::EphemerisStore& eph,
                                       const Eigen::Vector3d& basePosition_m)
    : opt_(opt), eph_(eph), basePos_m_(basePosition_m), baseGeo_(gnss::ecefToGeodetic(basePosition_m)),
      iono_(eph.iono()), baseSats_(gnss::kMaxSatIndex) {
  gnss::SppOptions so;
  so.systems = opt.systems;
  so.excludedSatellites = opt.excludedSatellites;
  // The filter takes its start position and the receiver clock (solution time tag) from SPP; an
  // unverifiable solution still has a good clock, but the filter starts only from a redundant one
  // (EpochRecord::sppRedundant).
  so.minRedundancy = 0;
  so.elevationMask_rad = opt.elevationMask_rad;
  spp_ = gnss::SppSolver(so);
}

int MeasurementBuilder::glonassChannel(gnss::SatId sat, const gnss::SatelliteObservation& so,
                                       const gnss::RinexObsHeader& h) const {
  if (sat.sys != GnssSystem::GLONASS) return 0;
  if (so.glonassChannelKnown) return so.glonassChannel;
  if (auto it = h.glonassChannels.find(sat); it != h.glonassChannels.end()) return it->second;
  if (auto k = eph_.glonassChannel(sat)) return *k;
  return 0;
}

double MeasurementBuilder::ionoL1_m(gnss::SatId sat, const gnss::Geodetic& geo, const gnss::AzEl& azel,
                                    const gnss::GpsTime& t) const {
  if (!opt_.useIonosphere) return 0.0;
  return iono_.delay(sat.sys, gnss::kFreqL1_Hz, geo, azel, t).delay_m;
}

void MeasurementBuilder::prepareBase(const gnss::ObservationEpoch& base, const gnss::RinexObsHeader& header) {
  for (auto& b : baseSats_) b.present = false;
  for (const auto& s : base.satellites) {
    if (!usableSatellite(opt_, s.sat)) continue;
    const double code = anyCode_m(base, s);
    gnss::SignalGeometry g;
    if (!gnss::hasValue(code) || !gnss::computeSignalGeometry(eph_, s.sat, base.time, code, g)) continue;
    BaseSat& b = baseSats_[std::size_t(s.sat.denseIndex())];
    b.present = true;
    b.glonassChannel = int8_t(glonassChannel(s.sat, s, header));
    const double range = gnss::geometricRangeSagnac_m(g.sat.pos_m, basePos_m_);
    const gnss::AzEl azel = gnss::azimuthElevation(baseGeo_, basePos_m_, g.sat.pos_m);
    const double trop = opt_.useTroposphere ? gnss::saastamoinenSlantDelay_m(baseGeo_, azel.el_rad, opt_.troposphereHumidity) : 0.0;
    const double ionoL1 = ionoL1_m(s.sat, baseGeo_, azel, base.time);
    const double model = range - gnss::kSpeedOfLight_mps * g.sat.clockBias_s + trop;
    for (int f = 0; f < kMaxFreqSlots; ++f) {
      b.phaseResidual_m[f] = b.codeResidual_m[f] = gnss::kNoValue;
      b.lli[f] = 0;
      const char band = bandOfSlot(s.sat.sys, f);
      const auto* o = band ? selectBandSignal(base, s, band) : nullptr;
      if (!o) continue;
      const double freq = gnss::carrierFrequency_Hz(s.sat.sys, band, b.glonassChannel);
      if (freq <= 0) continue;
      const double iono = ionoL1 * (gnss::kFreqL1_Hz / freq) * (gnss::kFreqL1_Hz / freq);
      b.codeResidual_m[f] = o->pseudorange_m - model - iono;
      if (gnss::hasValue(o->carrierPhase_cyc))
        b.phaseResidual_m[f] = o->carrierPhase_cyc * gnss::kSpeedOfLight_mps / freq - model + iono;
      b.lli[f] = o->lli & gnss::kLliSlip;
    }
  }
}

void MeasurementBuilder::addRoverEpoch(const gnss::ObservationEpoch& rover, const gnss::RinexObsHeader& header,
                                       const gnss::ObservationEpoch& base) {
  EpochRecord& rec = epoch_;
  rec = EpochRecord{};
  rec.time = rover.time;
  rec.baseAge_s = rover.time - base.time;
  const gnss::SppSolution* sp = &spp_.solve(rover, eph_, sppGuess_m_);
  if (sp->status == gnss::SppStatus::NotConverged && !sppGuess_m_.isZero())
    sp = &spp_.solve(rover, eph_, Eigen::Vector3d::Zero());
  rec.sppOk = sp->ok();
  rec.sppRedundant = rec.sppOk && sp->degreesOfFreedom >= 1;
  rec.solutionTime = rover.time;
  if (rec.sppOk) {
    rec.sppPosition_m = sp->position_m;
    sppGuess_m_ = sp->position_m;
    for (int g = 0; g < gnss::kNumSystems; ++g)
      if (sp->hasClock[std::size_t(g)]) {
        rec.solutionTime = rover.time - sp->clockBias_m[std::size_t(g)] / gnss::kSpeedOfLight_mps;
        break;
      }
  } else {
    ++stats_.sppFailed;
    rec.sppPosition_m = sppGuess_m_.isZero() ? basePos_m_ : sppGuess_m_;
  }
  const gnss::Geodetic geo = gnss::ecefToGeodetic(rec.sppPosition_m);
  epochSats_.clear();
  for (const auto& s : rover.satellites) {
    if (!usableSatellite(opt_, s.sat)) continue;
    const BaseSat& b = baseSats_[std::size_t(s.sat.denseIndex())];
    if (!b.present) continue;
    const double code = anyCode_m(rover, s);
    gnss::SignalGeometry g;
    if (!gnss::hasValue(code) || !gnss::computeSignalGeometry(eph_, s.sat, rover.time, code, g)) continue;
    SatelliteRecord r;
    r.sat = s.sat;
    r.glonassChannel = int8_t(glonassChannel(s.sat, s, header));
    const gnss::AzEl azel = gnss::azimuthElevation(geo, rec.sppPosition_m, g.sat.pos_m);
    if (azel.el_rad < opt_.elevationMask_rad) continue;
    r.az_rad = float(azel.az_rad);
    r.el_rad = float(azel.el_rad);
    r.satPos_m = g.sat.pos_m;
    r.satClock_s = g.sat.clockBias_s;
    r.satVel_mps = g.sat.vel_mps;
    r.satClockDrift_sps = g.sat.clockDrift_sps;
    r.tropo_m = opt_.useTroposphere ? gnss::saastamoinenSlantDelay_m(geo, azel.el_rad, opt_.troposphereHumidity) : 0.0;
    r.ionoL1_m = ionoL1_m(s.sat, geo, azel, rover.time);
    bool any = false;
    for (int f = 0; f < opt_.numFrequencies && f < kMaxFreqSlots; ++f) {
      const char band = bandOfSlot(s.sat.sys, f);
      const auto* o = band ? selectBandSignal(rover, s, band) : nullptr;
      if (!o || !gnss::hasValue(b.codeResidual_m[f])) continue;
      const double freq = gnss::carrierFrequency_Hz(s.sat.sys, band, r.glonassChannel);
      if (freq <= 0) continue;
      SlotObservation& so = r.slot[f];
      so.roverCode_m = o->pseudorange_m;
      so.baseCodeResidual_m = b.codeResidual_m[f];
      if (gnss::hasValue(o->carrierPhase_cyc) && gnss::hasValue(b.phaseResidual_m[f])) {
        so.roverPhase_cyc = o->carrierPhase_cyc;
        so.basePhaseResidual_m = b.phaseResidual_m[f];
      }
      if (gnss::hasValue(o->doppler_Hz)) so.roverDoppler_Hz = float(o->doppler_Hz);
      if (r.roverCn0_dBHz == 0 && gnss::hasValue(o->cn0_dBHz))
        r.roverCn0_dBHz = uint8_t(std::clamp(std::lround(o->cn0_dBHz), 1L, 255L));
      so.lli = uint8_t((o->lli & gnss::kLliSlip) | b.lli[f]);
      any = true;
    }
    if (any) epochSats_.push_back(r);
  }
  rec.numSats = uint16_t(epochSats_.size());
  assignCn0Deficits(epochSats_.data(), epochSats_.data() + epochSats_.size(), opt_.cn0ElevationSlope_dB);
  ++stats_.pairedEpochs;
}

void MeasurementBuilder::start(MeasurementStore& out) {
  out = MeasurementStore{};
  out.basePosition_m = basePos_m_;
  out.numFrequencies = opt_.numFrequencies;
  pending_.clear();
  haveCur_ = haveNext_ = baseEnd_ = false;
}

bool MeasurementBuilder::readPaired(gnss::EpochSource& rover, gnss::EpochSource& base) {
  constexpr double kTimeTolerance_s = 0.005;  // tags this close count as simultaneous
  auto readBase = [&](gnss::ObservationEpoch& into) {
    while (base.next(into))
      if (into.flag == gnss::EpochFlag::Ok || into.flag == gnss::EpochFlag::PowerFailure) return true;
    return false;
  };
  while (rover.next(roverEp_)) {
    if (roverEp_.flag != gnss::EpochFlag::Ok && roverEp_.flag != gnss::EpochFlag::PowerFailure) continue;
    ++stats_.roverEpochs;
    // Advance the base to its latest epoch not after the rover tag.
    for (;;) {
      if (!haveNext_ && !baseEnd_) {
        haveNext_ = readBase(baseNext_);
        baseEnd_ = !haveNext_;
      }
      if (!haveNext_ || baseNext_.time - roverEp_.time > kTimeTolerance_s) break;
      std::swap(baseCur_, baseNext_);
      haveCur_ = true;
      haveNext_ = false;
      prepareBase(baseCur_, base.header());
    }
    if (!haveCur_) {
      ++stats_.noBase;
      continue;
    }
    if (roverEp_.time - baseCur_.time > opt_.maxBaseAge_s) {
      ++stats_.baseTooOld;
      continue;
    }
    addRoverEpoch(roverEp_, rover.header(), baseCur_);
    return true;
  }
  return false;
}

bool MeasurementBuilder::readEpoch(gnss::EpochSource& rover, gnss::EpochSource& base, MeasurementStore& out) {
  if (!readPaired(rover, base)) return false;
  out.append(epoch_, epochSats_.data(), epochSats_.data() + epochSats_.size());
  return true;
}

void MeasurementBuilder::build(gnss::EpochSource& rover, gnss::EpochSource& base, MeasurementStore& out,
                               const std::function<void(std::size_t)>& progress) {
  start(out);
  std::size_t reported = 0;
  while (readPaired(rover, base)) {
    // The records go to the chunks (see RecordChunks), the epoch straight to the store.
    epoch_.firstSat = uint32_t(pending_.size());
    for (const SatelliteRecord& r : epochSats_) pending_.push_back(r);
    out.epochs.push_back(epoch_);
    if (progress && stats_.roverEpochs - reported >= 64) progress(reported = stats_.roverEpochs);
  }
  pending_.moveInto(out.sats);
}

void MeasurementBuilder::RecordChunks::clear() {
  static_assert(std::is_trivially_destructible_v<SatelliteRecord>, "chunks are unmapped without destructors");
  for (SatelliteRecord* c : chunks_) munmap(c, kChunkBytes);
  chunks_.clear();
  size_ = 0;
}

void MeasurementBuilder::RecordChunks::push_back(const SatelliteRecord& r) {
  const std::size_t inLast = size_ - (chunks_.empty() ? 0 : (chunks_.size() - 1) * kChunkRecords);
  if (chunks_.empty() || inLast == kChunkRecords) {
    void* p = mmap(nullptr, kChunkBytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    chunks_.push_back(static_cast<SatelliteRecord*>(p));
  }
  new (chunks_.back() + (size_ - (chunks_.size() - 1) * kChunkRecords)) SatelliteRecord(r);
  ++size_;
}

void MeasurementBuilder::RecordChunks::moveInto(std::vector<SatelliteRecord>& out) {
  out.reserve(out.size() + size_);
  for (std::size_t k = 0; k < chunks_.size(); ++k) {
    const std::size_t n = std::min(kChunkRecords, size_ - k * kChunkRecords);
    out.insert(out.end(), chunks_[k], chunks_[k] + n);
    munmap(chunks_[k], kChunkBytes);
    chunks_[k] = nullptr;
  }
  chunks_.clear();
  size_ = 0;
}

}  // namespace gss::rtk
