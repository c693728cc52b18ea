// Seeded randomness. Every generator in caoa takes an explicit seed; sub-streams are derived with
// DeriveSeed(seed, tag, index) so that item k of a sharded job gets the same numbers whichever
// shard (and however many shards) produce it.
#pragma once

#include <cstdint>
#include <random>
#include <string>

namespace caoa {

// SplitMix64 finaliser: a well-mixed 64-bit hash.
uint64_t MixBits(uint64_t value);
// Seed of sub-stream (tag, index) of `seed`. Stable across platforms and releases.
uint64_t DeriveSeed(uint64_t seed, const std::string& tag, uint64_t index = 0);

// Thin wrapper over std::mt19937_64 with the distributions used throughout the project.
// Distributions are implemented here (not with std::*_distribution, whose output differs between
// standard libraries) so that the same seed gives the same bytes everywhere.
class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}
  double Uniform();                          // [0, 1)
  double Uniform(double low, double high);   // [low, high)
  int UniformInt(int low, int high);         // [low, high], inclusive.
  double Normal(double mean = 0.0, double stddev = 1.0);
  bool Bernoulli(double p) { return Uniform() < p; }
  uint64_t NextU64() { return engine_(); }

 private:
  std::mt19937_64 engine_;
  bool has_spare_normal_ = false;
  double spare_normal_ = 0.0;
};

}  // namespace caoa
