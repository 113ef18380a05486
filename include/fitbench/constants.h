#pragma once
// Mathematical constants of fitbench, in one place. (A model's physical constants live in its own
// header, with their units and source.)
namespace fitbench {

// π rounded to double.
inline constexpr double kPi = 3.14159265358979323846;

}  // namespace fitbench
