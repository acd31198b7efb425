#pragma once
/// @file
/// The random numbers of a campaign's run i with seed S (campaign_scenario.h,
/// chain_campaign.h): a stream that depends only on (S, i) and is the same
/// on every platform, unlike std:: distributions.

#include <cmath>
#include <cstdint>

namespace armguard::cli {

/// SplitMix64's finaliser (Steele, Lea, Flood 2014).
inline std::uint64_t Mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// Run i of seed S's random numbers.
class RunRandom {
 public:
  RunRandom(std::uint64_t seed, long long index)
      : state_(Mix(seed) ^ Mix(Mix(static_cast<std::uint64_t>(index)) + 0x632be59bd9b4e019ULL)) {}

  std::uint64_t Next() {
    state_ += 0x9e3779b97f4a7c15ULL;
    std::uint64_t z = state_;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1) with 53 random bits.
  double Unit() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Unit(); }
  double LogUniform(double lo, double hi) { return lo * std::pow(hi / lo, Unit()); }
  bool Chance(double p) { return Unit() < p; }
  int Integer(int lo, int hi) {
    return lo + static_cast<int>(Next() % static_cast<std::uint64_t>(hi - lo + 1));
  }
  /// Rounded to 6 significant digits, so scenario files read well.
  static double Round(double x) {
    if (x == 0.0) return 0.0;
    const double scale = std::pow(10.0, 5 - std::floor(std::log10(std::abs(x))));
    return std::round(x * scale) / scale;
  }

 private:
  std::uint64_t state_;
};

}  // namespace armguard::cli
