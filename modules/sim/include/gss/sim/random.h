#pragma once
/** @file random.h
 *  Deterministic random numbers for the simulator. Each process (noise, faults, canyon windows,
 *  building heights) draws from its own stream derived from the scenario seed, so that changing
 *  one knob does not reshuffle the others. Building geometry uses a stateless hash (the same
 *  building looks the same whenever the rover passes it). */
#include <cmath>
#include <cstdint>
#include <random>

namespace gss::sim {

/** SplitMix64 finaliser: a well-mixed 64-bit hash of a 64-bit value. */
inline uint64_t mix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
/** Uniform in [0,1) from a hash of up to four integers. */
inline double hashUniform(uint64_t seed, uint64_t a, uint64_t b = 0, uint64_t c = 0) {
  const uint64_t h = mix64(mix64(mix64(mix64(seed) ^ a) ^ b) ^ c);
  return double(h >> 11) * (1.0 / 9007199254740992.0);
}

/** One random stream: uniform, normal, exponential, integers. */
class RandomStream {
 public:
  RandomStream(uint64_t seed, uint64_t streamId) : eng_(mix64(seed) ^ mix64(streamId * 0x1000193ull + 7)) {}
  double uniform() { return double(eng_() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /** Standard normal (Box-Muller on our own uniforms: identical on every standard library). */
  double normal() {
    if (haveSpare_) {
      haveSpare_ = false;
      return spare_;
    }
    double u1 = uniform();
    while (u1 <= 1e-300) u1 = uniform();
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * M_PI * u2);
    haveSpare_ = true;
    return r * std::cos(2.0 * M_PI * u2);
  }
  double normal(double sigma) { return sigma * normal(); }
  double exponential(double mean) { return -mean * std::log(1.0 - uniform()); }
  /** Integer in [lo, hi]. */
  int64_t integer(int64_t lo, int64_t hi) { return lo + int64_t(uniform() * double(hi - lo + 1)); }
  bool chance(double p) { return uniform() < p; }

 private:
  std::mt19937_64 eng_;
  bool haveSpare_ = false;
  double spare_ = 0;
};

/** First-order Gauss-Markov process with unit variance: z_k = a z_{k-1} + sqrt(1-a^2) w,
 *  a = exp(-dt/tau). Scale by the wanted sigma when used, so the sigma can change (entering a
 *  canyon) without a jump in the correlation. */
class GaussMarkov {
 public:
  void reset(RandomStream& rng) { z_ = rng.normal(); }
  double step(RandomStream& rng, double dt_s, double tau_s) {
    const double a = tau_s > 0 ? std::exp(-dt_s / tau_s) : 0.0;
    z_ = a * z_ + std::sqrt(1.0 - a * a) * rng.normal();
    return z_;
  }
  double value() const { return z_; }

 private:
  double z_ = 0;
};

}  // namespace gss::sim
