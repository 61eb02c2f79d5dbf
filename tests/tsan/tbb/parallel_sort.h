#pragma once
// TSan build: tbb::parallel_sort as std::sort (the same order: a sort's result does not depend on its threads).
#include <algorithm>

namespace tbb {

template <typename Iterator>
void parallel_sort(Iterator begin, Iterator end) {
  std::sort(begin, end);
}
template <typename Iterator, typename Compare>
void parallel_sort(Iterator begin, Iterator end, const Compare& compare) {
  std::sort(begin, end, compare);
}

}  // namespace tbb
