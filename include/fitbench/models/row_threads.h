#pragma once
// Splitting a batch residual block's rows over threads (fitbench's --threads).
//
// Contract: the rows of a model struct are independent (row i's residual and Jacobian row depend on
// row i and the parameters only), so for_row_chunks gives every row exactly the value the
// single-threaded loop gives, to the last bit, whatever the thread count: nothing is summed across
// rows here. Models whose rows are not independent (an effect integrated along the record, a
// noise model's innovations) do not use it.
//   set_row_threads(n)  n ≥ 1 threads for every later evaluation in the process (default: 1; the
//                       CLI sets the hardware's cores, or --threads). Not to be called while rows
//                       are being evaluated.
//   for_row_chunks(n, body, min_rows)  calls body(begin, end) on contiguous chunks covering [0, n),
//                       at least min_rows rows each (default kMinRowsPerThread: below that a thread
//                       costs more than it saves; a model whose rows cost milliseconds declares its
//                       own, min_rows_per_thread<M>()),
//                       on up to row_threads() threads, the first chunk on the calling thread; returns
//                       the AND of the bodies' results (false: some row refused its point, as a Ceres
//                       cost function returns false). Exceptions must not leave `body`.
#include <algorithm>
#include <cstddef>
#include <thread>
#include <type_traits>
#include <vector>

namespace fitbench::models {

inline constexpr std::size_t kMinRowsPerThread = 16384;

void set_row_threads(int threads);
int row_threads();

// M::kMinRowsPerThread when the model struct declares it, else kMinRowsPerThread.
template <typename M, typename = void>
struct declared_rows_per_thread {
  static constexpr std::size_t value = kMinRowsPerThread;
};
template <typename M>
struct declared_rows_per_thread<M, std::void_t<decltype(M::kMinRowsPerThread)>> {
  static constexpr std::size_t value = M::kMinRowsPerThread;
};
template <typename M>
constexpr std::size_t min_rows_per_thread() {
  return declared_rows_per_thread<M>::value;
}

template <typename Body>
bool for_row_chunks(std::size_t n, const Body& body, std::size_t min_rows = kMinRowsPerThread) {
  const std::size_t by_size = std::max<std::size_t>(1, n / std::max<std::size_t>(1, min_rows));
  const std::size_t chunks = std::min<std::size_t>(static_cast<std::size_t>(row_threads()), by_size);
  if (chunks <= 1) return body(std::size_t{0}, n);
  std::vector<char> ok(chunks, 0);
  std::vector<std::thread> workers;
  workers.reserve(chunks - 1);
  const auto bounds = [&](std::size_t c) { return n * c / chunks; };
  for (std::size_t c = 1; c < chunks; ++c) {
    workers.emplace_back([&, c] { ok[c] = body(bounds(c), bounds(c + 1)) ? 1 : 0; });
  }
  ok[0] = body(std::size_t{0}, bounds(1)) ? 1 : 0;
  for (auto& w : workers) w.join();
  return std::all_of(ok.begin(), ok.end(), [](char v) { return v != 0; });
}

}  // namespace fitbench::models
