#pragma once
// TSan build: tbb::parallel_reduce (functional form) over shim_pool.h: each piece reduced from the identity,
// then the pieces joined in order on the caller.
#include <vector>

#include "tbb/blocked_range.h"
#include "tbb/shim_pool.h"

namespace tbb {

template <typename Value, typename T, typename RealBody, typename Reduction>
T parallel_reduce(const blocked_range<Value>& range, const T& identity, const RealBody& body, const Reduction& join) {
  if (range.empty()) return identity;
  const std::size_t count = shim::pieces(range.size(), range.grainsize()), size = range.size();
  const std::size_t piece = (size + count - 1) / count;
  std::vector<T> parts(count, identity);
  shim::Pool::instance().run(count, [&](std::size_t k) {
    const Value begin = Value(range.begin() + k * piece), end = Value(range.begin() + std::min(size, (k + 1) * piece));
    parts[k] = body(blocked_range<Value>(begin, end, range.grainsize()), identity);
  });
  T out = identity;
  for (const T& p : parts) out = join(out, p);
  return out;
}

}  // namespace tbb
