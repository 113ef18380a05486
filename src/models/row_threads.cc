#include "fitbench/models/row_threads.h"

#include <atomic>
#include <cassert>

namespace fitbench::models {
namespace {
std::atomic<int> g_row_threads{1};
}  // namespace

void set_row_threads(int threads) {
  assert(threads >= 1);
  g_row_threads.store(std::max(1, threads), std::memory_order_relaxed);
}

int row_threads() { return g_row_threads.load(std::memory_order_relaxed); }

}  // namespace fitbench::models
