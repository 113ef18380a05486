#pragma once
// What the pieces of sim/forward.h share: how their messages and the prediction CSV write a number.
//   forward.cc          a fit read into a tail model or a body drag (through core::FitResult)
//   forward_physics.cc  the drive's harmonics, the tip averages and the swimming (000 §V)
//   forward_output.cc   the prediction tables on a frequency grid, their uncertainty and the CSV
#include <cstdio>
#include <string>

namespace fitbench::sim::forward::detail {

inline std::string number(double v, int digits = 6) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

}  // namespace fitbench::sim::forward::detail
