#pragma once
// The memory one allocation may ask for (default 16 GiB; --memory-gb on every tool). Sizes that come from files
// or options (an image header, a view's size, -k) are checked against it before anything is allocated, so that
// a PNG claiming 100000 x 100000 pixels ends in an error naming the file and what it would need, not in
// std::bad_alloc or the kernel's OOM killer.
#include <string>

namespace umbra {

void set_memory_budget_gib(double gib);
double memory_budget_gib();
// Throws umbra::Error: "<what> would need N GiB, more than the memory budget of M GiB (raise it with --memory-gb)".
void check_memory(double bytes, const std::string& what);

}  // namespace umbra
