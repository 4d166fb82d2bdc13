// Seeded random numbers that are the same on every compiler and standard library.
//
// std::uniform_real_distribution and std::normal_distribution are implementation-defined, so
// results would differ between libstdc++ and libc++; the generator (mt19937_64) is specified by
// the standard, and the distributions below are ours.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace legi {

class Rng {
 public:
  explicit Rng(uint64_t seed = 0) : engine_(seed) {}

  // uniform in [0, 1) with 53 random bits
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  // uniform in [lo, hi)
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

  // standard normal (Box-Muller, no cached second value so the stream is simple to reason about)
  double Normal() {
    double u1 = Uniform();
    double u2 = Uniform();
    if (u1 < 1e-300) u1 = 1e-300;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }

  double Normal(double mean, double sd) { return mean + sd * Normal(); }

  // derive an independent stream (for example one per servo) from this one's seed and a salt
  static uint64_t Mix(uint64_t seed, uint64_t salt) {
    // splitmix64 finaliser
    uint64_t z = seed + 0x9E3779B97F4A7C15ull * (salt + 1);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace legi
