#pragma once
// Runtime unit strings, backed by udunits2 (the unit database of the UCAR/Unidata project).
//
// Every number that crosses an edge of fitbench (a data column, a card constant, a sigma) carries a
// unit string. On load it is converted to SI with an affine map  v_SI = scale * v + offset  obtained
// from udunits2, so "mm", "cm^2", "cm2", "g/cm3", "degC", "kN", "m.s-1", "m/s" all work and nothing
// is hard-coded here. The empty string and "1" mean dimensionless.
//
// Errors (fitbench::InputError, message starts with `where`):
//   - a string udunits2 cannot parse:        "unknown unit 'wibble'"  (remedy: the syntax udunits2 accepts)
//   - a unit that cannot convert to the SI unit the quantity needs:
//       "unit 'mm' has the wrong dimension: expected a unit convertible to 'N'"
//   - a non-affine conversion (logarithmic units such as "lg(re 1 mW)"):
//       "unit 'X' is not a linear (affine) unit: ..."
//   - a scale that is not positive ("-1 mN"): "unit '-1 mN' has a scale that is not positive (1 -1 mN = -0.001 N): ..."
// Notes: udunits2 treats rad as dimensionless; si_unit_for() tells angles from pure numbers by their
// exact base units. "deg" is registered as an alias of the arc degree. Unit strings must not have
// spaces next to brackets ("(s)" parses, "( s )" does not).
#include <string>

namespace fitbench::io {

// v_SI = scale * v + offset.
struct UnitConversion {
  double scale = 1.0;
  double offset = 0.0;
  double operator()(double v) const { return scale * v + offset; }
  // Converts a difference or standard deviation (the offset cancels).
  double difference(double dv) const { return scale * dv; }
};

class Units {
 public:
  // The process-wide unit system (udunits2's database is read once, on first use; thread-safe).
  static const Units& instance();

  // True if `unit` parses.
  bool parses(const std::string& unit) const;
  // True if `unit` parses and converts to `si_unit`.
  bool convertible(const std::string& unit, const std::string& si_unit) const;

  // The conversion from `unit` to `si_unit`; throws InputError(where, ...) as described above.
  UnitConversion to_si(const std::string& unit, const std::string& si_unit,
                       const std::string& where) const;

  // For a quantity whose dimension the model leaves open (e.g. the `y` of a decay, which may be a
  // displacement in mm or a sensor voltage in mV): the coherent SI unit it converts to, chosen as the
  // first of a fixed list of SI units (m, V, A, N, Pa, rad, s, kg, m/s, m/s^2, N.m, ...) that `unit`
  // converts to. Returns `unit` unchanged when none applies (it is then used as given), and "1"
  // for dimensionless input. Throws InputError(where, "unknown unit ...") if `unit` does not parse.
  std::string si_unit_for(const std::string& unit, const std::string& where) const;

  Units(const Units&) = delete;
  Units& operator=(const Units&) = delete;
  ~Units();

 private:
  Units();
  struct Impl;
  Impl* impl_;
};

}  // namespace fitbench::io
