#pragma once
// `fitbench fit --from FIT.json`: parameters one experiment identified, taken into the fit of
// another as fixed values — e.g. the IPMC's in-water ω1 and ζ1 from a free-vibration (`decay`) fit,
// fixed in the Bode fit of the same beam (models::ParameterSpec::from_fit names the source, e.g.
// "decay.omega" for ipmc's omega1).
//
// Rules (each an InputError whose `where` is "<path>: <field>"):
//   - the JSON's `model` must be one that some parameter of the target model takes values from;
//     the message lists which ("omega1 <- decay.omega, zeta1 <- decay.zeta");
//   - its `status` must be "converged";
//   - each source parameter must be present with a finite `value`, inside the target parameter's
//     bounds.
// Before these, the file must be a whole fit document (core::FitResult::from_json, core/fit.h).
// What is copied: the value (SI: both sides store SI), as initial and value, fixed, with
// initial_source "from <path>". The source's standard error is NOT propagated into the new fit's
// uncertainties (the value is held fixed); it is recorded in the returned provenance, which the
// caller stores under provenance.from: {"file", "sha256", "model", "parameters": {name: {"source",
// "value", "stderr", "unit"}}}.
#include <string>

#include <nlohmann/json.hpp>

#include "fitbench/core/fit.h"
#include "fitbench/core/parameter_table.h"
#include "fitbench/models/model.h"

namespace fitbench::core {

// `fit` is the fit read from `path` (FitResult::from_json: a whole fit document), whose bytes have the
// SHA-256 `sha256` (io::read_input_file).
nlohmann::json take_from_fit(const models::Model& model, ParameterTable& table, const FitResult& fit,
                             const std::string& path, const std::string& sha256);
// The same from the JSON parsed from `path`: take_from_fit(..., FitResult::from_json(fit, path), ...).
nlohmann::json take_from_fit(const models::Model& model, ParameterTable& table, const nlohmann::json& fit,
                             const std::string& path, const std::string& sha256);

}  // namespace fitbench::core
