// libFuzzer target: the card reader (io/card.h) on arbitrary bytes. Bad input must be an InputError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fitbench/errors.h"
#include "fitbench/io/card.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const fitbench::io::Card card = fitbench::io::parse_card(text, "fuzz/card.json", "");
    (void)card.raw.dump();  // what the provenance copies into every result
  } catch (const fitbench::InputError&) {
  }
  return 0;
}
