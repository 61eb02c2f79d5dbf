#pragma once
// TSan build: tbb::parallel_for over shim_pool.h. A simple_partitioner cuts a range into pieces of its grain size
// (TBB halves it down to that size: the pieces differ, and no code may rely on either).
#include <algorithm>
#include <cstddef>
#include <type_traits>

#include "tbb/blocked_range.h"
#include "tbb/shim_pool.h"

namespace tbb {

struct simple_partitioner {};
struct auto_partitioner {};
struct static_partitioner {};

namespace shim {
template <typename Value, typename Body>
void over_pieces(const blocked_range<Value>& range, std::size_t piece_count, const Body& body) {
  const std::size_t size = range.size(), piece = piece_count ? (size + piece_count - 1) / piece_count : size;
  Pool::instance().run(piece_count, [&](std::size_t k) {
    const Value begin = Value(range.begin() + k * piece);
    const Value end = Value(range.begin() + std::min(size, (k + 1) * piece));
    body(blocked_range<Value>(begin, end, range.grainsize()));
  });
}
}  // namespace shim

template <typename Value, typename Body>
void parallel_for(const blocked_range<Value>& range, const Body& body) {
  if (range.empty()) return;
  shim::over_pieces(range, shim::pieces(range.size(), range.grainsize()), body);
}
template <typename Value, typename Body, typename Partitioner>
void parallel_for(const blocked_range<Value>& range, const Body& body, const Partitioner&) {
  if (range.empty()) return;
  if constexpr (std::is_same_v<Partitioner, simple_partitioner>) {
    const std::size_t grain = std::max<std::size_t>(range.grainsize(), 1);
    shim::over_pieces(range, (range.size() + grain - 1) / grain, body);
  } else {
    parallel_for(range, body);
  }
}
template <typename Index, typename Function>
void parallel_for(Index first, Index last, const Function& f) {
  if (!(first < last)) return;
  parallel_for(blocked_range<Index>(first, last), [&](const blocked_range<Index>& r) {
    for (Index i = r.begin(); i < r.end(); ++i) f(i);
  });
}
template <typename Index, typename Function>
void parallel_for(Index first, Index last, Index step, const Function& f) {
  if (!(first < last) || step <= 0) return;
  const Index count = (last - first + step - 1) / step;
  parallel_for(Index(0), count, [&](Index k) { f(first + k * step); });
}

}  // namespace tbb
