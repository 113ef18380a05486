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

#include <cstring>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fitbench/core/fit_card.h"
#include "fitbench/core/model_catalogue.h"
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

  m.def("models", [] { return to_python(fitbench::core::model_catalogue()); },
        "The registered models: variables, parameters (units, bounds), constants, effects, noise models.");
}
