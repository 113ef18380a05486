// libFuzzer target: the fit-JSON reader of `fitbench predict` (sim/forward.h: the tail model and the
// body drag) on arbitrary bytes. Bad input must be an InputError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fitbench/errors.h"
#include "fitbench/io/files.h"
#include "fitbench/sim/forward.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const nlohmann::json fit = fitbench::io::parse_json(text, "fuzz.json");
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
