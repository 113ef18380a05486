#include "fitbench/models/nist.h"

#include "fitbench/models/make_model.h"

namespace fitbench::models {

const std::vector<Model>& nist_models() {
  using namespace nist;
  static const std::vector<Model> models = {
      // Lower level of difficulty.
      make_model<Misra1a>(), make_model<Chwirut2>(), make_model<Chwirut1>(), make_model<Lanczos3>(),
      make_model<Gauss1>(), make_model<Gauss2>(), make_model<DanWood>(), make_model<Misra1b>(),
      // Average level of difficulty.
      make_model<Kirby2>(), make_model<Hahn1>(), make_model<Nelson>(), make_model<MGH17>(),
      make_model<Lanczos1>(), make_model<Lanczos2>(), make_model<Gauss3>(), make_model<Misra1c>(),
      make_model<Misra1d>(), make_model<Roszman1>(), make_model<ENSO>(),
      // Higher level of difficulty.
      make_model<MGH09>(), make_model<Thurber>(), make_model<BoxBOD>(), make_model<Rat42>(),
      make_model<MGH10>(), make_model<Eckerle4>(), make_model<Rat43>(), make_model<Bennett5>()};
  return models;
}

const Model* find_nist_model(const std::string& name) {
  for (const Model& m : nist_models()) {
    if (m.spec.name == name) return &m;
  }
  return nullptr;
}

}  // namespace fitbench::models
