// The Python module `fitbench`: the library's fit, refine, predict and model catalogue, returning
// the JSON documents `fitbench fit -o`, `fitbench refine -o` and `fitbench models --json` write, as
// Python objects (dicts, lists, floats; null as None).
//
//   fitbench.fit(card, data=None)      -> dict   the fit JSON (schema/fit.schema.json)
//   fitbench.refine(card, data=None)   -> dict   the refine JSON (schema/refine.schema.json)
//   fitbench.predict(fit, x)           -> dict   the model at x with its 1-sigma band (core/predict.h)
//   fitbench.models()                  -> list   the registered models (as `fitbench models --json`)
//   fitbench.__version__, fitbench.schema_version
//
// `card` is a card's path (str or os.PathLike) or the card itself as a dict. `data` is None (the
// data file next to the card, or the card's "data" field), a data file's path, or a dict mapping the
// card's column names to equal-length sequences of numbers (numpy arrays): then the card's "columns"
// and units apply as to a file, and the provenance names "<arrays>" with the SHA-256 of the values.
// `fit` is a fit JSON's path or a fit document (a dict as fitbench.fit returns). Bad input raises
// ValueError with fitbench's message (the file, line or field, the rule broken); a fit that fails is
// a document whose "status" says so, never an exception.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fitbench/core/fit_card.h"
#include "fitbench/core/model_catalogue.h"
#include "fitbench/models/registry.h"
#include "fitbench/core/predict.h"
#include "fitbench/errors.h"
#include "fitbench/io/card.h"
#include "fitbench/io/data_next_to_card.h"
#include "fitbench/io/files.h"
#include "fitbench/io/table.h"
#include "fitbench/refine/refine.h"
#include "fitbench/schema.h"
#include "fitbench/version.h"

namespace py = pybind11;
using nlohmann::json;

namespace {

// JSON <-> Python through the json module: the same numbers (shortest round-trip repr both ways).
py::object to_python(const json& document) { return py::module_::import("json").attr("loads")(document.dump()); }

json from_python(const py::handle& object, const std::string& what) {
  try {
    return json::parse(py::module_::import("json").attr("dumps")(object, py::arg("allow_nan") = false).cast<std::string>());
  } catch (const py::error_already_set& e) {
    throw fitbench::InputError(what, std::string("not representable as JSON: ") + e.what());
  }
}

bool is_path(const py::handle& object) {
  return py::isinstance<py::str>(object) || py::hasattr(object, "__fspath__");
}

std::string path_of(const py::handle& object) {
  return py::module_::import("os").attr("fspath")(object).cast<std::string>();
}

// A dict of column name -> numbers as the table a CSV file with those columns would give.
fitbench::io::Table table_of(const py::dict& columns) {
  fitbench::io::Table table;
  table.path = "<arrays>";
  table.header_line = 1;
  std::string bytes;
  std::size_t rows = 0;
  bool first = true;
  for (const auto& [key, values] : columns) {
    const std::string name = py::str(key).cast<std::string>();
    std::vector<double> column;
    try {
      column = py::module_::import("numpy").attr("asarray")(values, py::arg("dtype") = "float64").attr("ravel")()
                   .attr("tolist")().cast<std::vector<double>>();
    } catch (const py::error_already_set& e) {
      throw fitbench::InputError("data[" + name + "]", std::string("not a sequence of numbers: ") + e.what());
    }
    if (!first && column.size() != rows) {
      throw fitbench::InputError("data[" + name + "]", "has " + std::to_string(column.size()) + " values, the first column " +
                                                        std::to_string(rows) + ": give every column the same length");
    }
    rows = column.size();
    first = false;
    table.headers.push_back(name);
    bytes += name + '\0';
    bytes.append(reinterpret_cast<const char*>(column.data()), column.size() * sizeof(double));
    table.columns.push_back(std::move(column));
  }
  if (table.headers.empty() || rows == 0) throw fitbench::InputError("data", "no columns or no rows");
  for (std::size_t i = 0; i < rows; ++i) table.line_numbers.push_back(static_cast<int>(i) + 2);
  table.sha256 = fitbench::io::sha256_hex(bytes);
  return table;
}

// The card, and the table when the data are arrays.
struct Input {
  fitbench::io::Card card;
  std::optional<fitbench::io::Table> table;
};

Input read_input(const py::object& card, const py::object& data) {
  std::string data_path;
  if (!data.is_none()) data_path = is_path(data) ? path_of(data) : "<arrays>";
  Input in;
  if (is_path(card)) {
    const std::string card_path = path_of(card);
    // As `fitbench run`: the data file next to the card, else the card's "data" field.
    if (data.is_none()) data_path = fitbench::io::data_next_to_card(card_path);
    in.card = fitbench::io::read_card(card_path, data_path);
  } else if (py::isinstance<py::dict>(card)) {
    const std::string text = from_python(card, "card").dump(2) + "\n";
    in.card = fitbench::io::parse_card(text, "<card>", data_path);
    in.card.sha256 = fitbench::io::sha256_hex(text);
  } else {
    throw fitbench::InputError("card", "give a card's path or the card as a dict");
  }
  if (!data.is_none() && !is_path(data)) {
    if (!py::isinstance<py::dict>(data)) throw fitbench::InputError("data", "give a data file's path or a dict of columns");
    in.table = table_of(data.cast<py::dict>());
    in.card.data_path = "<arrays>";
  }
  return in;
}

// fitbench's errors as Python's: bad input is a ValueError with the message the command line prints.
template <typename F>
py::object guarded(F&& f) {
  try {
    return f();
  } catch (const fitbench::InputError& e) {
    throw py::value_error(fitbench::printable(e.what()));
  }
}

// A card's least-squares cost as a function of its free parameters, for other optimisers (e.g.
// scipy's differential_evolution, tools/swimmer_de.py): cost(x) = ½ Σ w_i r_i², what fitbench's
// global stage and Ceres minimise (core/global.h), +inf where the model refuses x. `evaluations`
// counts the calls.
class Objective {
 public:
  explicit Objective(const Input& in) {
    model_ = &fitbench::models::Registry::instance().require(in.card.model, "card " + in.card.path + ": model");
    dataset_ = fitbench::core::load_dataset(in.card, *model_, in.table ? &*in.table : nullptr);
    table_ = fitbench::core::make_parameter_table(*model_, dataset_);
    cost_ = std::make_unique<fitbench::core::LeastSquaresCost>(*model_, dataset_);
    for (std::size_t k = 0; k < table_.size(); ++k) {
      if (!table_[k].fixed) free_.push_back(k);
    }
  }
  double operator()(const std::vector<double>& x) {
    if (x.size() != free_.size()) {
      throw fitbench::InputError("x", "needs " + std::to_string(free_.size()) + " values, one per free parameter");
    }
    ++evaluations_;
    std::vector<double> p(table_.size());
    for (std::size_t k = 0; k < table_.size(); ++k) p[k] = table_[k].initial;
    for (std::size_t j = 0; j < free_.size(); ++j) p[free_[j]] = x[j];
    return (*cost_)(p);
  }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (std::size_t k : free_) out.push_back(table_[k].name);
    return out;
  }
  std::vector<std::pair<double, double>> bounds() const {
    std::vector<std::pair<double, double>> out;
    for (std::size_t k : free_) out.emplace_back(table_[k].lower, table_[k].upper);
    return out;
  }
  std::vector<double> start() const {
    std::vector<double> out;
    for (std::size_t k : free_) out.push_back(table_[k].initial);
    return out;
  }
  long evaluations() const { return evaluations_; }

 private:
  const fitbench::models::Model* model_ = nullptr;
  fitbench::core::Dataset dataset_;
  fitbench::core::ParameterTable table_;
  std::unique_ptr<fitbench::core::LeastSquaresCost> cost_;
  std::vector<std::size_t> free_;
  long evaluations_ = 0;
};

}  // namespace

PYBIND11_MODULE(fitbench, m) {
  m.doc() = "fitbench: identify the parameters of physical models of biomimetic swimming robots";
  m.attr("__version__") = fitbench::kVersion;
  m.attr("schema_version") = fitbench::kSchemaVersion;

  m.def(
      "fit",
      [](const py::object& card, const py::object& data) {
        return guarded([&] {
          const Input in = read_input(card, data);
          const fitbench::core::CardFit out =
              fitbench::core::fit_card(in.card, {}, nullptr, "", in.table ? &*in.table : nullptr);
          return to_python(out.document);
        });
      },
      py::arg("card"), py::arg("data") = py::none(),
      "Fit the model a card names to its data; returns the fit JSON (as fitbench fit -o writes it) as a dict.");

  m.def(
      "refine",
      [](const py::object& card, const py::object& data) {
        return guarded([&] {
          const Input in = read_input(card, data);
          return to_python(fitbench::refine::refine_card(in.card, {}, in.table ? &*in.table : nullptr).to_json());
        });
      },
      py::arg("card"), py::arg("data") = py::none(),
      "Fit, trace the residual's structure to a missing effect, add it; returns the refine JSON as a dict.");

  m.def(
      "predict",
      [](const py::object& fit, const py::object& x) {
        return guarded([&] {
          json document;
          std::string source = "<fit>";
          if (is_path(fit)) {
            source = path_of(fit);
            document = fitbench::io::parse_json(
                fitbench::io::read_input_file(source, "fit JSON", fitbench::io::kMaxJsonFileBytes).bytes, source);
          } else {
            document = from_python(fit, "fit");
          }
          const std::vector<double> at =
              py::module_::import("numpy").attr("asarray")(x, py::arg("dtype") = "float64").attr("ravel")().attr("tolist")()
                  .cast<std::vector<double>>();
          return to_python(fitbench::core::predict(fitbench::core::FitResult::from_json(document, source), at).to_json());
        });
      },
      py::arg("fit"), py::arg("x"),
      "The fitted model at the inputs x (SI) with the delta-method standard error of each prediction.");

  py::class_<Objective>(m, "Objective",
                        "A card's cost 1/2 sum w r^2 as a function of its free parameters (SI), for other optimisers.")
      .def(py::init([](const py::object& card, const py::object& data) {
             try {
               return std::make_unique<Objective>(read_input(card, data));
             } catch (const fitbench::InputError& e) {
               throw py::value_error(fitbench::printable(e.what()));
             }
           }),
           py::arg("card"), py::arg("data") = py::none())
      .def("__call__", [](Objective& o, const std::vector<double>& x) { return guarded([&] { return py::float_(o(x)); }); })
      .def_property_readonly("names", &Objective::names, "the free parameters, in order")
      .def_property_readonly("bounds", &Objective::bounds, "(lower, upper) of each free parameter, SI")
      .def_property_readonly("start", &Objective::start, "the card's (or the model's) start of each free parameter")
      .def_property_readonly("evaluations", &Objective::evaluations, "calls so far");

  m.def("models", [] { return to_python(fitbench::core::model_catalogue()); },
        "The registered models: variables, parameters (units, bounds), constants, effects, noise models.");
}
