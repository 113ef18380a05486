#include "fitbench/schema.h"
#include "fitbench/tables/tables.h"
#include "regeneration.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <sstream>

#include "fitbench/errors.h"
#include "fitbench/version.h"

namespace fitbench::tables {
namespace detail {
namespace {

constexpr std::size_t kMaxRoundedInputs = 16;

// A computed value with the spread that the rounding of its inputs allows.
struct Evaluation {
  double nominal = 0.0;
  Interval range;
  std::string dominant;  // the input whose rounding alone moves the value most
};

// `period` > 0 marks an angle: values are unwrapped to within half a period of the nominal one.
Evaluation evaluate(const std::vector<TableInput>& inputs, const Formula& f, double period) {
  std::vector<double> x;
  std::vector<std::size_t> rounded;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    x.push_back(inputs[i].value);
    if (inputs[i].half_unit > 0.0) rounded.push_back(i);
  }
  assert(rounded.size() <= kMaxRoundedInputs);
  Evaluation e;
  e.nominal = f(x);
  const auto near_nominal = [&](double v) { return period > 0.0 ? e.nominal + std::remainder(v - e.nominal, period) : v; };
  e.range = {e.nominal, e.nominal};
  for (std::size_t corner = 0; corner < (std::size_t{1} << rounded.size()); ++corner) {
    std::vector<double> c = x;
    for (std::size_t k = 0; k < rounded.size(); ++k) {
      const TableInput& in = inputs[rounded[k]];
      c[rounded[k]] = in.value + ((corner >> k) & 1 ? in.half_unit : -in.half_unit);
    }
    const double v = near_nominal(f(c));
    e.range.lower = std::min(e.range.lower, v);
    e.range.upper = std::max(e.range.upper, v);
  }
  double widest = 0.0;
  for (std::size_t i : rounded) {
    std::vector<double> up = x, down = x;
    up[i] += inputs[i].half_unit;
    down[i] -= inputs[i].half_unit;
    const double width = std::abs(near_nominal(f(up)) - near_nominal(f(down)));
    if (width > widest) {
      widest = width;
      e.dominant = inputs[i].name;
    }
  }
  return e;
}

std::string interval_text(const Interval& r, const std::string& unit) {
  return "[" + fmt_fixed_digits(r.lower) + ", " + fmt_fixed_digits(r.upper) + "]" + (unit == "1" ? "" : " " + unit);
}

}  // namespace

std::string fmt(double v, int significant, bool keep_zeros) {
  char buf[48];
  std::snprintf(buf, sizeof buf, keep_zeros ? "%#.*g" : "%.*g", significant, v);
  std::string s = buf;
  const auto e = s.find('e');
  std::string mantissa = s.substr(0, e), exponent = e == std::string::npos ? "" : s.substr(e + 1);
  if (!mantissa.empty() && mantissa.back() == '.') mantissa.pop_back();
  if (exponent.empty()) return mantissa;
  const bool negative = exponent[0] == '-';
  exponent.erase(0, exponent.find_first_not_of("+-0"));
  return mantissa + "e" + (negative ? "-" : "") + exponent;
}

std::string fmt_fixed_digits(double v) { return fmt(v, 4, true); }

std::string fmt3(double v) { return fmt(v, 3, true); }

std::string percent(double relative) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%+.2f%%", 100.0 * relative);
  return buf;
}

TableEntry make_entry(const Regeneration& r) {
  TableEntry e;
  e.id = r.id;
  e.quantity = r.quantity;
  e.unit = r.unit;
  e.published_as_printed = r.published_as_printed;
  const Evaluation published = evaluate(r.published_parts, r.published_formula, r.period);
  e.published = published.nominal;
  e.published_interval = published.range;
  const Evaluation regenerated = evaluate(r.inputs, r.formula, r.period);
  e.regenerated = regenerated.nominal;
  e.regenerated_interval = regenerated.range;
  e.dominant_input = regenerated.dominant;
  if (e.published != 0.0) e.deviation = (e.regenerated - e.published) / std::abs(e.published);
  e.status = classify(e.published, e.published_interval, e.regenerated, e.regenerated_interval);
  e.inputs = r.inputs;
  return e;
}

std::string match_dependence(const Regeneration& r, const TableEntry& e) {
  if (e.status != Status::kMatch || e.dominant_input.empty()) return "";
  std::vector<TableInput> exact = r.inputs;
  const TableInput* dominant = nullptr;
  for (TableInput& in : exact) {
    if (in.name == e.dominant_input) {
      in.half_unit = 0.0;
      dominant = &in;
    }
  }
  const Evaluation strict = evaluate(exact, r.formula, r.period);
  const Status s = classify(e.published, e.published_interval, strict.nominal, strict.range);
  if (s == Status::kMatch) return "";
  return " The match rests on the rounding of " + dominant->name + " (printed " + dominant->printed + "): with " +
         dominant->name + " exact the regenerated interval is " + interval_text(strict.range, e.unit) +
         " and the status would be " + to_string(s) + (e.deviation ? " (" + percent(*e.deviation) + ")" : "") + ".";
}

TableInput printed(const std::string& name, double value, double half_unit, const std::string& unit,
                   const std::string& as_printed, const std::string& source) {
  return {name, value, half_unit, unit, as_printed, source};
}

double identity(const std::vector<double>& x) { return x[0]; }
double ratio(const std::vector<double>& x) { return x[0] / x[1]; }

}  // namespace detail

using namespace detail;

namespace {

std::string known_ids(const std::vector<TableEntry>& entries) {
  std::string s;
  for (const TableEntry& e : entries) s += (s.empty() ? "" : ", ") + e.id;
  return s;
}

bool selects(const std::string& selector, const std::string& id) {
  return selector.empty() || id == selector || (id.size() > selector.size() && id.compare(0, selector.size(), selector) == 0 &&
                                                id[selector.size()] == '.');
}

double round6(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  const double r = std::strtod(buf, nullptr);
  return r == 0.0 ? 0.0 : r;
}

// Display width in code points (UTF-8 continuation bytes do not count).
std::size_t width(const std::string& s) {
  return static_cast<std::size_t>(
      std::count_if(s.begin(), s.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}

std::string pad(const std::string& s, std::size_t w) { return s + std::string(w > width(s) ? w - width(s) : 0, ' '); }

const char* const kStatusRule =
    "published and input numbers carry half a unit of their last printed digit; the regenerated interval spans the "
    "formula at every corner of the inputs' rounding box. match: the regenerated and published intervals overlap; "
    "deviates: they do not, and |regenerated - published| / |published| <= kDeviatesThreshold; inconsistent: beyond "
    "it (or any disagreement beyond rounding when the published value is 0); unreproducible: the paper does not "
    "print what the number follows from (data shown only in a figure, formulas left out): nothing is regenerated";

}  // namespace

const char* to_string(Status status) {
  switch (status) {
    case Status::kMatch: return "match";
    case Status::kDeviates: return "deviates";
    case Status::kInconsistent: return "inconsistent";
    case Status::kUnreproducible: return "unreproducible";
  }
  return "inconsistent";
}

Status classify(double published, const Interval& published_interval, double regenerated,
                const Interval& regenerated_interval) {
  if (regenerated_interval.lower <= published_interval.upper && published_interval.lower <= regenerated_interval.upper) {
    return Status::kMatch;
  }
  if (published == 0.0) return Status::kInconsistent;
  return std::abs(regenerated - published) / std::abs(published) <= kDeviatesThreshold ? Status::kDeviates
                                                                                       : Status::kInconsistent;
}

std::vector<TableEntry> regenerate_tables() {
  std::vector<TableEntry> all;
  for (auto&& part : {paper_004(), paper_002(), paper_000(), paper_001()}) all.insert(all.end(), part.begin(), part.end());
  return all;
}

std::vector<TableEntry> select_entries(const std::vector<TableEntry>& entries, const std::string& selector) {
  std::vector<TableEntry> picked;
  for (const TableEntry& e : entries) {
    if (selects(selector, e.id)) picked.push_back(e);
  }
  if (picked.empty()) {
    throw InputError("tables ID", "unknown id '" + selector + "': give an id or a prefix ending at a '.' (known ids: " +
                                      known_ids(entries) + ")");
  }
  return picked;
}

nlohmann::ordered_json to_json(const std::vector<TableEntry>& entries, const std::string& selector) {
  nlohmann::ordered_json j;
  stamp_schema(j, kTablesSchema);
  j["entries"] = nlohmann::ordered_json::array();
  int counts[4] = {0, 0, 0, 0};
  for (const TableEntry& e : entries) {
    ++counts[static_cast<int>(e.status)];
    const bool regenerated = e.status != Status::kUnreproducible;
    const auto number_or_null = [&](double v) {
      return regenerated ? nlohmann::ordered_json(round6(v)) : nlohmann::ordered_json(nullptr);
    };
    nlohmann::ordered_json ej;
    ej["id"] = e.id;
    ej["quantity"] = e.quantity;
    ej["unit"] = e.unit;
    ej["published"] = round6(e.published);
    ej["published_as_printed"] = e.published_as_printed;
    ej["published_interval"] = {round6(e.published_interval.lower), round6(e.published_interval.upper)};
    ej["regenerated"] = number_or_null(e.regenerated);
    ej["regenerated_interval"] = {number_or_null(e.regenerated_interval.lower), number_or_null(e.regenerated_interval.upper)};
    ej["deviation"] = e.deviation ? nlohmann::ordered_json(round6(*e.deviation)) : nlohmann::ordered_json(nullptr);
    ej["status"] = to_string(e.status);
    ej["dominant_input"] = e.dominant_input;
    ej["note"] = e.note;
    ej["inputs"] = nlohmann::ordered_json::array();
    for (const TableInput& in : e.inputs) {
      ej["inputs"].push_back({{"name", in.name}, {"value", round6(in.value)}, {"half_unit", round6(in.half_unit)},
                              {"unit", in.unit}, {"printed", in.printed}, {"source", in.source}});
    }
    j["entries"].push_back(ej);
  }
  j["summary"] = {{"total", entries.size()},   {"match", counts[0]},         {"deviates", counts[1]},
                  {"inconsistent", counts[2]}, {"unreproducible", counts[3]}};
  j["provenance"] = {
      {"tool", "fitbench tables"},
      {"version", kVersion},
      {"selection", selector.empty() ? "all" : selector},
      {"status_rule", kStatusRule},
      {"deviates_threshold", kDeviatesThreshold},
      {"deviation", "(regenerated - published) / |published|, at the nominal inputs; null when published is 0"},
      {"numbers", "rounded to 6 significant digits; inputs in SI (angles in rad), entries in their stated unit"},
      {"sources",
       {{"000", "Chen, Shatara, Tan 2010, IPMC-propelled robotic fish (seeds/000_8b5c807eb13ca80c.txt)"},
        {"001", "Wang et al. 2012, thrust efficiency of an IPMC fish (seeds/001_b04577dddd659644.txt)"},
        {"002", "Ai et al., wire-driven robotic fish (seeds/002_a07d8119925b0d20.txt)"},
        {"004", "carangiform robot with cam-joint transmission (seeds/004_124bd2ddbe59c26e.txt)"},
        {"checked_values", "notes/models.md §1, §2, §3, §5"}}}};
  return j;
}

std::string to_text(const std::vector<TableEntry>& entries) {
  std::ostringstream o;
  o << "fitbench tables: published numbers against their regeneration from each paper's printed inputs\n";
  o << "Status rule: " << kStatusRule << " (kDeviatesThreshold = " << fmt(100.0 * kDeviatesThreshold) << "%).\n\n";
  std::size_t w_id = 0, w_q = 0, w_u = 0, w_p = 0, w_r = 0, w_i = 0, w_d = 0;
  struct Row {
    std::string id, quantity, unit, published, regenerated, interval, deviation, status;
  };
  std::vector<Row> rows;
  for (const TableEntry& e : entries) {
    Row r{e.id,
          e.quantity,
          "[" + e.unit + "]",
          fmt(e.published),
          e.status == Status::kUnreproducible ? "-" : fmt_fixed_digits(e.regenerated),
          e.status == Status::kUnreproducible ? "-"
                                              : "[" + fmt_fixed_digits(e.regenerated_interval.lower) + ", " +
                                                    fmt_fixed_digits(e.regenerated_interval.upper) + "]",
          e.deviation ? percent(*e.deviation) : "n/a",
          to_string(e.status)};
    w_id = std::max(w_id, width(r.id));
    w_q = std::max(w_q, width(r.quantity));
    w_u = std::max(w_u, width(r.unit));
    w_p = std::max(w_p, width(r.published));
    w_r = std::max(w_r, width(r.regenerated));
    w_i = std::max(w_i, width(r.interval));
    w_d = std::max(w_d, width(r.deviation));
    rows.push_back(r);
  }
  const std::string gap = "  ";
  for (const Row& r : rows) {
    o << pad(r.id, w_id) << gap << pad(r.quantity, w_q) << gap << pad(r.unit, w_u) << gap << "published " << pad(r.published, w_p)
      << gap << "regenerated " << pad(r.regenerated, w_r) << gap << pad(r.interval, w_i) << gap
      << std::string(w_d - width(r.deviation), ' ') << r.deviation << gap << r.status << "\n";
  }
  o << "\nNotes:\n";
  int counts[4] = {0, 0, 0, 0};
  for (const TableEntry& e : entries) {
    ++counts[static_cast<int>(e.status)];
    o << "  " << e.id << ": " << e.note << "\n";
  }
  o << "\n" << entries.size() << " entries: " << counts[0] << " match, " << counts[1] << " deviates, " << counts[2]
    << " inconsistent, " << counts[3] << " unreproducible\n";
  return o.str();
}

}  // namespace fitbench::tables
