#include "core/memory_budget.hpp"

#include <atomic>
#include <cmath>
#include <cstdio>

#include "core/error.hpp"

namespace umbra {

namespace {
std::atomic<double> g_budget_gib{16};
constexpr double kGib = 1024.0 * 1024.0 * 1024.0;
}  // namespace

void set_memory_budget_gib(double gib) {
  if (!(gib > 0) || !std::isfinite(gib)) throw Error("memory budget: expected a positive number of GiB");
  g_budget_gib = gib;
}

double memory_budget_gib() { return g_budget_gib; }

void check_memory(double bytes, const std::string& what) {
  if (!(bytes <= g_budget_gib * kGib)) {
    char text[160];
    std::snprintf(text, sizeof text, " would need %.3g GiB, more than the memory budget of %g GiB (raise it with --memory-gb)",
                  bytes / kGib, double(g_budget_gib));
    throw Error(what + text);
  }
}

}  // namespace umbra
