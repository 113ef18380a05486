#pragma once
// The layout of the JSON documents fitbench writes. Every document carries
//   "schema": its kind ("fit", "refine", "tables", "nist", "run-shard", "profile"), and
//   "schema_version": the version of that kind's layout (an integer),
// and is described by schema/<kind>.schema.json (JSON Schema, draft 2020-12) in the source tree and
// under share/fitbench/schema/ once installed. A reader checks both before it reads anything else:
// a document of another kind, or of a version newer than the reader's, is refused with a message
// naming the file (the fit reader: core/fit.h, FitResult::from_json). A document without the two
// fields was written by fitbench 0.1.0 before they existed and is read as version 1.
//
// The version changes when a field is removed, renamed or changes meaning; adding an optional field
// keeps it.
namespace fitbench {

inline constexpr int kSchemaVersion = 1;

inline constexpr const char* kFitSchema = "fit";
inline constexpr const char* kRefineSchema = "refine";
inline constexpr const char* kTablesSchema = "tables";
inline constexpr const char* kNistSchema = "nist";
inline constexpr const char* kRunShardSchema = "run-shard";  // `fitbench run --shard`'s manifest
inline constexpr const char* kProfileSchema = "profile";      // `fitbench profile`'s document

// Stamps a document of `kind` (works for nlohmann::json and nlohmann::ordered_json).
template <typename Json>
void stamp_schema(Json& document, const char* kind) {
  document["schema"] = kind;
  document["schema_version"] = kSchemaVersion;
}

}  // namespace fitbench
