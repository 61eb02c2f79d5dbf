#pragma once
// TSan build: tbb::global_control's max_allowed_parallelism sets how many threads the shim's pool uses for
// its pieces (1: everything on the caller).
#include <cstddef>

#include "tbb/shim_pool.h"

namespace tbb {

class global_control {
 public:
  enum parameter { max_allowed_parallelism };
  global_control(parameter, std::size_t value) : previous_(shim::Pool::limit()) { shim::Pool::limit() = value; }
  ~global_control() { shim::Pool::limit() = previous_; }
  global_control(const global_control&) = delete;
  global_control& operator=(const global_control&) = delete;

 private:
  std::size_t previous_;
};

}  // namespace tbb
