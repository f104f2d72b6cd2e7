#pragma once
// Contact history between neighbour-list rebuilds (private). Each list entry (i, j) and each
// (particle, wall) entry holds its law's State; at a rebuild, a re-sort of the particles and a
// checkpoint restart the live States wait in a pending list keyed by (i, j) (by particle for a
// wall), sorted, until the new lists exist, and are then copied into the entries with the same
// key. Only that copy needs the State type: the keys, their order, the merge against the new
// lists and the id lookup of a restart are law-independent and compiled once
// (contact_history.cpp); the templates here only move States to where those say.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "rigtwin/sim/contact_record.hpp"

namespace rigtwin::sim::detail {

/// A particle pair of the half list, i < j.
struct PairKey {
  std::uint32_t i, j;
};

/// What a merge returns for a key no longer in the new list (its history ends).
inline constexpr std::uint32_t cUnmatched = std::numeric_limits<std::uint32_t>::max();

/// Sorts the keys ascending (by i, then j) and returns the old position of each sorted key.
[[nodiscard]] std::vector<std::uint32_t> sort_keys(std::vector<PairKey>& ioKeys);
[[nodiscard]] std::vector<std::uint32_t> sort_keys(std::vector<std::uint32_t>& ioKeys);
/// The particles were re-sorted (new index of old index p: inNewOfOld[p]): renumbers the keys,
/// swapping i and j where the order turned; outSwapped[q] says which (their State flips).
void renumber_keys(std::span<PairKey> ioKeys, std::span<const std::uint32_t> inNewOfOld, std::vector<std::uint8_t>& outSwapped);
void renumber_keys(std::span<std::uint32_t> ioKeys, std::span<const std::uint32_t> inNewOfOld);
/// For sorted keys, the entry k of the CSR half list (inOffsets, inNbr) holding each, or
/// cUnmatched.
[[nodiscard]] std::vector<std::uint32_t> match_pairs(std::span<const PairKey> inSorted, std::span<const std::uint32_t> inOffsets,
                                                     std::span<const std::uint32_t> inNbr);
/// For sorted particle keys, the entry of the ascending particle list holding each, or cUnmatched.
[[nodiscard]] std::vector<std::uint32_t> match_particles(std::span<const std::uint32_t> inSorted,
                                                         std::span<const std::uint32_t> inList);

/// A checkpoint record found among the current particles: its indices (i < j for a pair) and
/// whether i and j swapped relative to the record's id_i, id_j (its State then flips).
struct ResolvedRecord {
  std::size_t record;
  std::uint32_t i, j;
  std::int32_t wall;
  bool swapped;
};
/// The records whose particles exist (by id), in record order; the others are dropped.
[[nodiscard]] std::vector<ResolvedRecord> resolve_records(std::span<const std::int64_t> inIds,
                                                          std::span<const ContactRecord> inRecords);
/// The canonical order of a checkpoint's contacts: walls after pairs, by wall, id_i, id_j.
void sort_records(std::vector<ContactRecord>& ioRecords);

template <class T>
void reorder(std::vector<T>& ioV, std::span<const std::uint32_t> inOrder) {
  std::vector<T> out;
  out.reserve(inOrder.size());
  for (const std::uint32_t q : inOrder) out.push_back(ioV[q]);
  ioV.swap(out);
}

/// Live pair history waiting for the next rebuild, sorted by key once complete.
template <class State>
struct PendingPairs {
  std::vector<PairKey> keys;
  std::vector<State> states;

  void clear() noexcept {
    keys.clear();
    states.clear();
  }
  void push(std::uint32_t inI, std::uint32_t inJ, const State& inS) {
    keys.push_back({inI, inJ});
    states.push_back(inS);
  }
  void sort() { reorder(states, sort_keys(keys)); }
  /// After a re-sort of the particles (permute): i < j again, States seen from the new i.
  void renumber(std::span<const std::uint32_t> inNewOfOld) {
    std::vector<std::uint8_t> swapped;
    renumber_keys(keys, inNewOfOld, swapped);
    for (std::size_t q = 0; q < states.size(); ++q) {
      if (swapped[q]) states[q].flip();
    }
    sort();
  }
  /// Copies each pending State into the new list entry with its key (ioList: one per entry).
  void move_into(std::span<const std::uint32_t> inOffsets, std::span<const std::uint32_t> inNbr, std::span<State> ioList) {
    const auto where = match_pairs(keys, inOffsets, inNbr);
    for (std::size_t q = 0; q < where.size(); ++q) {
      if (where[q] != cUnmatched) ioList[where[q]] = states[q];
    }
    clear();
  }
};

/// Live history of one wall's contacts waiting for the next rebuild, sorted by particle.
template <class State>
struct PendingWall {
  std::vector<std::uint32_t> particles;
  std::vector<State> states;

  void clear() noexcept {
    particles.clear();
    states.clear();
  }
  void push(std::uint32_t inI, const State& inS) {
    particles.push_back(inI);
    states.push_back(inS);
  }
  void sort() { reorder(states, sort_keys(particles)); }
  void renumber(std::span<const std::uint32_t> inNewOfOld) {
    renumber_keys(particles, inNewOfOld);
    sort();
  }
  void move_into(std::span<const std::uint32_t> inList, std::span<State> ioStates) {
    const auto where = match_particles(particles, inList);
    for (std::size_t q = 0; q < where.size(); ++q) {
      if (where[q] != cUnmatched) ioStates[where[q]] = states[q];
    }
    clear();
  }
};

}  // namespace rigtwin::sim::detail
