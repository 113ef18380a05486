// libFuzzer target: the CSV/TSV reader (io/table.h) on arbitrary bytes, with each delimiter and a
// skip_rows taken from the first byte. Bad input must be an InputError; anything else (a crash, a
// sanitizer report, another exception) is a finding.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fitbench/errors.h"
#include "fitbench/io/table.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  fitbench::io::CsvOptions options;
  const char delimiters[] = {'\0', ',', ';', '\t', ' '};
  options.delimiter = delimiters[data[0] % 5];
  options.skip_rows = (data[0] >> 3) % 4;
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    const fitbench::io::Table t = fitbench::io::parse_table(text, "fuzz.csv", options);
    // What a loader relies on: every column as long as the row list.
    for (const auto& column : t.columns) {
      if (column.size() != t.rows()) __builtin_trap();
    }
  } catch (const fitbench::InputError&) {
  }
  return 0;
}
