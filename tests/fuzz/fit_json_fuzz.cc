// libFuzzer target: the fit-JSON readers on arbitrary bytes: the typed reader core::FitResult::from_json
// (core/fit.h) and those of `fitbench predict` built on it (sim/forward.h: the tail model and the body
// drag). Bad input must be an InputError. A document the reader accepts must come back from its own
// to_json: read again, it writes the same bytes (otherwise the target aborts).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "fitbench/core/fit.h"
#include "fitbench/errors.h"
#include "fitbench/io/files.h"
#include "fitbench/sim/forward.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const nlohmann::json fit = fitbench::io::parse_json(text, "fuzz.json");
    try {
      const fitbench::core::FitResult read = fitbench::core::FitResult::from_json(fit, "fuzz.json");
      const std::string written = read.to_json().dump(2);
      const std::string again = fitbench::core::FitResult::from_json(read.to_json(), "again.json").to_json().dump(2);
      if (again != written) std::abort();  // to_json and from_json disagree
    } catch (const fitbench::InputError&) {
    }
    try {
      const auto tail = fitbench::sim::forward::TailModel::from_json(fit, "fuzz.json", true);
      (void)tail.response(1.0);
    } catch (const fitbench::InputError&) {
    }
    (void)fitbench::sim::forward::BodyDrag::from_json(fit, "fuzz.json", true);
  } catch (const fitbench::InputError&) {
  }
  return 0;
}
