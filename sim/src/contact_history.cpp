// The law-independent half of the contact-history carry-over (contact_history.hpp): key order,
// renumbering after a re-sort, the merge of pending keys against new lists, and the id lookup of
// a checkpoint restart. Once per rebuild (or restart), so compiled once, not per law composition.
#include "contact_history.hpp"

#include <algorithm>
#include <numeric>
#include <utility>

namespace rigtwin::sim::detail {
namespace {

// Keys are unique in a valid history (the half list holds each pair once), so the order is
// that of the keys alone; equal keys (a hand-edited checkpoint) keep their input order.
template <class Key, class Less>
std::vector<std::uint32_t> sort_by(std::vector<Key>& ioKeys, Less inLess) {
  std::vector<std::uint32_t> order(ioKeys.size());
  std::iota(order.begin(), order.end(), std::uint32_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return inLess(ioKeys[a], ioKeys[b]); });
  std::vector<Key> sorted;
  sorted.reserve(ioKeys.size());
  for (const std::uint32_t q : order) sorted.push_back(ioKeys[q]);
  ioKeys.swap(sorted);
  return order;
}

bool less(const PairKey& a, const PairKey& b) noexcept { return a.i != b.i ? a.i < b.i : a.j < b.j; }

}  // namespace

std::vector<std::uint32_t> sort_keys(std::vector<PairKey>& ioKeys) { return sort_by(ioKeys, less); }

std::vector<std::uint32_t> sort_keys(std::vector<std::uint32_t>& ioKeys) {
  return sort_by(ioKeys, [](std::uint32_t a, std::uint32_t b) { return a < b; });
}

void renumber_keys(std::span<PairKey> ioKeys, std::span<const std::uint32_t> inNewOfOld, std::vector<std::uint8_t>& outSwapped) {
  outSwapped.assign(ioKeys.size(), 0);
  for (std::size_t q = 0; q < ioKeys.size(); ++q) {
    PairKey& p = ioKeys[q];
    p.i = inNewOfOld[p.i];
    p.j = inNewOfOld[p.j];
    if (p.i > p.j) {
      std::swap(p.i, p.j);
      outSwapped[q] = 1;
    }
  }
}

void renumber_keys(std::span<std::uint32_t> ioKeys, std::span<const std::uint32_t> inNewOfOld) {
  for (std::uint32_t& i : ioKeys) i = inNewOfOld[i];
}

// A merge of two ascending sequences; a key matches at most one entry, the first equal one.
std::vector<std::uint32_t> match_pairs(std::span<const PairKey> inSorted, std::span<const std::uint32_t> inOffsets,
                                       std::span<const std::uint32_t> inNbr) {
  std::vector<std::uint32_t> where(inSorted.size(), cUnmatched);
  const std::size_t n = inOffsets.empty() ? 0 : inOffsets.size() - 1;
  std::size_t q = 0;
  for (std::size_t i = 0; i < n && q < inSorted.size(); ++i) {
    for (std::uint32_t k = inOffsets[i]; k < inOffsets[i + 1] && q < inSorted.size(); ++k) {
      const PairKey key{static_cast<std::uint32_t>(i), inNbr[k]};
      while (q < inSorted.size() && less(inSorted[q], key)) ++q;
      if (q < inSorted.size() && inSorted[q].i == key.i && inSorted[q].j == key.j) where[q++] = k;
    }
  }
  return where;
}

std::vector<std::uint32_t> match_particles(std::span<const std::uint32_t> inSorted, std::span<const std::uint32_t> inList) {
  std::vector<std::uint32_t> where(inSorted.size(), cUnmatched);
  std::size_t q = 0;
  for (std::size_t e = 0; e < inList.size() && q < inSorted.size(); ++e) {
    while (q < inSorted.size() && inSorted[q] < inList[e]) ++q;
    if (q < inSorted.size() && inSorted[q] == inList[e]) where[q++] = static_cast<std::uint32_t>(e);
  }
  return where;
}

std::vector<ResolvedRecord> resolve_records(std::span<const std::int64_t> inIds, std::span<const ContactRecord> inRecords) {
  std::vector<std::pair<std::int64_t, std::uint32_t>> index(inIds.size());
  for (std::size_t i = 0; i < inIds.size(); ++i) index[i] = {inIds[i], static_cast<std::uint32_t>(i)};
  std::sort(index.begin(), index.end());
  auto find = [&](std::int64_t id) -> std::int64_t {
    auto it = std::lower_bound(index.begin(), index.end(), std::make_pair(id, std::uint32_t{0}));
    return (it != index.end() && it->first == id) ? static_cast<std::int64_t>(it->second) : -1;
  };
  std::vector<ResolvedRecord> out;
  out.reserve(inRecords.size());
  for (std::size_t q = 0; q < inRecords.size(); ++q) {
    const ContactRecord& r = inRecords[q];
    const std::int64_t i = find(r.id_i);
    if (i < 0) continue;
    if (r.wall >= 0) {
      out.push_back({q, static_cast<std::uint32_t>(i), 0, r.wall, false});
      continue;
    }
    const std::int64_t j = find(r.id_j);
    if (j < 0) continue;
    const bool swapped = i > j;
    out.push_back({q, static_cast<std::uint32_t>(swapped ? j : i), static_cast<std::uint32_t>(swapped ? i : j), -1, swapped});
  }
  return out;
}

void sort_records(std::vector<ContactRecord>& ioRecords) {
  std::sort(ioRecords.begin(), ioRecords.end(), [](const ContactRecord& a, const ContactRecord& b) {
    return a.wall != b.wall ? a.wall < b.wall : (a.id_i != b.id_i ? a.id_i < b.id_i : a.id_j < b.id_j);
  });
}

}  // namespace rigtwin::sim::detail
