#pragma once
// Reading a JSON document fitbench wrote, member by member: the reading counterpart of json_number.h.
// Each accessor checks the kind of one value and turns every mismatch into a fitbench::InputError
// whose `where` names the document and the member's path ("fit.json: parameters.omega.value") and
// whose problem says the rule broken, the value found and where the layout is described:
//   fit.json: metrics.n: must be a non-negative integer, got 3.5; <remedy>
//   fit.json: status: missing; <remedy>
// It never lets a nlohmann::json exception out (the readers are fuzzed, tests/fuzz). null reads as
// NaN (number_or_nan) or as no value (optional_number), as number_or_null and optional_number write
// them. Header-only, so that every layer of the library may read its part of a document.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "fitbench/errors.h"

namespace fitbench::json_read {

// The document being read: its name in messages (a file path) and the sentence that ends every
// message about it (where its layout is described).
struct Document {
  std::string source;
  std::string remedy;
};

// A value shown in a message: compact JSON, at most 80 characters, safe on a terminal.
inline std::string shown(const nlohmann::json& value) {
  std::string s = value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (s.size() > 80) s = s.substr(0, 77) + "...";
  return printable(s);
}

// One value of a document and where it sits. Holds references: the document's JSON and `Document`
// must outlive every Field made from them.
class Field {
 public:
  Field(const nlohmann::json& value, const Document& document, std::string path = "")
      : value_(&value), document_(&document), path_(std::move(path)) {}
  Field(const nlohmann::json&, Document&&, std::string = "") = delete;

  const nlohmann::json& json() const { return *value_; }
  const std::string& path() const { return path_; }
  const Document& document() const { return *document_; }
  // "<source>: <path>", or the source alone for the whole document.
  std::string where() const { return path_.empty() ? document_->source : document_->source + ": " + path_; }

  // Throws "<where>: <rule>, got <value>; <remedy>".
  [[noreturn]] void fail(const std::string& rule) const {
    throw InputError(where(), rule + ", got " + shown(*value_) + "; " + document_->remedy);
  }

  const Field& object() const {
    if (!value_->is_object()) fail("must be an object");
    return *this;
  }
  const Field& array() const {
    if (!value_->is_array()) fail("must be an array");
    return *this;
  }
  // True when this is an object with member `key`.
  bool has(const std::string& key) const { return value_->is_object() && value_->contains(key); }
  // Member `key` of this object, which must be present ("<where>.<key>: missing; <remedy>").
  Field operator[](const std::string& key) const {
    object();
    const auto it = value_->find(key);
    const std::string child = path_.empty() ? key : path_ + "." + key;
    if (it == value_->end()) throw InputError(document_->source + ": " + child, "missing; " + document_->remedy);
    return Field(*it, *document_, child);
  }
  // The members of this object, in the document's (sorted) order.
  std::vector<std::pair<std::string, Field>> members() const {
    object();
    std::vector<std::pair<std::string, Field>> out;
    for (auto it = value_->begin(); it != value_->end(); ++it) {
      out.emplace_back(it.key(), Field(it.value(), *document_, path_.empty() ? it.key() : path_ + "." + it.key()));
    }
    return out;
  }
  // The elements of this array.
  std::vector<Field> elements() const {
    array();
    std::vector<Field> out;
    for (std::size_t i = 0; i < value_->size(); ++i) {
      out.emplace_back((*value_)[i], *document_, path_ + "[" + std::to_string(i) + "]");
    }
    return out;
  }

  std::string string() const {
    if (!value_->is_string()) fail("must be a string");
    return value_->get<std::string>();
  }
  bool boolean() const {
    if (!value_->is_boolean()) fail("must be true or false");
    return value_->get<bool>();
  }
  // A JSON number (integer or not).
  double number() const {
    if (!value_->is_number()) fail("must be a number");
    return value_->get<double>();
  }
  // A number, or null read as NaN (how number_or_null writes NaN and infinities).
  double number_or_nan() const {
    if (value_->is_null()) return std::numeric_limits<double>::quiet_NaN();
    if (!value_->is_number()) fail("must be a number or null");
    return value_->get<double>();
  }
  // A number, or null read as no value (how optional_number writes an absent value).
  std::optional<double> optional_number() const {
    if (value_->is_null()) return std::nullopt;
    if (!value_->is_number()) fail("must be a number or null");
    return value_->get<double>();
  }
  // A non-negative integer (3.0 is not one: fitbench writes counts as integers).
  std::size_t count() const {
    const bool non_negative = value_->is_number_unsigned() ||
                              (value_->is_number_integer() && value_->get<std::int64_t>() >= 0);
    if (!non_negative) fail("must be a non-negative integer");
    const std::uint64_t v = value_->get<std::uint64_t>();
    if (v > std::numeric_limits<std::size_t>::max()) fail("must be a non-negative integer that fits in size_t");
    return static_cast<std::size_t>(v);
  }
  // An integer >= `lowest` that fits in an int.
  int integer(int lowest) const {
    if (!value_->is_number_integer()) fail("must be an integer >= " + std::to_string(lowest));
    const bool too_large = value_->is_number_unsigned()
                               ? value_->get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<int>::max())
                               : value_->get<std::int64_t>() > std::numeric_limits<int>::max();
    if (too_large) fail("must be an integer of at most " + std::to_string(std::numeric_limits<int>::max()));
    if (!value_->is_number_unsigned() && value_->get<std::int64_t>() < lowest) {
      fail("must be an integer >= " + std::to_string(lowest));
    }
    return value_->get<int>();
  }
  // An array of strings.
  std::vector<std::string> strings() const {
    if (!value_->is_array()) fail("must be an array of strings");
    std::vector<std::string> out;
    for (const Field& e : elements()) out.push_back(e.string());
    return out;
  }

 private:
  const nlohmann::json* value_;
  const Document* document_;
  std::string path_;
};

}  // namespace fitbench::json_read
