#pragma once
// One seed mixer for the twin's derived seeds (replica beds, the designs' rounds, MCMC chains):
// splitmix64 (Steele, Lea & Flood, OOPSLA 2014) of seed + k golden-ratio steps, so neighbouring
// k get unrelated seeds and a seed never maps onto another k's.
#include <cstdint>

namespace rigtwin::twin {

[[nodiscard]] constexpr std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t k) noexcept {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * k;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace rigtwin::twin
