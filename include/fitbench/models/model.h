#pragma once
// What a model is, as the rest of fitbench sees it.
//
// A model is written as ONE header under include/fitbench/models/ holding a plain struct: the
// struct's fields are one observation (its input and output values, in SI) plus the constants the
// equation needs; its templated `operator()(const T* p, T* residual)` computes
//     residual = prediction(inputs; p, constants) - observed output
// for Ceres autodiff, with all parameters in ONE block `p` in the order the spec lists them.
// The struct also provides, as static members:
//     static ModelSpec spec();                                        // names, units, bounds, example
//     static Drag observation(const Observations& data, std::size_t i); // row i of a dataset
// and optionally
//     static std::vector<double> initial_guess(const Observations&);  // data-driven start, SI
//                                                                      // (empty: no estimate found)
//     static void canonicalize(std::vector<double>& p);               // e.g. wrap a phase
//     static std::vector<CandidateExperiment> candidate_experiments(const Observations&);
//         // experiments it can simulate beyond the dataset (core/experiment_design.h)
//     static std::vector<DerivedValue> derived(const std::vector<double>& p, const Observations&);
//     bool residual_and_jacobian(const double* p, double* residual, double* jacobian_row) const;
//         // the residual (equal to operator()'s with doubles) and its Jacobian row in closed form,
//         // which the batch residual block then uses instead of Jets where speed matters (decay);
//         // the conformance test holds it to the Jets
//     static bool evaluate_rows(const std::vector<M>& rows, const double* p, double* residuals,
//                               double* jacobian);
//         // all rows of the batch block at once (jacobian: rows × parameters, row-major, or null),
//         // for rows that share costly work (the swimmer's rows at one operating point share an
//         // orbit); every row's values must equal operator()'s, which the conformance test checks
// One line in its family's src/models/registry_<family>.cc registers it (`registry.add<Drag>()`); the conformance test
// then covers it automatically.
//
// Physics only: a residual functor knows nothing of weights, sigmas, robust losses or solvers.
// The fitting layer (fitbench/core) applies those.
#include <cstddef>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ceres {
class CostFunction;
}

namespace fitbench::models {

class ResidualRows;  // residual_rows.h

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// A data variable of the model (a column of the data file).
struct VariableSpec {
  std::string name;         // e.g. "U"
  std::string si_unit;      // e.g. "m/s"; empty: any unit, converted to its coherent SI unit on load
  std::string description;  // e.g. "towing speed"
  // For a channel (ModelSpec::channels) only: the model's residual for this channel is
  // ln(prediction) − ln(observation) [1], not prediction − observation. The loader then requires
  // every value > 0 and turns the column's sigma σ into the residual's σ/|y| row by row, and
  // predictions are observation · e^{residual}. (Used for magnitudes spanning decades, e.g. a Bode
  // magnitude, where differences would let the largest values dominate.)
  bool logarithmic = false;
  // For a channel only: the card may leave it unmapped (a dataset that did not measure it); its rows
  // are then absent. Rows keep their channel number from the spec's order whichever channels are
  // mapped. At least one channel must be mapped.
  bool optional = false;
};

// A parameter to identify. Bounds encode the physics (signs, ranges); the card may narrow them.
struct ParameterSpec {
  std::string name;         // e.g. "C_D"
  std::string unit;         // SI unit; "{y}" stands for the SI unit of variable y (free-dimension models)
  double default_initial;   // used when the model has no data-driven guess and the card gives none
  double lower = -kInf;
  double upper = kInf;
  std::string description;
  // Held at default_initial unless the card frees it ("fixed": false), e.g. a phase a paper sets to 0.
  bool fixed = false;
  // In a joint fit of several experiments (core/joint.h), a property of each experiment (e.g. the
  // hydrodynamic function of each fin) rather than shared by all (e.g. a material constant).
  bool per_experiment = false;
  // "<model>.<parameter>", e.g. "decay.omega": `fitbench fit --from FIT.json` with a fit of that
  // model copies that parameter's value here and holds it fixed (core/take_from.h). Empty: none.
  std::string from_fit{};
  // A level of the output itself (a sensor offset, a rest level): `fitbench refine` does not add an
  // effect that moves it outside the range of the data (refine.h, guards).
  bool output_level = false;
  // An angle whose bounds are one turn, not a physical limit (the effect's canonicalize wraps it):
  // ending at such a bound is not a reason to reject a fit.
  bool periodic = false;
  // A property of the one record rather than of the physical system: its initial state, a sensor's
  // offset. `fitbench run`'s summary names the physics and leaves these out of its headline.
  bool record_property = false;
};

// A known constant the equation needs, given in the card (`constants`), converted to SI.
struct ConstantSpec {
  std::string name;         // e.g. "rho"
  std::string si_unit;      // e.g. "kg/m^3"
  bool required = true;     // optional constants enable derived quantities only
  std::string description;
  bool positive = true;     // the card's value must be > 0 (a length, a density, ...)
};

// A typical configuration, used by `fitbench synth` defaults and by the conformance tests.
struct ExampleSpec {
  std::vector<double> parameters;           // SI, in parameter order
  std::map<std::string, double> constants;  // SI
  double input_min = 0.0, input_max = 1.0;  // range of the (first) input variable, SI
  std::size_t points = 50;
  std::string output_unit;                  // SI unit of the output for free-dimension models
  // A model with several inputs lists its example operating points instead of a range (input name →
  // values, all the same length; `input_min`, `input_max` and `points` then unused).
  std::map<std::string, std::vector<double>> rows;
  // A multi-output model whose channels differ in unit and size: a typical std. dev. of each channel
  // (SI, in channel order), with which the conformance tests weight the example's rows, as a card's
  // sigmas would. Empty: unweighted.
  std::vector<double> channel_sigma;
};

struct ModelSpec {
  std::string name;       // registry key, used in cards: "model": "<name>"
  std::string title;      // one line
  std::string equation;   // plain-text equation
  std::string reference;  // paper and equation number
  std::vector<VariableSpec> inputs;
  VariableSpec output;    // one response per row
  // Several responses measured together, one file column each (e.g. the angles of three links):
  // `output` is then measured in each of `channels`, the card maps every CHANNEL name (not the
  // output's) to a column, and the loader stacks them, channel after channel: file row r of channel
  // c becomes a row with the inputs of r, output = that column's value, and the variable
  // `channel_variable` = c + 1 (1, 2, …), from which the model reads which response a row is.
  // All channels share the output's unit dimension, unless every channel declares its own si_unit
  // (e.g. a Bode magnitude in m/V and a phase in rad; the output's si_unit is then the unit of the
  // residuals, "1" for log-magnitude and radians). Channels may carry different sigmas: the rows are
  // then weighted per row (core::Dataset::row_sigma). Empty: the usual single output column.
  std::vector<VariableSpec> channels;
  std::string channel_variable;  // e.g. "link"; required when channels is not empty
  std::vector<ParameterSpec> parameters;
  std::vector<ConstantSpec> constants;
  ExampleSpec example;
  // True when the (first) input is time and the rows are samples of one record: diagnostics then
  // look for periodic residuals, and cross-validation holds out contiguous blocks of time.
  bool time_series = false;
};

// A dataset in SI, as models see it: variables by name (all the same length) and constants.
struct Observations {
  std::map<std::string, std::vector<double>> variables;
  std::map<std::string, double> constants;
  std::map<std::string, std::string> units;  // SI unit of each variable (resolves "{y}")

  std::size_t size() const { return variables.empty() ? 0 : variables.begin()->second.size(); }
  const std::vector<double>& variable(const std::string& name) const { return variables.at(name); }
  double constant(const std::string& name) const { return constants.at(name); }
  bool has_constant(const std::string& name) const { return constants.count(name) != 0; }
  // Rows [begin, end) of every variable, with all constants and units.
  Observations rows(std::size_t begin, std::size_t end) const {
    Observations slice;
    slice.constants = constants;
    slice.units = units;
    for (const auto& [name, values] : variables) {
      slice.variables[name].assign(values.begin() + static_cast<std::ptrdiff_t>(begin),
                                   values.begin() + static_cast<std::ptrdiff_t>(end));
    }
    return slice;
  }
};

// A quantity derived from the fitted parameters (and constants). Uncertainty is propagated by the
// fitting layer (delta method through the covariance); the model only computes the value.
struct DerivedValue {
  std::string name;
  double value;
  std::string unit;
  std::string description;
  // Shown next to the fitted parameters in `fitbench run`'s summary (e.g. a decay's damped period).
  bool headline = false;
};

// An experiment the model can simulate, proposed to a user whose data leave directions of the
// parameters free (core/experiment_design.h ranks them): rows with the model's input variables (and
// the channel variable for a multi-output model), no output column needed.
struct CandidateExperiment {
  std::string name;         // short, e.g. "yaw_d0.07"
  std::string description;  // what to measure where, e.g. "head yaw amplitude at d = 0.07 m, w = 3.6…14 rad/s"
  Observations rows;        // the operating points, SI (constants: the dataset's)
  // Standard deviation of one measurement of each row, SI of its channel; empty: the dataset's
  // output sigma for its channel (or the fit's residual scale when the dataset has none).
  std::vector<double> sigma;
};

// The type-erased model the registry holds. Built from a model struct by make_model<M>().
struct Model {
  ModelSpec spec;
  // Residual block for row i: one residual, one parameter block of size spec.parameters.size().
  // The caller owns the returned object (or hands it to a ceres::Problem).
  std::function<ceres::CostFunction*(const Observations&, std::size_t)> make_cost;
  // All rows as one residual block (residual i = row i), same parameter block; what the fitting
  // layer uses. Equal, row by row, to make_cost (tests/models/conformance_test.cc checks it).
  std::function<ceres::CostFunction*(const Observations&)> make_batch_cost;
  // All rows as a ResidualRows (values and DiffJets), what effect.h composes models from.
  std::function<std::unique_ptr<ResidualRows>(const Observations&)> make_rows;
  // Data-driven initial values (SI, parameter order); empty function when the model has none.
  std::function<std::vector<double>(const Observations&)> initial_guess;
  // Derived quantities; returns an empty vector when the constants they need are absent.
  std::function<std::vector<DerivedValue>(const std::vector<double>&, const Observations&)> derived;

  // Maps parameters to their canonical representative (e.g. a phase into (−π, π]) without
  // changing any prediction; empty function when the model has no such symmetry.
  std::function<void(std::vector<double>&)> canonicalize;

  // Experiments the model can simulate beyond the dataset (its other channels, other operating
  // points), built from the dataset; empty function: the fitting layer proposes generic ones.
  std::function<std::vector<CandidateExperiment>(const Observations&)> candidate_experiments;

  // True when the batch block's Jacobian comes from the struct's residual_and_jacobian, not Jets.
  bool closed_form_jacobian = false;
  // True when row i's residual depends on row i alone (a model struct's rows; not an effect
  // integrated along the record, a noise model's innovations or a joint fit): the fitting layer may
  // then give Ceres a long record as several batch blocks of consecutive rows, whose residuals and
  // Jacobian rows equal the whole block's (the conformance test checks it). Whoever replaces
  // make_batch_cost with one whose rows depend on each other sets it false.
  bool rows_independent = false;

  std::size_t num_parameters() const { return spec.parameters.size(); }
  // The model's prediction for row i (residual + observed output, or observed · e^{residual} on a
  // logarithmic channel; the output column must exist, with any positive placeholder values, e.g.
  // ones when synthesising data).
  double predict(const Observations& data, std::size_t i, const std::vector<double>& p) const;
  // The predictions of every row of `data` from one evaluation of the batch residual block (what
  // the fit evaluates), with the output column set to the null observation (0, or 1 on a logarithmic
  // channel) internally; `data` needs no output column. With `jacobian` not null, it gets
  // ∂prediction_i/∂p_k row-major (rows × num_parameters()). All NaN when the model refuses `p`.
  std::vector<double> predict(Observations data, const std::vector<double>& p, std::vector<double>* jacobian) const;
  // True when row i belongs to a logarithmic channel (VariableSpec::logarithmic).
  bool logarithmic_row(const Observations& data, std::size_t i) const;
  // Index of a parameter by name, or -1.
  int parameter_index(const std::string& name) const;
};

}  // namespace fitbench::models
