// libFuzzer target: the NIST StRD reader (io/nist.h) on arbitrary bytes. Bad input must be an InputError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fitbench/errors.h"
#include "fitbench/io/nist.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)fitbench::io::parse_nist(text, "fuzz.dat");
  } catch (const fitbench::InputError&) {
  }
  return 0;
}
