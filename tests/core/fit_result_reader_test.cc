// The fit document's reader (FitResult::from_json, read_fit_json; src/core/fit_result_reader.cc):
// every shipped fit document (fits/, and the baseline and final of every refine document) and fresh
// fits under each noise model come back from it byte for byte, the typed members it fills are those
// of the fit, and a malformed document gets its exact message.
#include "fitbench/core/fit.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "fitbench/errors.h"
#include "fitbench/io/files.h"
#include "fitbench/models/ipmc.h"
#include "fitbench/schema.h"

#include "../support/common.h"
#include "../support/example_data.h"
#include "../support/example_fit_json.h"
#include "../support/run_fitbench.h"

namespace fitbench::core {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing_support::model;

const std::string kRemedy = "; schema/fit.schema.json describes the fit document (as fitbench fit -o writes it)";

// from_json(j).to_json(), dumped as fitbench writes it.
std::string round_trip(const json& j, const std::string& source) {
  return FitResult::from_json(j, source).to_json().dump(2);
}

std::string error_of(const json& j, const std::string& source = "f.json") {
  try {
    (void)FitResult::from_json(j, source);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// Every fit document shipped in fits/ (and fits/external/): the fit files themselves, and the
// baseline and final of each refine document. Other kinds (tables) are not fits.
TEST(FitResultReader, EveryShippedFitDocumentRoundTripsByteForByte) {
  const fs::path fits = fs::path(FITBENCH_SOURCE_DIR) / "fits";
  std::vector<fs::path> files;
  for (const fs::path& dir : {fits, fits / "external"}) {
    for (const auto& entry : fs::directory_iterator(dir)) {
      if (entry.is_regular_file() && entry.path().extension() == ".json") files.push_back(entry.path());
    }
  }
  std::size_t fit_files = 0, refine_members = 0;
  for (const fs::path& path : files) {
    const std::string bytes = testing_support::read_bytes(path);
    const json j = json::parse(bytes);
    const std::string kind = j.value("schema", "");
    if (kind == kFitSchema) {
      ++fit_files;
      // The file as written: its bytes are dump(2) and a newline.
      EXPECT_EQ(read_fit_json(path.string()).to_json().dump(2) + "\n", bytes) << path;
    } else if (kind == kRefineSchema) {
      for (const char* member : {"baseline", "final"}) {
        ++refine_members;
        EXPECT_EQ(round_trip(j.at(member), path.string() + ": " + member), j.at(member).dump(2)) << path << " " << member;
      }
    } else {
      EXPECT_EQ(kind, kTablesSchema) << path << ": a document of a kind this test does not know";
    }
  }
  std::cout << "[  NOTE    ] " << fit_files << " fit files and " << refine_members
            << " fits of refine documents round-trip\n";
  EXPECT_GE(fit_files, 43u);       // 40 in fits/, ipmc_000_joint.json among them, 2 in fits/external/
  EXPECT_GE(refine_members, 84u);  // 42 refine documents
}

// The model's example grid with seeded noise, told its sigma (tests/support/example_data.h).
Dataset decay_example(std::uint64_t seed) { return testing_support::example_dataset(model("decay"), 5e-6, seed, true); }

// Round trip of a fresh fit's JSON, and the typed members its JSON does not show directly.
void expect_reads_back(const FitResult& fit) {
  const json j = fit.to_json();
  const FitResult r = FitResult::from_json(j, "fresh.json");
  EXPECT_EQ(r.to_json().dump(2), j.dump(2));
  EXPECT_EQ(r.status, fit.status);
  EXPECT_EQ(r.free_names, fit.free_names);
  ASSERT_EQ(r.noise.has_value(), fit.noise.has_value());
  if (fit.noise) {
    const NoiseModel& a = r.noise->model;
    const NoiseModel& b = fit.noise->model;
    EXPECT_EQ(a.kind, b.kind);
    EXPECT_EQ(a.ar, b.ar);
    EXPECT_EQ(a.lambda, b.lambda);
    EXPECT_EQ(a.fixed, b.fixed);
    EXPECT_EQ(a.source, b.source);
    EXPECT_EQ(r.noise->innovation_sigma_known, fit.noise->innovation_sigma_known);
    if (fit.noise->innovation_sigma_known) EXPECT_EQ(a.innovation_sigma, fit.noise->innovation_sigma);
    EXPECT_EQ(r.noise->q, fit.noise->q);
    EXPECT_EQ(r.noise->forced_variance, fit.noise->forced_variance);
  }
  ASSERT_EQ(r.diagnostics.has_value(), fit.diagnostics.has_value());
  if (fit.diagnostics) {
    EXPECT_EQ(r.diagnostics->ljung_box.p_value, fit.diagnostics->ljung_box.p_value);
    EXPECT_EQ(r.diagnostics->spectral_peak.name, "spectral_peak");
    EXPECT_EQ(r.diagnostics->report(), fit.diagnostics->report());
  }
  for (const ParameterEstimate& e : fit.parameters) {
    bool found = false;
    for (const ParameterEstimate& g : r.parameters) {
      if (g.parameter.name != e.parameter.name) continue;
      found = true;
      EXPECT_EQ(g.parameter.value, e.parameter.value) << e.parameter.name;
      EXPECT_EQ(g.parameter.lower, e.parameter.lower) << e.parameter.name;
      EXPECT_EQ(g.parameter.upper, e.parameter.upper) << e.parameter.name;
      EXPECT_EQ(g.stderr_value, e.stderr_value) << e.parameter.name;
    }
    EXPECT_TRUE(found) << e.parameter.name;
  }
  if (fit.covariance_available) EXPECT_EQ(r.covariance, fit.covariance);
  EXPECT_FALSE(r.report().empty());  // the read result's own code runs on it
}

FitResult fit_decay(Dataset ds) { return fit(model("decay"), ds, make_parameter_table(model("decay"), ds)); }

// The decay example (sigma not told) under the noise model `kind` starting from (or held at) `ar`.
Dataset under_noise(std::uint64_t seed, NoiseKind kind, const std::vector<double>& ar) {
  Dataset ds = testing_support::example_dataset(model("decay"), 5e-6, seed, false);
  ds.noise.kind = kind;
  ds.noise.ar = ar;
  ds.noise.source = "test";
  return ds;
}

TEST(FitResultReader, FreshFitsUnderEachNoiseModelReadBack) {
  {
    SCOPED_TRACE("white, weighted");
    expect_reads_back(fit_decay(decay_example(11)));
  }
  {
    SCOPED_TRACE("AR(2), fitted jointly");
    const FitResult f = fit_decay(under_noise(12, NoiseKind::kAutoregressive, {0.0, 0.0}));
    ASSERT_TRUE(f.noise.has_value());
    EXPECT_EQ(f.to_json()["noise"]["model"], "ar");
    expect_reads_back(f);
  }
  {
    SCOPED_TRACE("AR(1) held, innovation sigma known (the card's sigma beside it)");
    Dataset ds = under_noise(13, NoiseKind::kAutoregressive, {0.3});
    ds.noise.fixed = true;
    ds.noise.innovation_sigma = ds.output_sigma = 5e-6;
    ds.card_sigma = 6e-6;
    const FitResult f = fit_decay(ds);
    ASSERT_TRUE(f.noise.has_value());
    EXPECT_TRUE(f.noise->innovation_sigma_known);
    expect_reads_back(f);
  }
  {
    SCOPED_TRACE("ambient forcing");
    const FitResult f = fit_decay(under_noise(14, NoiseKind::kAmbientForcing, {}));
    ASSERT_TRUE(f.noise.has_value());
    EXPECT_EQ(f.to_json()["noise"]["model"], "ambient_forcing");
    expect_reads_back(f);
  }
  {
    SCOPED_TRACE("no covariance (x0 and v0 held at 0: nothing moves)");
    Dataset ds = decay_example(3);
    ParameterTable table = make_parameter_table(model("decay"), ds);
    for (std::size_t k : {0u, 3u}) {
      table[k].fixed = true;
      table[k].initial = table[k].value = 0.0;
    }
    const FitResult f = fit(model("decay"), ds, table);
    ASSERT_FALSE(f.covariance_available);
    expect_reads_back(f);
  }
}

// Non-finite numbers (written as null), unbounded parameters, a failed fit without diagnostics.
TEST(FitResultReader, NullsReadBackAsWhatWroteThem) {
  FitResult f = testing_support::example_fit("drag", {{"C_D", std::numeric_limits<double>::quiet_NaN(), "1", std::nullopt}});
  f.status = FitStatus::kFailed;
  f.parameters[0].parameter.lower = -std::numeric_limits<double>::infinity();
  f.parameters[0].parameter.upper = std::numeric_limits<double>::infinity();
  f.parameters[0].ci95_low = std::numeric_limits<double>::quiet_NaN();
  f.parameters[0].ci95_high = 2.0;
  f.metrics.r2 = std::numeric_limits<double>::quiet_NaN();
  const json j = f.to_json();
  EXPECT_TRUE(j["parameters"]["C_D"]["value"].is_null());
  EXPECT_TRUE(j["diagnostics"].is_null());
  const FitResult r = FitResult::from_json(j, "f.json");
  EXPECT_EQ(r.to_json().dump(2), j.dump(2));
  EXPECT_TRUE(std::isnan(r.parameters[0].parameter.value));
  EXPECT_EQ(r.parameters[0].parameter.lower, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(r.parameters[0].parameter.upper, std::numeric_limits<double>::infinity());
  EXPECT_FALSE(r.parameters[0].stderr_value);
  EXPECT_TRUE(std::isnan(*r.parameters[0].ci95_low));
  EXPECT_EQ(*r.parameters[0].ci95_high, 2.0);
  EXPECT_FALSE(r.diagnostics);
  EXPECT_EQ(r.status, FitStatus::kFailed);
}

// A document of version 1 written before the schema fields existed reads as version 1; to_json
// stamps them.
TEST(FitResultReader, ADocumentWithoutSchemaFieldsIsVersionOne) {
  json j = testing_support::example_fit_json<models::Ipmc>();
  const json stamped = j;
  j.erase("schema");
  j.erase("schema_version");
  EXPECT_EQ(round_trip(j, "old.json"), stamped.dump(2));
}

// fitbench fit --global adds `global` and `basins`: kept in `extra`, written back.
class FitResultReaderCli : public testing_support::ScratchFolderTest {};

TEST_F(FitResultReaderCli, TheGlobalStagesMembersAreKept) {
  const fs::path datasets = fs::path(FITBENCH_SOURCE_DIR) / "datasets";
  fs::copy_file(datasets / "drag_000_table1.csv", dir_ / "drag_000_table1.csv");
  json card = json::parse(testing_support::read_bytes(datasets / "drag_000_table1.json"));
  card["parameters"]["C_D"] = {{"min", 0.01}, {"max", 2.0}};  // the global stage searches a finite box
  testing_support::write_bytes(dir_ / "drag_000_table1.json", card.dump(2));
  const auto o = testing_support::run_fitbench(
      {"fit", "drag_000_table1.csv", "--global", "--max-evaluations", "200", "-q", "-o", "global.json"}, dir_, dir_);
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const std::string bytes = testing_support::read_bytes(dir_ / "global.json");
  const FitResult r = read_fit_json((dir_ / "global.json").string());
  EXPECT_TRUE(r.extra.contains("global"));
  EXPECT_TRUE(r.extra.contains("basins"));
  EXPECT_EQ(r.extra.size(), 2u);
  EXPECT_EQ(r.to_json().dump(2) + "\n", bytes);
}

// ---- exact messages -----------------------------------------------------------------------------

json drag_document() {
  return testing_support::fit_document("drag", {{"C_D", 0.12, "1", 0.01}},
                                       {{"S", 218e-4, "m^2", std::nullopt}, {"rho", 1000.0, "kg/m^3", std::nullopt}});
}

TEST(FitResultReader, AMissingMemberIsNamed) {
  json j = drag_document();
  j.erase("status");
  EXPECT_EQ(error_of(j), "f.json: status: missing" + kRemedy);
  j = drag_document();
  j["parameters"]["C_D"].erase("initial_source");
  EXPECT_EQ(error_of(j), "f.json: parameters.C_D.initial_source: missing" + kRemedy);
}

TEST(FitResultReader, AValueOfTheWrongKindIsNamedWithWhatWasFound) {
  json j = drag_document();
  j["parameters"]["C_D"]["value"] = "0.117";
  EXPECT_EQ(error_of(j), "f.json: parameters.C_D.value: must be a number or null, got \"0.117\"" + kRemedy);
  j = drag_document();
  j["status"] = "done";
  EXPECT_EQ(error_of(j), "f.json: status: must be \"converged\", \"not_converged\" or \"failed\", got \"done\"" + kRemedy);
  j = drag_document();
  j["metrics"]["n"] = 3.5;
  EXPECT_EQ(error_of(j), "f.json: metrics.n: must be a non-negative integer, got 3.5" + kRemedy);
  j = drag_document();
  j["solver"]["iterations"] = -2;
  EXPECT_EQ(error_of(j), "f.json: solver.iterations: must be an integer >= -1, got -2" + kRemedy);
  j = drag_document();
  j["covariance"]["not_identifiable"] = {"C_D", 3};
  EXPECT_EQ(error_of(j), "f.json: covariance.not_identifiable[1]: must be a string, got 3" + kRemedy);
  EXPECT_EQ(error_of(json::array({1, 2})), "f.json: must be an object, got [1,2]" + kRemedy);
}

TEST(FitResultReader, TheKindAndVersionAreCheckedFirst) {
  json j = drag_document();
  j["schema"] = "tables";
  j.erase("status");  // the kind is refused before anything else is read
  EXPECT_EQ(error_of(j), "f.json: schema: must be \"fit\", got \"tables\"; this is not a fit document (fitbench fit -o "
                         "and fitbench run write those)");
  j = drag_document();
  j["schema_version"] = 2;
  j["fitbench_version"] = j["provenance"]["fitbench_version"] = "9.0.0";
  EXPECT_EQ(error_of(j), "f.json: schema_version: must be at most 1 (the newest fit layout this fitbench reads), got 2; "
                         "read it with a fitbench as new as the one that wrote it (fitbench_version \"9.0.0\")");
  j = drag_document();
  j["schema_version"] = 0;
  EXPECT_EQ(error_of(j), "f.json: schema_version: must be an integer >= 1, got 0" + kRemedy);
  j = drag_document();
  j.erase("schema");
  EXPECT_EQ(error_of(j), "f.json: schema: missing beside schema_version; a fit document has both (one written before "
                         "fitbench stamped them has neither)");
}

TEST(FitResultReader, ARefineDocumentIsRefusedNamingItsFits) {
  const std::string path = std::string(FITBENCH_SOURCE_DIR) + "/fits/drag_000_table1.refine.json";
  try {
    (void)read_fit_json(path);
    FAIL() << "a refine document was read as a fit";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              path + ": schema: must be \"fit\", got \"refine\"; this is a refine document (fitbench refine -o), not a "
                     "fit: its members final and baseline are the fits after and before refine, each a fit document of "
                     "its own (e.g. jq .final " + path + " > final.json)");
  }
  // Its final, given explicitly, is a fit.
  const json refine = json::parse(testing_support::read_bytes(path));
  EXPECT_EQ(FitResult::from_json(refine.at("final"), path + ": final").model, refine.at("final").at("model"));
}

TEST(FitResultReader, WhatTheDocumentRepeatsMustAgree) {
  json j = drag_document();
  j["fitbench_version"] = "0.0.9";
  EXPECT_EQ(error_of(j), "f.json: fitbench_version: must be \"" + j["provenance"].value("fitbench_version", "") +
                             "\" (it repeats provenance.fitbench_version), got \"0.0.9\"" + kRemedy);
  j = drag_document();
  j["noise"]["name"] = "AR(1)";
  EXPECT_EQ(error_of(j), "f.json: noise.name: must be \"white\" (the name of noise.model), got \"AR(1)\"" + kRemedy);
  j = drag_document();
  j["covariance"]["parameters"] = {"C_D", "S"};
  EXPECT_EQ(error_of(j), "f.json: covariance.parameters[1]: must name a parameter of the document (a member of "
                         "parameters), got \"S\"" + kRemedy);
  j = drag_document();
  j["covariance"]["available"] = true;
  j["covariance"]["parameters"] = {"C_D"};
  j["covariance"]["covariance"] = {{1e-4}};
  j["covariance"]["correlation"] = {{1.0}, {0.0}};
  EXPECT_EQ(error_of(j), "f.json: covariance.correlation: must be a 1 x 1 matrix (one row per name in "
                         "covariance.parameters), got [[1.0],[0.0]]" + kRemedy);
  j["covariance"]["correlation"] = {{1.0, 0.0}};
  EXPECT_EQ(error_of(j), "f.json: covariance.correlation[0]: must be a row of 1 number, got [1.0,0.0]" + kRemedy);
  j["covariance"]["available"] = false;
  EXPECT_EQ(error_of(j), "f.json: covariance.covariance: must be null when covariance.available is false, got [[0.0001]]" +
                             kRemedy);
}

TEST(FitResultReader, NoiseCoefficientsMustMatchTheNoiseModel) {
  const json good = fit_decay(under_noise(12, NoiseKind::kAutoregressive, {0.0, 0.0})).to_json();
  json j = good;
  j["noise"]["coefficients"].erase("ar2");
  EXPECT_EQ(error_of(j), "f.json: noise.coefficients.ar2: missing: AR(2) has the coefficients ar1..ar2 (noise.order)" + kRemedy);
  j = good;
  j["noise"]["order"] = 1;
  const std::string extra = "f.json: noise.coefficients.ar2: is not a noise coefficient: AR(1) has the coefficients "
                            "ar1..ar1 (noise.order), got {";
  EXPECT_EQ(error_of(j).substr(0, extra.size()), extra);
  j = good;
  j["noise"]["name"] = "AR(3)";
  EXPECT_EQ(error_of(j), "f.json: noise.name: must be \"AR(2)\" (the name of noise.model of order noise.order), got "
                         "\"AR(3)\"" + kRemedy);
  j = good;
  j["noise"]["innovation_sigma"]["unit"] = "mm";
  EXPECT_EQ(error_of(j), "f.json: noise.innovation_sigma.unit: must be \"m\" (the output's unit, metrics.unit), got "
                         "\"mm\"" + kRemedy);
}

TEST(FitResultReader, AFileWithARepeatedKeyIsRefused) {
  const fs::path path = fs::path(::testing::TempDir()) / "fitbench_reader_repeated.json";
  std::string text = drag_document().dump(2);
  text.insert(text.find("\"model\""), "\"model\": \"decay\",\n  ");
  testing_support::write_bytes(path, text);
  try {
    (void)read_fit_json(path.string());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), path.string() + ": model: the key appears twice in the same object: keep one");
  }
  fs::remove(path);
}

}  // namespace
}  // namespace fitbench::core
