#pragma once
// Joint ("multi-experiment") fits: several datasets fitted at once, with parameters shared by all
// experiments (a material constant of the beam) or held per experiment (the hydrodynamic function Γ2
// of each fin of an IPMC tail, models::ParameterSpec::per_experiment).
//
// There is no second fitting engine. make_joint_problem() turns the experiments into ONE composite
// models::Model, ONE combined Dataset and ONE combined ParameterTable, so that
//     core::fit(problem.model, problem.dataset, problem.table, options)
// does the fit, statistics, covariance, identifiability, derived quantities and JSON unchanged
// (fit_joint() does that and attaches the provenance).
//
// Inputs. Each experiment is a card with its data file, loaded with its own model exactly as
// `fitbench fit` loads it (load_experiment: registry model, load_dataset, make_parameter_table, so
// with the model's data-driven guess and the card's overrides). A test, or a caller with its own
// models, passes loaded Experiments instead (e.g. a model copy with a parameter marked
// per_experiment). At least two experiments.
//
// Matching. Parameters are matched across experiments BY NAME, so experiments may use different
// models (`ipmc` for a bare beam, `ipmc_fin` for tails: both have kappa_e, alpha0, r2, …) provided
// their data layout is identical: the same inputs (names and SI units), output (name and SI unit),
// channels (names, logarithmic or not) and channel variable.
//
// Naming and order of the global parameter vector (and of the combined table and composite spec):
//   1. every shared parameter once, in order of first appearance over the experiments, each
//      experiment's in its model's spec order, under its own name ("kappa_e");
//   2. then the per-experiment parameters of experiment 1, 2, …, each in its model's spec order,
//      named "<name>[<label>]" ("Gamma2_re[ipmc_tail_1]").
// The label of an experiment is the stem of its data file (experiment_label).
//
// Combined dataset: the rows of experiment 1, then 2, …, with the variables of the common layout
// plus the variable "experiment" (kExperimentVariable) = 1-based index of the row's experiment; its
// constants map is empty (each experiment's constants live in the composite model); warnings are
// the experiments' own, prefixed "[<label>] "; rows_in_file the sum, channels the common count.
// Its card holds only the model name and a title (no files: give a joint fit make_joint_provenance,
// not make_provenance).
//
// Weights: each experiment keeps its own sigmas. When every experiment's card gives sigmas, the
// combined dataset weights each row by Dataset::row_sigma (the experiment's own row_sigma, or its
// uniform output_sigma repeated); when none does, the fit is unweighted (one residual variance for
// all experiments, estimated from all residuals). A mix is an error.
//
// Parameter settings (combined table):
//   - per-experiment parameter: the experiment's own table row (its guess and its card's overrides);
//   - shared parameter: the overrides of every card that sets one apply to it; two cards that set the
//     same field (initial, min, max, fixed; compared in SI) differently are an error. Its bounds are
//     the intersection of the experiments' table bounds (the models' physical ranges narrowed by the
//     cards); its initial value the one a card sets, else the first experiment's table value (which
//     may be that model's data-driven guess), moved inside the bounds; fixed as a card says, else as
//     in the first experiment's table.
//
// Composite model (JointProblem::model):
//   spec.name "joint(<model of experiment 1>, <model of experiment 2>, …)"; title names the labels;
//   inputs = the first model's inputs plus "experiment" [1]; output, channels, channel_variable and
//   time_series of the first model; parameters as above with units resolved (the table's), bounds,
//   default_initial = the combined table's initial value, and per_experiment set on the per-experiment
//   ones; no constants; no example (a joint model is not registered).
//   make_batch_cost(data), make_cost(data, i) and make_rows(data) accept ANY rows of the combined
//   layout, a subset in any order (cross-validation and plots pass subsets): they split the rows by
//   "experiment", build each experiment's own Observations from those rows plus that experiment's
//   constants and units, evaluate that experiment's model (its batch cost, or its ResidualRows), and
//   gather its parameters from the global vector and scatter its Jacobian columns back (the columns
//   of parameters an experiment does not use are 0 on its rows). Residual j of the block is row j of
//   `data`. make_rows is empty when some experiment's model has none (a model composed with effects).
//   derived: each experiment's derived values, named "<name>[<label>]", computed on that
//   experiment's own full Observations (the `data` argument is not used), so fit_white.cc's delta method
//   propagates the joint covariance into them. canonicalize: each experiment's, on its parameters.
//   initial_guess: none (the combined table already holds each experiment's guess).
//
// Errors (fitbench::InputError; where() is "card <path>" or "card <path>: <field>", the card being
// the later of the two involved, the message naming the other):
//   - fewer than two experiments                            where "joint"
//   - data layouts differ                                   "card B", naming card A and what differs
//   - a model has a variable called "experiment"            "card B: columns.experiment"
//   - labels (data file stems) not unique                   "card B", naming card A
//   - some cards give sigmas and others do not              "card X: columns.<output>.sigma", X the
//                                                           first card without, naming the first with
//   - two cards set a shared parameter's field differently  "card B: parameters.<name>.<field>"
//   - a parameter per experiment in one model, shared in another; a shared parameter with different
//     units in two models; shared bounds that leave no value; a card's initial outside bounds another
//     card set; every joint parameter fixed                 "card B: parameters.<name>" (or "joint")
//
// Provenance (make_joint_provenance, FitResult::provenance of a joint fit): fitbench_version and
// solver as core::make_provenance gives them, rows_in_file and rows_used (sums), channels (> 1 only),
// and "joint": {"experiments": [{"label", "card", "card_sha256", "dataset", "dataset_sha256",
// "model", "rows", "rows_in_file", "data_provenance"}, …], "shared": [names],
// "per_experiment": {"<name>": ["<name>[<label>]", …], …}}.
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/core/global.h"
#include "fitbench/core/parameter_table.h"
#include "fitbench/io/card.h"
#include "fitbench/models/model.h"

namespace fitbench::core {

// The variable of the combined dataset holding each row's experiment (1, 2, …).
inline constexpr const char* kExperimentVariable = "experiment";

// One experiment, loaded as a single fit would load it.
struct Experiment {
  models::Model model;
  Dataset dataset;
  ParameterTable table;  // for `model` and `dataset` (make_parameter_table)
};

// The card's model from the registry (InputError "card <path>: model" if unknown), its dataset and
// its parameter table, as `fitbench fit` builds them.
Experiment load_experiment(const io::Card& card);

// "runs/ipmc_tail_1.csv" -> "ipmc_tail_1": the stem of the dataset's data file.
std::string experiment_label(const Dataset& dataset);

struct JointProblem {
  std::vector<Experiment> experiments;
  std::vector<std::string> labels;  // per experiment
  models::Model model;              // the composite
  Dataset dataset;                  // the combined rows
  ParameterTable table;             // the global parameters
  std::vector<std::string> shared;  // names of the shared parameters, in global order
  // Model parameter name -> its global names, one per experiment whose model has it (experiment order).
  std::map<std::string, std::vector<std::string>> per_experiment;
  // global_index[e][k]: position in the global vector of parameter k (its model's spec order) of
  // experiment e.
  std::vector<std::vector<std::size_t>> global_index;

  // Experiment e's parameters, in its model's order, taken from a global vector.
  std::vector<double> experiment_parameters(std::size_t e, const std::vector<double>& global) const;
};

// Builds the joint problem from loaded experiments (see the header comment for every rule).
JointProblem make_joint_problem(std::vector<Experiment> experiments);
// The same from cards (each loaded with load_experiment).
JointProblem make_joint_problem(const std::vector<io::Card>& cards);

// The provenance block described above (reads the data files and cards for their SHA-256).
nlohmann::json make_joint_provenance(const JointProblem& problem, const FitOptions& options);

// core::fit of the composite with make_joint_provenance attached.
FitResult fit_joint(const JointProblem& problem, const FitOptions& options = {});
// The global stage (core/global.h) on the joint problem's composite model, dataset and table, then
// the polish; `best` gets the joint provenance as fit_joint's result does. Every free parameter,
// shared or per experiment, needs finite bounds (the models' or the cards').
GlobalResult fit_joint_global(const JointProblem& problem, const GlobalOptions& global_options,
                              const FitOptions& options = {});

}  // namespace fitbench::core
