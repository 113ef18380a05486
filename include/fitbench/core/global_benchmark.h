#pragma once
// The problems of the global stage's benchmark (`fitbench bench-global`, tools/global_benchmark.py):
// multimodal fits whose local start fails, each with the bounds the global stage searches:
//   decay_000_ipmc_water   the decay from omega = 420 rad/s, zeta = 0.7 (its basin: 54 rad/s, 0.14);
//   decay_103+second_mode  the decay with its second_mode effect, the effect from A2 = 0.1 mm,
//                          zeta2 = 0.3, ratio = 10 (truth 0.15 mm, 0.022, 6.3);
//   NIST <name>            each of `nist_problems` from NIST start 1, bounds one decade around the
//                          certified values.
// The decay's bounds: x0 within ±10 mm (a 1 mm tap ten times over), zeta [0, 0.9], omega [1, 500]
// rad/s, v0 within ±5 m/s, offset within ±0.1 mm. A problem whose file is absent under `datasets` or
// `nist` is left out with a message on stderr. Throws InputError for a file that cannot be read.
#include <memory>
#include <string>
#include <vector>

#include "fitbench/core/dataset.h"
#include "fitbench/core/parameter_table.h"
#include "fitbench/models/model.h"

namespace fitbench::core {

struct GlobalBenchmarkProblem {
  std::string name, description, kind, nist_file;
  std::unique_ptr<models::Model> owned;  // a composed model
  const models::Model* model = nullptr;
  Dataset dataset;
  ParameterTable table;
  std::vector<double> truth;  // generating or certified values, for the reference fit
};

std::vector<GlobalBenchmarkProblem> global_benchmark_problems(const std::string& datasets, const std::string& nist,
                                                              const std::vector<std::string>& nist_problems);

// Every free parameter's start moved inside its bounds.
void clamp_start(ParameterTable& table);

}  // namespace fitbench::core
