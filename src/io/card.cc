#include "fitbench/io/card.h"

#include <filesystem>
#include <set>

#include "fitbench/errors.h"
#include "fitbench/io/files.h"

namespace fitbench::io {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string type_name(const json& j) { return j.type_name(); }

class CardReader {
 public:
  explicit CardReader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& problem) const {
    throw InputError("card " + path_ + (field.empty() ? "" : ": " + field), problem);
  }

  void only_keys(const json& object, const std::string& field, const std::set<std::string>& allowed) const {
    for (const auto& [key, value] : object.items()) {
      if (allowed.count(key) == 0) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(field.empty() ? key : field + "." + key, "unknown field (allowed here: " + list + ")");
      }
    }
  }

  const json& object(const json& parent, const std::string& key, const std::string& field) const {
    const json& j = parent.at(key);
    if (!j.is_object()) fail(field, "must be a JSON object (got " + type_name(j) + ")");
    return j;
  }

  std::string string(const json& j, const std::string& field) const {
    if (!j.is_string()) fail(field, "must be a string (got " + type_name(j) + " " + j.dump() + ")");
    return j.get<std::string>();
  }

  double number(const json& j, const std::string& field) const {
    if (!j.is_number()) fail(field, "must be a number (got " + type_name(j) + " " + j.dump() + ")");
    return j.get<double>();
  }

  std::optional<double> optional_number(const json& parent, const std::string& key, const std::string& field) const {
    if (!parent.contains(key) || parent.at(key).is_null()) return std::nullopt;
    return number(parent.at(key), field);
  }

  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace

std::string default_card_path(const std::string& data_path) {
  fs::path p(data_path);
  p.replace_extension(".json");
  return p.string();
}

Card read_card(const std::string& card_path, const std::string& data_path) {
  CardReader r(card_path);
  std::error_code ec;
  if (!fs::exists(card_path, ec)) {
    if (!data_path.empty()) {
      throw InputError(data_path, "no card found: expected " + card_path +
                                      " next to the data file (or give one with --card CARD.json)");
    }
    throw InputError(card_path, "card not found");
  }
  InputFile file;
  try {
    file = read_input_file(card_path, "card", kMaxJsonFileBytes);
  } catch (const InputError& e) {
    r.fail("", e.problem());
  }

  Card card = parse_card(file.bytes, card_path, data_path);
  card.sha256 = file.sha256;
  return card;
}

Card parse_card(const std::string& text, const std::string& card_path, const std::string& data_path) {
  CardReader r(card_path);
  Card card;
  card.path = card_path;
  card.raw = parse_json(text, "card " + card_path, /*refuse_repeated_keys=*/true);
  const json& j = card.raw;
  if (!j.is_object()) r.fail("", std::string("must be a JSON object (got ") + j.type_name() + ")");
  r.only_keys(j, "", {"model", "title", "data", "columns", "constants", "parameters", "csv", "range",
                      "provenance", "notes", "noise", "refine", "global"});

  if (!j.contains("model")) r.fail("model", "missing: name the model to fit (see `fitbench models`)");
  card.model = r.string(j.at("model"), "model");
  if (j.contains("title")) {
    card.title = r.string(j.at("title"), "title");
    for (const char c : card.title) {
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
        r.fail("title", "must be one line of text (it holds a line break or another control character)");
      }
    }
  }
  if (j.contains("notes")) {
    const json& notes = j.at("notes");
    bool ok = notes.is_string() || notes.is_array();
    for (std::size_t k = 0; ok && notes.is_array() && k < notes.size(); ++k) ok = notes[k].is_string();
    if (!ok) r.fail("notes", std::string("must be a string or an array of strings (got ") + notes.type_name() + ")");
  }

  if (!data_path.empty()) {
    card.data_path = data_path;
  } else if (j.contains("data")) {
    const std::string named = r.string(j.at("data"), "data");
    if (named.empty()) r.fail("data", "is empty: name the data file, relative to the card");
    if (named.find('\0') != std::string::npos) r.fail("data", "contains a NUL character: name the data file");
    const fs::path rel = named;
    card.data_path = (fs::path(card_path).parent_path() / rel).lexically_normal().string();
  } else {
    r.fail("data", "missing: give the data file on the command line or name it in the card's \"data\" field");
  }

  if (!j.contains("columns")) r.fail("columns", "missing: map each model variable to a column of the data file");
  const json& columns = r.object(j, "columns", "columns");
  for (const auto& [var, spec] : columns.items()) {
    const std::string f = "columns." + var;
    if (!spec.is_object()) r.fail(f, "must be an object {\"column\": ..., \"unit\": ...} (got " + std::string(spec.type_name()) + ")");
    r.only_keys(spec, f, {"column", "unit", "sigma"});
    ColumnMapping m;
    if (!spec.contains("column")) r.fail(f + ".column", "missing: the header name of the column in the data file");
    m.column = r.string(spec.at("column"), f + ".column");
    if (!spec.contains("unit")) r.fail(f + ".unit", "missing: give the column's unit (\"1\" for dimensionless)");
    m.unit = r.string(spec.at("unit"), f + ".unit");
    m.sigma = r.optional_number(spec, "sigma", f + ".sigma");
    if (m.sigma && !(*m.sigma > 0.0)) r.fail(f + ".sigma", "must be > 0 (got " + spec.at("sigma").dump() + ")");
    card.columns[var] = m;
  }

  if (j.contains("constants")) {
    for (const auto& [name, spec] : r.object(j, "constants", "constants").items()) {
      const std::string f = "constants." + name;
      if (!spec.is_object()) r.fail(f, "must be an object {\"value\": ..., \"unit\": ...} (got " + std::string(spec.type_name()) + ")");
      r.only_keys(spec, f, {"value", "unit", "note"});
      if (!spec.contains("value")) r.fail(f + ".value", "missing");
      if (!spec.contains("unit")) r.fail(f + ".unit", "missing: give the constant's unit (\"1\" for dimensionless)");
      card.constants[name] = {r.number(spec.at("value"), f + ".value"), r.string(spec.at("unit"), f + ".unit")};
    }
  }

  if (j.contains("parameters")) {
    for (const auto& [name, spec] : r.object(j, "parameters", "parameters").items()) {
      const std::string f = "parameters." + name;
      if (!spec.is_object()) r.fail(f, "must be an object (got " + std::string(spec.type_name()) + ")");
      r.only_keys(spec, f, {"initial", "min", "max", "fixed", "unit"});
      ParameterOverride o;
      o.initial = r.optional_number(spec, "initial", f + ".initial");
      o.min = r.optional_number(spec, "min", f + ".min");
      o.max = r.optional_number(spec, "max", f + ".max");
      if (spec.contains("fixed")) {
        if (!spec.at("fixed").is_boolean()) r.fail(f + ".fixed", "must be true or false (got " + spec.at("fixed").dump() + ")");
        o.fixed = spec.at("fixed").get<bool>();
      }
      if (spec.contains("unit")) o.unit = r.string(spec.at("unit"), f + ".unit");
      if (o.min && o.max && *o.min > *o.max) {
        r.fail(f, "min > max (" + spec.at("min").dump() + " > " + spec.at("max").dump() + ")");
      }
      if (o.initial && o.min && *o.initial < *o.min) {
        r.fail(f + ".initial", "outside the bounds: " + spec.at("initial").dump() + " < min " + spec.at("min").dump());
      }
      if (o.initial && o.max && *o.initial > *o.max) {
        r.fail(f + ".initial", "outside the bounds: " + spec.at("initial").dump() + " > max " + spec.at("max").dump());
      }
      card.parameters[name] = o;
    }
  }

  if (j.contains("csv")) {
    const json& csv = r.object(j, "csv", "csv");
    r.only_keys(csv, "csv", {"delimiter", "skip_rows"});
    if (csv.contains("delimiter")) {
      card.csv.delimiter = parse_delimiter(r.string(csv.at("delimiter"), "csv.delimiter"),
                                           "card " + card_path + ": csv.delimiter");
    }
    if (csv.contains("skip_rows")) {
      const json& s = csv.at("skip_rows");
      if (!s.is_number_integer() || s.get<long long>() < 0 || s.get<long long>() > 1000000000LL) {
        r.fail("csv.skip_rows", "must be an integer from 0 to 1000000000 (got " + s.dump() + ")");
      }
      card.csv.skip_rows = s.get<int>();
    }
  }

  if (j.contains("range")) {
    for (const auto& [var, window] : r.object(j, "range", "range").items()) {
      const std::string f = "range." + var;
      if (!window.is_array() || window.size() != 2) {
        r.fail(f, "must be [min, max] in the column's unit, null for an open end (got " + window.dump() + ")");
      }
      std::optional<double> lo, hi;
      if (!window[0].is_null()) lo = r.number(window[0], f + "[0]");
      if (!window[1].is_null()) hi = r.number(window[1], f + "[1]");
      if (lo && hi && *lo > *hi) r.fail(f, "min > max (" + window.dump() + ")");
      card.range[var] = {lo, hi};
    }
  }

  if (j.contains("provenance")) {
    const json& p = r.object(j, "provenance", "provenance");
    card.provenance = p;
    if (!p.contains("kind")) r.fail("provenance.kind", "missing: \"measured\" or \"synthetic\"");
    const std::string kind = r.string(p.at("kind"), "provenance.kind");
    if (kind != "measured" && kind != "synthetic") {
      r.fail("provenance.kind", "must be \"measured\" or \"synthetic\" (got \"" + kind + "\")");
    }
    if (kind == "synthetic" && p.contains("truth")) {
      // Generator, seed and true values kept in a separate file that no fit reads (datasets whose card
      // must not give away what is in the data).
      if (r.string(p.at("truth"), "provenance.truth").empty()) r.fail("provenance.truth", "must name a file (got \"\")");
    } else if (kind == "synthetic") {
      if (!p.contains("generator")) {
        r.fail("provenance.generator",
               "missing: synthetic data must say how it was generated (or name the file recording it in \"truth\")");
      }
      if (!p.contains("seed")) r.fail("provenance.seed", "missing: synthetic data must record its random seed");
    }
  }
  if (j.contains("refine")) {
    const json& rf = r.object(j, "refine", "refine");
    r.only_keys(rf, "refine", {"free_decay_check"});
    if (rf.contains("free_decay_check")) {
      if (!rf.at("free_decay_check").is_boolean()) {
        r.fail("refine.free_decay_check", "must be true or false (got " + rf.at("free_decay_check").dump() + ")");
      }
      card.refine_free_decay_check = rf.at("free_decay_check").get<bool>();
    }
  }
  if (j.contains("global")) {
    const json& g = r.object(j, "global", "global");
    r.only_keys(g, "global", {"method", "seed", "max_evaluations", "basin_hits"});
    GlobalSpec spec;
    if (g.contains("method")) spec.method = r.string(g.at("method"), "global.method");
    const auto whole = [&](const char* key, long long lowest, long long highest) -> std::optional<long long> {
      if (!g.contains(key)) return std::nullopt;
      const json& v = g.at(key);
      if (!v.is_number_integer() || v.get<long long>() < lowest || v.get<long long>() > highest) {
        r.fail(std::string("global.") + key, "must be an integer from " + std::to_string(lowest) + " to " +
                                                 std::to_string(highest) + " (got " + v.dump() + ")");
      }
      return v.get<long long>();
    };
    if (g.contains("seed")) {
      const json& v = g.at("seed");
      if (!v.is_number_unsigned()) r.fail("global.seed", "must be a non-negative integer (got " + v.dump() + ")");
      spec.seed = v.get<std::uint64_t>();
    }
    if (const auto v = whole("max_evaluations", 0, 100000000)) spec.max_evaluations = static_cast<int>(*v);
    if (const auto v = whole("basin_hits", 1, 1000)) spec.basin_hits = static_cast<std::size_t>(*v);
    card.global = spec;
  }
  if (j.contains("noise")) {
    const json& nz = r.object(j, "noise", "noise");
    r.only_keys(nz, "noise", {"model", "order", "max_order", "rest", "coefficients", "sigma", "lambda"});
    NoiseSpec n;
    if (!nz.contains("model")) r.fail("noise.model", "missing: \"white\" or \"ar\"");
    n.model = r.string(nz.at("model"), "noise.model");
    if (n.model != "white" && n.model != "ar" && n.model != "ambient_forcing") {
      r.fail("noise.model", "must be \"white\", \"ar\" or \"ambient_forcing\" (got \"" + n.model + "\")");
    }
    if (n.model == "white" && nz.size() > 1) {
      r.fail("noise", "the white noise model takes no other field (got " + nz.dump() + ")");
    }
    if (n.model == "ambient_forcing") {
      r.only_keys(nz, "noise", {"model", "lambda"});
      n.lambda = r.optional_number(nz, "lambda", "noise.lambda");
      if (n.lambda && !(*n.lambda >= 0.0)) r.fail("noise.lambda", "must be >= 0 (got " + nz.at("lambda").dump() + ")");
      card.noise = n;
      return card;
    }
    const auto count = [&](const char* key, long long lo, long long hi) {
      const json& v = nz.at(key);
      if (!v.is_number_integer() || v.get<long long>() < lo || v.get<long long>() > hi) {
        r.fail(std::string("noise.") + key, "must be an integer from " + std::to_string(lo) + " to " + std::to_string(hi) +
                                                " (got " + v.dump() + ")");
      }
      return static_cast<std::size_t>(v.get<long long>());
    };
    if (nz.contains("max_order")) n.max_order = count("max_order", 1, 32);
    if (nz.contains("order")) {
      if (nz.at("order").is_string()) {
        if (nz.at("order").get<std::string>() != "bic") {
          r.fail("noise.order", "must be an integer from 0 to 32 or \"bic\" (got " + nz.at("order").dump() + ")");
        }
        n.order_by_bic = true;
      } else {
        n.order = count("order", 0, 32);
      }
    }
    if (nz.contains("rest")) {
      const json& w = nz.at("rest");
      if (!w.is_array() || w.size() != 2 || !w[0].is_number() || !w[1].is_number() || !(w[0].get<double>() < w[1].get<double>())) {
        r.fail("noise.rest", "must be [t0, t1] with t0 < t1, in the time column's unit (got " + w.dump() + ")");
      }
      n.rest = std::make_pair(w[0].get<double>(), w[1].get<double>());
    }
    if (nz.contains("coefficients")) {
      const json& c = nz.at("coefficients");
      if (!c.is_array() || c.empty()) r.fail("noise.coefficients", "must be a non-empty array of numbers a_1..a_p (got " + c.dump() + ")");
      for (std::size_t k = 0; k < c.size(); ++k) n.coefficients.push_back(r.number(c[k], "noise.coefficients[" + std::to_string(k) + "]"));
    }
    n.sigma = r.optional_number(nz, "sigma", "noise.sigma");
    if (n.sigma && !(*n.sigma > 0.0)) r.fail("noise.sigma", "must be > 0 (got " + nz.at("sigma").dump() + ")");
    if (!n.coefficients.empty() && (n.rest || nz.contains("order") || nz.contains("max_order"))) {
      r.fail("noise.coefficients", "a fixed AR model takes no \"rest\", \"order\" or \"max_order\": give either the "
                                   "coefficients or a way to estimate them");
    }
    if (n.sigma && n.coefficients.empty()) {
      r.fail("noise.sigma", "only a fixed AR model (\"coefficients\") takes a sigma; otherwise it is estimated");
    }
    if (n.model == "ar" && n.coefficients.empty() && !n.order && !n.rest) n.order_by_bic = true;
    card.noise = n;
  }
  return card;
}

}  // namespace fitbench::io
