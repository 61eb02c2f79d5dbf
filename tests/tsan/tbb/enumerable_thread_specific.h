#pragma once
// TSan build: tbb::enumerable_thread_specific: one T per thread that asks, made on first use under a lock;
// iterated in the order the threads first asked.
#include <deque>
#include <map>
#include <mutex>
#include <thread>

namespace tbb {

template <typename T>
class enumerable_thread_specific {
 public:
  T& local() {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto [it, made] = index_.emplace(std::this_thread::get_id(), values_.size());
    if (made) values_.emplace_back();
    return values_[it->second];
  }
  auto begin() { return values_.begin(); }
  auto end() { return values_.end(); }
  auto begin() const { return values_.begin(); }
  auto end() const { return values_.end(); }
  std::size_t size() const { return values_.size(); }

 private:
  std::mutex mutex_;
  std::map<std::thread::id, std::size_t> index_;
  std::deque<T> values_;  // stable addresses
};

}  // namespace tbb
