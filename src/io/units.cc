// fitbench::io::Units, backed by udunits2.
//
// Notes on udunits2 (2.2.28) behaviour that this file relies on or works around:
//
//  - ut_parse() rejects leading/trailing whitespace, so strings are trimmed first. It also rejects
//    whitespace next to a parenthesis: "(s)" parses but "( s )" does not (a space is udunits'
//    multiplication operator), so a data-logger header such as "Time ( s )" is a column *name*,
//    never a unit string.
//  - The radian is a *dimensionless basic unit*: ut_are_convertible("rad", "1") is true (scale 1),
//    "degree" converts to "1" with scale pi/180, and "sr" is defined as rad^2. Plain convertibility
//    therefore cannot tell an angle from a pure number; si_unit_for() compares the exponents of the
//    basic units (including rad) instead, see Impl::signature().
//  - udunits2 knows "degree", "arc_degree", "arcdeg" and the symbol "°", but not the common
//    abbreviation "deg". It is added here as a symbol for the arc degree (only if the database does
//    not already define it), so "deg", "deg/s" and "mdeg" work.
//  - The database has no decibel; logarithmic units are written "lg(re 1 mW)", "ln(re 1)", ...
//    and convert to their reference unit non-linearly, which to_si() rejects.
//  - udunits' parser and its status variable are process-global and not thread-safe, so every
//    call into udunits2 is serialised by a mutex.
#include "fitbench/io/units.h"

#include <udunits2.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "fitbench/errors.h"

namespace fitbench::io {
namespace {

struct UnitDeleter {
  void operator()(ut_unit* unit) const { ut_free(unit); }
};
struct ConverterDeleter {
  void operator()(cv_converter* converter) const { cv_free(converter); }
};
using UnitPtr = std::unique_ptr<ut_unit, UnitDeleter>;
using ConverterPtr = std::unique_ptr<cv_converter, ConverterDeleter>;

// The coherent SI units si_unit_for() may return, in order of preference. Units with the same
// dimension (N.m and J) are resolved by order: the first wins.
const char* const kSiCandidates[] = {
    "1",   "m",      "V",    "A",     "N",   "Pa", "rad", "rad/s", "rad/s^2", "sr",
    "s",   "kg",     "m/s",  "m/s^2", "N.m", "W",  "J",   "Hz",    "K",       "m^2",
    "m^3", "kg/m^3", "kg/m", "Pa.s",  "C",   "F",  "ohm", "S",
};

std::string trim(const std::string& text) {
  const char* const kSpace = " \t\r\n\f\v";
  const auto first = text.find_first_not_of(kSpace);
  if (first == std::string::npos) return "";
  const auto last = text.find_last_not_of(kSpace);
  return text.substr(first, last - first + 1);
}

std::string single_quoted(const std::string& unit) { return "'" + unit + "'"; }

InputError unknown_unit(const std::string& where, const std::string& unit) {
  return InputError(where, "unknown unit " + single_quoted(unit) +
                               " (udunits2 syntax: m, mm, m/s, m.s-1, kg/m^3, cm2, degC)");
}

// The exponents of the basic units (m, kg, s, A, K, mol, cd and the dimensionless rad) of a unit,
// ignoring scale and offset: "mm" and "km" -> {m: 1}, "deg/s" -> {rad: 1, s: -1}, "%" -> {}.
struct Signature {
  std::map<std::string, int> powers;
  bool logarithmic = false;
  bool operator==(const Signature& o) const {
    return powers == o.powers && logarithmic == o.logarithmic;
  }
};

std::string basic_unit_symbol(const ut_unit* unit) {
  char buffer[64];
  const int n = ut_format(unit, buffer, sizeof buffer, UT_ASCII);
  return n < 0 || n >= static_cast<int>(sizeof buffer) ? std::string("?") : std::string(buffer, n);
}

ut_status visit_basic(const ut_unit* unit, void* arg) {
  static_cast<Signature*>(arg)->powers[basic_unit_symbol(unit)] += 1;
  return UT_SUCCESS;
}

ut_status visit_product(const ut_unit*, int count, const ut_unit* const* basic_units,
                        const int* powers, void* arg) {
  auto* signature = static_cast<Signature*>(arg);
  for (int i = 0; i < count; ++i) signature->powers[basic_unit_symbol(basic_units[i])] += powers[i];
  return UT_SUCCESS;
}

ut_status visit_galilean(const ut_unit*, double, const ut_unit* underlying, double, void* arg);
ut_status visit_timestamp(const ut_unit*, const ut_unit* time_unit, double, void* arg);

ut_status visit_logarithmic(const ut_unit*, double, const ut_unit*, void* arg) {
  static_cast<Signature*>(arg)->logarithmic = true;
  return UT_SUCCESS;
}

const ut_visitor kSignatureVisitor = {visit_basic, visit_product, visit_galilean, visit_timestamp,
                                      visit_logarithmic};

ut_status visit_galilean(const ut_unit*, double, const ut_unit* underlying, double, void* arg) {
  return ut_accept_visitor(underlying, &kSignatureVisitor, arg);
}

ut_status visit_timestamp(const ut_unit*, const ut_unit* time_unit, double, void* arg) {
  return ut_accept_visitor(time_unit, &kSignatureVisitor, arg);
}

}  // namespace

struct Units::Impl {
  ut_system* system = nullptr;
  // Serialises all calls into udunits2 (its parser and status are global state).
  mutable std::mutex mutex;
  std::vector<std::pair<std::string, Signature>> candidates;  // kSiCandidates with signatures

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl() {
    if (system != nullptr) ut_free_system(system);
  }

  // Parses `text` (trimmed; "" and "1" are the dimensionless unit one). Null if it does not parse.
  // The caller holds `mutex`.
  UnitPtr parse(const std::string& text) const {
    const std::string trimmed = trim(text);
    if (trimmed.empty() || trimmed == "1") return UnitPtr(ut_get_dimensionless_unit_one(system));
    return UnitPtr(ut_parse(system, trimmed.c_str(), UT_UTF8));
  }

  static Signature signature(const ut_unit* unit) {
    Signature result;
    if (ut_accept_visitor(unit, &kSignatureVisitor, &result) != UT_SUCCESS) {
      result.logarithmic = true;  // unknown structure: never an exact match
    }
    for (auto it = result.powers.begin(); it != result.powers.end();) {
      it = it->second == 0 ? result.powers.erase(it) : std::next(it);
    }
    return result;
  }
};

Units::Units() : impl_(nullptr) {
  auto impl = std::make_unique<Impl>();
  // udunits2 reports problems (including harmless notes while reading its XML database) on stderr
  // through a process-wide handler; fitbench reports errors itself.
  ut_set_error_message_handler(ut_ignore);
  impl->system = ut_read_xml(nullptr);
  if (impl->system == nullptr) {
    throw std::runtime_error("cannot read the udunits2 unit database (status " +
                             std::to_string(ut_get_status()) +
                             "); set UDUNITS2_XML_PATH to the path of udunits2.xml");
  }
  // Add the abbreviation "deg" for the arc degree (see the notes at the top of the file).
  if (UnitPtr deg(ut_parse(impl->system, "deg", UT_ASCII)); deg == nullptr) {
    if (UnitPtr degree(ut_parse(impl->system, "arc_degree", UT_ASCII)); degree != nullptr) {
      ut_map_symbol_to_unit("deg", UT_ASCII, degree.get());
    }
  }
  for (const char* candidate : kSiCandidates) {
    const UnitPtr unit = impl->parse(candidate);
    if (unit == nullptr) {
      throw std::logic_error(std::string("fitbench bug: SI unit '") + candidate +
                             "' does not parse in udunits2");
    }
    impl->candidates.emplace_back(candidate, Impl::signature(unit.get()));
  }
  impl_ = impl.release();
}

Units::~Units() { delete impl_; }

const Units& Units::instance() {
  static const Units units;  // initialised once, thread-safe (C++11 "magic statics")
  return units;
}

bool Units::parses(const std::string& unit) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->parse(unit) != nullptr;
}

bool Units::convertible(const std::string& unit, const std::string& si_unit) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  const UnitPtr from = impl_->parse(unit);
  const UnitPtr to = impl_->parse(si_unit);
  return from != nullptr && to != nullptr && ut_are_convertible(from.get(), to.get()) != 0;
}

UnitConversion Units::to_si(const std::string& unit, const std::string& si_unit,
                            const std::string& where) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  const UnitPtr from = impl_->parse(unit);
  if (from == nullptr) throw unknown_unit(where, unit);
  const UnitPtr to = impl_->parse(si_unit);
  if (to == nullptr) {
    // The target comes from fitbench itself (a model's declared unit), not from the user.
    throw std::invalid_argument("fitbench bug: target unit '" + si_unit + "' does not parse");
  }
  const std::string wrong_dimension = "unit " + single_quoted(unit) +
                                      " has the wrong dimension: expected a unit convertible to " +
                                      single_quoted(si_unit);
  if (ut_are_convertible(from.get(), to.get()) == 0) throw InputError(where, wrong_dimension);
  const ConverterPtr converter(ut_get_converter(from.get(), to.get()));
  if (converter == nullptr) throw InputError(where, wrong_dimension);

  // udunits2 converters are opaque; sample three points and check they lie on a line.
  const double y0 = cv_convert_double(converter.get(), 0.0);
  const double y1 = cv_convert_double(converter.get(), 1.0);
  const double y2 = cv_convert_double(converter.get(), 2.0);
  const double size = std::max({std::fabs(y0), std::fabs(y1), std::fabs(y2)});
  const bool affine = std::isfinite(y0) && std::isfinite(y1) && std::isfinite(y2) && y1 != y0 &&
                      std::fabs(y2 - 2.0 * y1 + y0) <= 1e-12 * size;
  if (!affine) {
    const bool logarithmic = Impl::signature(from.get()).logarithmic;
    throw InputError(where, "unit " + single_quoted(unit) + " is not a linear (affine) unit: " +
                                (logarithmic ? "it is logarithmic; " : "") + "its conversion to " +
                                single_quoted(si_unit) +
                                " is not of the form scale * v + offset; give the values in a "
                                "linear unit such as " +
                                single_quoted(si_unit));
  }
  UnitConversion conversion;
  conversion.offset = y0;
  conversion.scale = y1 - y0;  // exact when the offset is 0, the usual case
  if (!(conversion.scale > 0.0)) {
    std::ostringstream scale;
    scale.precision(6);
    scale << conversion.scale;
    throw InputError(where, "unit " + single_quoted(unit) + " has a scale that is not positive (1 " + unit + " = " + scale.str() +
                                " " + si_unit + "): a unit must not flip the sign of the values; give a positive "
                                "multiple of " + single_quoted(si_unit));
  }
  return conversion;
}

std::string Units::si_unit_for(const std::string& unit, const std::string& where) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  const UnitPtr parsed = impl_->parse(unit);
  if (parsed == nullptr) throw unknown_unit(where, unit);

  // First pass: the candidate with exactly the same basic-unit exponents. This is what tells "rad"
  // and "deg" ({rad: 1}) from "1", "%" and "count" ({}), although udunits2 converts all of them
  // into each other.
  const Signature signature = Impl::signature(parsed.get());
  for (const auto& [candidate, candidate_signature] : impl_->candidates) {
    if (signature == candidate_signature) return candidate;
  }
  // Second pass: the first candidate udunits2 can convert to, where the radians may differ
  // (e.g. "rad.m" -> "m"); also logarithmic units, which to_si() will then reject with a clear
  // message.
  for (const auto& entry : impl_->candidates) {
    const UnitPtr target = impl_->parse(entry.first);
    if (target != nullptr && ut_are_convertible(parsed.get(), target.get()) != 0)
      return entry.first;
  }
  return unit;
}

}  // namespace fitbench::io
