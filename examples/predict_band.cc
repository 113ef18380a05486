// Loads a parameter set (a fit JSON that fitbench wrote) and predicts the model with its uncertainty
// band, through fitbench's C++ API:
//   predict_band FIT.json X1 [X2 ...]
// X are values of the model's input variable in SI (seconds for a decay, m/s for a drag law, Hz for
// a Bode model). Prints one line per X: the input, then each output with its standard error (the
// delta method through the fit's covariance; core/predict.h). Exit 2 on bad input.
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "fitbench/core/fit.h"
#include "fitbench/core/predict.h"
#include "fitbench/errors.h"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: predict_band FIT.json X1 [X2 ...]\n";
    return fitbench::kExitBadInput;
  }
  try {
    const fitbench::core::FitResult fit = fitbench::core::read_fit_json(argv[1]);
    std::vector<double> x;
    for (int i = 2; i < argc; ++i) {
      char* end = nullptr;
      x.push_back(std::strtod(argv[i], &end));
      if (end == argv[i] || *end != '\0') throw fitbench::InputError(argv[i], "not a number");
    }
    const fitbench::core::Prediction p = fitbench::core::predict(fit, x);
    std::cout << "model " << p.model << " (" << fitbench::core::to_string(fit.status) << ")"
              << (p.band ? "" : "; no band: " + p.band_message) << "\n";
    for (std::size_t j = 0; j < x.size(); ++j) {
      std::printf("%s = %.6g %s", p.input.c_str(), x[j], p.input_unit.c_str());
      for (const auto& c : p.channels) {
        std::printf("   %s = %.6g +- %.2g %s", c.name.c_str(), c.value[j], c.stderr_value[j], c.unit.c_str());
      }
      std::printf("\n");
    }
    return fitbench::kExitSuccess;
  } catch (const fitbench::InputError& e) {
    std::cerr << "predict_band: error: " << e.what() << "\n";
    return fitbench::kExitBadInput;
  }
}
