#pragma once
// TSan build: tbb::blocked_range (shim_pool.h).
#include <cstddef>

namespace tbb {

template <typename Value>
class blocked_range {
 public:
  using const_iterator = Value;
  blocked_range(Value begin, Value end, std::size_t grainsize = 1) : begin_(begin), end_(end), grain_(grainsize) {}
  Value begin() const { return begin_; }
  Value end() const { return end_; }
  std::size_t size() const { return std::size_t(end_ - begin_); }
  bool empty() const { return !(begin_ < end_); }
  std::size_t grainsize() const { return grain_; }
  bool is_divisible() const { return size() > grain_; }

 private:
  Value begin_, end_;
  std::size_t grain_;
};

}  // namespace tbb
