#pragma once
// The 27 NIST StRD nonlinear-regression models (https://www.itl.nist.gov/div898/strd/nls/nls_main.shtml),
// as residual functors in the shape of every fitbench model (see model.h): one struct per NIST
// dataset, named after it, whose spec().name is the NIST dataset name ("Misra1a", "MGH09", ...).
//
// They are NOT physical models: they are not in the registry (`fitbench models` does not list them
// and cards cannot name them). They exist to check the fitting layer against certified results:
// io/nist.h reads a problem file, core/nist_run.h fits it. nist_models() lists them all and
// find_nist_model() finds one by its dataset name.
//
// Conventions (all models):
//   variables   x [1] (input; Nelson: x1, x2) and y [1] (output): the NIST columns, unitless
//   parameters  b1 .. bk [1], unbounded, in the NIST order (default initial value 1: use the
//               file's starting values, io::NistProblem::start)
//   residual    prediction − observation, i.e. f(x; b) − y (NIST writes y = f(x; b) + e; the sum of
//               squares is the same). Nelson's response is log y: residual = f(x1, x2; b) − log(y).
// Equations, as written in the NIST files ("**" is a power, [ ] are parentheses):
//   Misra1a, BoxBOD      y = b1*(1-exp[-b2*x])
//   Misra1b              y = b1 * (1-(1+b2*x/2)**(-2))
//   Misra1c              y = b1 * (1-(1+2*b2*x)**(-.5))
//   Misra1d              y = b1*b2*x*((1+b2*x)**(-1))
//   Chwirut1, Chwirut2   y = exp[-b1*x]/(b2+b3*x)
//   Lanczos1, 2, 3       y = b1*exp(-b2*x) + b3*exp(-b4*x) + b5*exp(-b6*x)
//   Gauss1, 2, 3         y = b1*exp( -b2*x ) + b3*exp( -(x-b4)**2 / b5**2 ) + b6*exp( -(x-b7)**2 / b8**2 )
//   DanWood              y = b1*x**b2
//   Kirby2               y = (b1 + b2*x + b3*x**2) / (1 + b4*x + b5*x**2)
//   Hahn1, Thurber       y = (b1 + b2*x + b3*x**2 + b4*x**3) / (1 + b5*x + b6*x**2 + b7*x**3)
//   Nelson               log[y] = b1 - b2*x1 * exp[-b3*x2]
//   MGH17                y = b1 + b2*exp[-x*b4] + b3*exp[-x*b5]
//   Roszman1             y = b1 - b2*x - arctan[b3/(x-b4)]/pi, pi = 3.141592653589793238462643383279
//                        (the principal value of arctan, in (−π/2, π/2): NOT atan2(b3, x-b4),
//                        which adds π since x − b4 < 0 throughout the data, shifting b1 by +1)
//   ENSO                 y = b1 + b2*cos( 2*pi*x/12 ) + b3*sin( 2*pi*x/12 )
//                               + b5*cos( 2*pi*x/b4 ) + b6*sin( 2*pi*x/b4 )
//                               + b8*cos( 2*pi*x/b7 ) + b9*sin( 2*pi*x/b7 )
//   MGH09                y = b1*(x**2+x*b2) / (x**2+x*b3+b4)
//   Rat42                y = b1 / (1+exp[b2-b3*x])
//   MGH10                y = b1 * exp[b2/(x+b3)]
//   Eckerle4             y = (b1/b2) * exp[-0.5*((x-b3)/b2)**2]
//   Rat43                y = b1 / ((1+exp[b2-b3*x])**(1/b4))
//   Bennett5             y = b1 * (b2+x)**(-1/b3)
// Integer powers are written as products (x**2 = x*x, (..)**(-2) = 1/(..)²) and (..)**(-.5) as
// 1/sqrt(..): the same functions as NIST's, with less rounding than pow(). Every equation is
// checked in tests/models/nist_test.cc: at the certified values the residual sum of squares over
// each file is the certified one to 10 digits (Lanczos1 aside: its certified sum, 1.4e-25, is
// rounding level).
#include <cmath>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "fitbench/constants.h"
#include "fitbench/models/model.h"

namespace fitbench::models {

// Every NIST model, in the order of the NIST web page (lower, average, higher difficulty).
const std::vector<Model>& nist_models();
// The model of NIST dataset `name` ("Misra1a"), or nullptr.
const Model* find_nist_model(const std::string& name);

namespace nist {

// pi as the Roszman1 file gives it (3.141592653589793238462643383279), rounded to double; ENSO's
// 2*pi*x/12 uses the same value.
using fitbench::kPi;
static_assert(kPi == 3.141592653589793238462643383279, "the files' pi rounds to fitbench::kPi");

// The spec every NIST model shares: name, difficulty, equation, k parameters b1..bk, inputs.
inline ModelSpec make_spec(const std::string& name, const std::string& difficulty, const std::string& equation,
                           int num_parameters, std::vector<VariableSpec> inputs = {{"x", "1", "predictor"}},
                           VariableSpec output = {"y", "1", "response"}) {
  ModelSpec s;
  s.name = name;
  s.title = "NIST StRD nonlinear regression " + name + " (" + difficulty + " level of difficulty)";
  s.equation = equation;
  s.reference = "NIST Statistical Reference Datasets, nonlinear regression, " + name + ".dat";
  s.inputs = std::move(inputs);
  s.output = std::move(output);
  for (int k = 1; k <= num_parameters; ++k) {
    const std::string b = "b" + std::to_string(k);
    s.parameters.push_back({b, "1", 1.0, -kInf, kInf, "NIST parameter " + b});
  }
  s.example.points = 0;  // no example grid: the data are NIST's
  return s;
}

// One observation with a single predictor x; Derived is the model struct.
template <typename Derived>
struct SinglePredictor {
  double x = 0.0;  // predictor
  double y = 0.0;  // response
  static Derived observation(const Observations& data, std::size_t i) {
    Derived m;
    m.x = data.variable("x")[i];
    m.y = data.variable("y")[i];
    return m;
  }
};

// ---------------------------------------------------------------- shared equations

template <typename T>
T exponential_rise(const T* b, double x) {  // b1*(1-exp[-b2*x])
  using std::exp;
  return b[0] * (1.0 - exp(-b[1] * x));
}

template <typename T>
T chwirut(const T* b, double x) {  // exp[-b1*x]/(b2+b3*x)
  using std::exp;
  return exp(-b[0] * x) / (b[1] + b[2] * x);
}

template <typename T>
T lanczos(const T* b, double x) {  // b1*exp(-b2*x) + b3*exp(-b4*x) + b5*exp(-b6*x)
  using std::exp;
  return b[0] * exp(-b[1] * x) + b[2] * exp(-b[3] * x) + b[4] * exp(-b[5] * x);
}

template <typename T>
T gauss(const T* b, double x) {  // b1*exp(-b2*x) + b3*exp(-(x-b4)²/b5²) + b6*exp(-(x-b7)²/b8²)
  using std::exp;
  const T d1 = x - b[3], d2 = x - b[6];
  return b[0] * exp(-b[1] * x) + b[2] * exp(-(d1 * d1) / (b[4] * b[4])) + b[5] * exp(-(d2 * d2) / (b[7] * b[7]));
}

template <typename T>
T cubic_over_cubic(const T* b, double x) {  // (b1+b2*x+b3*x²+b4*x³)/(1+b5*x+b6*x²+b7*x³)
  const double x2 = x * x, x3 = x2 * x;
  return (b[0] + b[1] * x + b[2] * x2 + b[3] * x3) / (1.0 + b[4] * x + b[5] * x2 + b[6] * x3);
}

// ---------------------------------------------------------------- lower difficulty

struct Misra1a : SinglePredictor<Misra1a> {
  static constexpr int kNumParameters = 2;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    residual[0] = exponential_rise(b, x) - y;
    return true;
  }
  static ModelSpec spec() { return make_spec("Misra1a", "lower", "y = b1*(1-exp[-b2*x])", kNumParameters); }
};

struct Chwirut2 : SinglePredictor<Chwirut2> {
  static constexpr int kNumParameters = 3;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    residual[0] = chwirut(b, x) - y;
    return true;
  }
  static ModelSpec spec() { return make_spec("Chwirut2", "lower", "y = exp(-b1*x)/(b2+b3*x)", kNumParameters); }
};

struct Chwirut1 : SinglePredictor<Chwirut1> {
  static constexpr int kNumParameters = 3;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    residual[0] = chwirut(b, x) - y;
    return true;
  }
  static ModelSpec spec() { return make_spec("Chwirut1", "lower", "y = exp[-b1*x]/(b2+b3*x)", kNumParameters); }
};

struct Lanczos3 : SinglePredictor<Lanczos3> {
  static constexpr int kNumParameters = 6;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    residual[0] = lanczos(b, x) - y;
    return true;
  }
  static ModelSpec spec() {
    return make_spec("Lanczos3", "lower", "y = b1*exp(-b2*x) + b3*exp(-b4*x) + b5*exp(-b6*x)", kNumParameters);
  }
};

struct Gauss1 : SinglePredictor<Gauss1> {
  static constexpr int kNumParameters = 8;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    residual[0] = gauss(b, x) - y;
    return true;
  }
  static ModelSpec spec() {
    return make_spec("Gauss1", "lower",
                     "y = b1*exp( -b2*x ) + b3*exp( -(x-b4)**2 / b5**2 ) + b6*exp( -(x-b7)**2 / b8**2 )",
                     kNumParameters);
  }
};

struct Gauss2 : SinglePredictor<Gauss2> {
  static constexpr int kNumParameters = 8;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    residual[0] = gauss(b, x) - y;
    return true;
  }
  static ModelSpec spec() {
    return make_spec("Gauss2", "lower",
                     "y = b1*exp( -b2*x ) + b3*exp( -(x-b4)**2 / b5**2 ) + b6*exp( -(x-b7)**2 / b8**2 )",
                     kNumParameters);
  }
};

struct DanWood : SinglePredictor<DanWood> {
  static constexpr int kNumParameters = 2;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    using std::pow;
    residual[0] = b[0] * pow(x, b[1]) - y;
    return true;
  }
  static ModelSpec spec() { return make_spec("DanWood", "lower", "y = b1*x**b2", kNumParameters); }
};

struct Misra1b : SinglePredictor<Misra1b> {
  static constexpr int kNumParameters = 2;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    const T u = 1.0 + b[1] * x / 2.0;
    residual[0] = b[0] * (1.0 - 1.0 / (u * u)) - y;
    return true;
  }
  static ModelSpec spec() { return make_spec("Misra1b", "lower", "y = b1 * (1-(1+b2*x/2)**(-2))", kNumParameters); }
};

// ---------------------------------------------------------------- average difficulty

struct Kirby2 : SinglePredictor<Kirby2> {
  static constexpr int kNumParameters = 5;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    const double x2 = x * x;
    residual[0] = (b[0] + b[1] * x + b[2] * x2) / (1.0 + b[3] * x + b[4] * x2) - y;
    return true;
  }
  static ModelSpec spec() {
    return make_spec("Kirby2", "average", "y = (b1 + b2*x + b3*x**2) / (1 + b4*x + b5*x**2)", kNumParameters);
  }
};

struct Hahn1 : SinglePredictor<Hahn1> {
  static constexpr int kNumParameters = 7;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    residual[0] = cubic_over_cubic(b, x) - y;
    return true;
  }
  static ModelSpec spec() {
    return make_spec("Hahn1", "average", "y = (b1+b2*x+b3*x**2+b4*x**3) / (1+b5*x+b6*x**2+b7*x**3)",
                     kNumParameters);
  }
};

// Two predictors; the response enters through its logarithm.
struct Nelson {
  static constexpr int kNumParameters = 3;
  double x1 = 0.0;  // time
  double x2 = 0.0;  // temperature
  double y = 0.0;   // dielectric breakdown strength (> 0)
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    using std::exp;
    residual[0] = b[0] - b[1] * x1 * exp(-b[2] * x2) - std::log(y);
    return true;
  }
  static ModelSpec spec() {
    return make_spec("Nelson", "average", "log[y] = b1 - b2*x1 * exp[-b3*x2]", kNumParameters,
                     {{"x1", "1", "time"}, {"x2", "1", "temperature"}},
                     {"y", "1", "dielectric breakdown strength (the model predicts log y)"});
  }
  static Nelson observation(const Observations& data, std::size_t i) {
    Nelson m;
    m.x1 = data.variable("x1")[i];
    m.x2 = data.variable("x2")[i];
    m.y = data.variable("y")[i];
    return m;
  }
};

struct MGH17 : SinglePredictor<MGH17> {
  static constexpr int kNumParameters = 5;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    using std::exp;
    residual[0] = b[0] + b[1] * exp(-x * b[3]) + b[2] * exp(-x * b[4]) - y;
    return true;
  }
  static ModelSpec spec() {
    return make_spec("MGH17", "average", "y = b1 + b2*exp[-x*b4] + b3*exp[-x*b5]", kNumParameters);
  }
};

struct Lanczos1 : SinglePredictor<Lanczos1> {
  static constexpr int kNumParameters = 6;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    residual[0] = lanczos(b, x) - y;
    return true;
  }
  static ModelSpec spec() {
    return make_spec("Lanczos1", "average", "y = b1*exp(-b2*x) + b3*exp(-b4*x) + b5*exp(-b6*x)", kNumParameters);
  }
};

struct Lanczos2 : SinglePredictor<Lanczos2> {
  static constexpr int kNumParameters = 6;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    residual[0] = lanczos(b, x) - y;
    return true;
  }
  static ModelSpec spec() {
    return make_spec("Lanczos2", "average", "y = b1*exp(-b2*x) + b3*exp(-b4*x) + b5*exp(-b6*x)", kNumParameters);
  }
};

struct Gauss3 : SinglePredictor<Gauss3> {
  static constexpr int kNumParameters = 8;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    residual[0] = gauss(b, x) - y;
    return true;
  }
  static ModelSpec spec() {
    return make_spec("Gauss3", "average",
                     "y = b1*exp( -b2*x ) + b3*exp( -(x-b4)**2 / b5**2 ) + b6*exp( -(x-b7)**2 / b8**2 )",
                     kNumParameters);
  }
};

struct Misra1c : SinglePredictor<Misra1c> {
  static constexpr int kNumParameters = 2;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    using std::sqrt;
    residual[0] = b[0] * (1.0 - 1.0 / sqrt(1.0 + 2.0 * b[1] * x)) - y;
    return true;
  }
  static ModelSpec spec() { return make_spec("Misra1c", "average", "y = b1 * (1-(1+2*b2*x)**(-.5))", kNumParameters); }
};

struct Misra1d : SinglePredictor<Misra1d> {
  static constexpr int kNumParameters = 2;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    residual[0] = b[0] * b[1] * x / (1.0 + b[1] * x) - y;
    return true;
  }
  static ModelSpec spec() { return make_spec("Misra1d", "average", "y = b1*b2*x*((1+b2*x)**(-1))", kNumParameters); }
};

struct Roszman1 : SinglePredictor<Roszman1> {
  static constexpr int kNumParameters = 4;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    using std::atan;
    residual[0] = b[0] - b[1] * x - atan(b[2] / (x - b[3])) / kPi - y;  // principal value, not atan2
    return true;
  }
  static ModelSpec spec() {
    return make_spec("Roszman1", "average",
                     "y = b1 - b2*x - arctan[b3/(x-b4)]/pi  (pi = 3.141592653589793238462643383279, principal value)",
                     kNumParameters);
  }
};

struct ENSO : SinglePredictor<ENSO> {
  static constexpr int kNumParameters = 9;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    using std::cos;
    using std::sin;
    const double a = 2.0 * kPi * x / 12.0;
    const T a4 = 2.0 * kPi * x / b[3];
    const T a7 = 2.0 * kPi * x / b[6];
    residual[0] = b[0] + b[1] * std::cos(a) + b[2] * std::sin(a) + b[4] * cos(a4) + b[5] * sin(a4) +
                  b[7] * cos(a7) + b[8] * sin(a7) - y;
    return true;
  }
  static ModelSpec spec() {
    return make_spec("ENSO", "average",
                     "y = b1 + b2*cos( 2*pi*x/12 ) + b3*sin( 2*pi*x/12 ) + b5*cos( 2*pi*x/b4 ) + b6*sin( 2*pi*x/b4 )"
                     " + b8*cos( 2*pi*x/b7 ) + b9*sin( 2*pi*x/b7 )",
                     kNumParameters);
  }
};

// ---------------------------------------------------------------- higher difficulty

struct MGH09 : SinglePredictor<MGH09> {
  static constexpr int kNumParameters = 4;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    residual[0] = b[0] * (x * x + x * b[1]) / (x * x + x * b[2] + b[3]) - y;
    return true;
  }
  static ModelSpec spec() { return make_spec("MGH09", "higher", "y = b1*(x**2+x*b2) / (x**2+x*b3+b4)", kNumParameters); }
};

struct Thurber : SinglePredictor<Thurber> {
  static constexpr int kNumParameters = 7;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    residual[0] = cubic_over_cubic(b, x) - y;
    return true;
  }
  static ModelSpec spec() {
    return make_spec("Thurber", "higher", "y = (b1 + b2*x + b3*x**2 + b4*x**3) / (1 + b5*x + b6*x**2 + b7*x**3)",
                     kNumParameters);
  }
};

struct BoxBOD : SinglePredictor<BoxBOD> {
  static constexpr int kNumParameters = 2;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    residual[0] = exponential_rise(b, x) - y;
    return true;
  }
  static ModelSpec spec() { return make_spec("BoxBOD", "higher", "y = b1*(1-exp[-b2*x])", kNumParameters); }
};

struct Rat42 : SinglePredictor<Rat42> {
  static constexpr int kNumParameters = 3;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    using std::exp;
    residual[0] = b[0] / (1.0 + exp(b[1] - b[2] * x)) - y;
    return true;
  }
  static ModelSpec spec() { return make_spec("Rat42", "higher", "y = b1 / (1+exp[b2-b3*x])", kNumParameters); }
};

struct MGH10 : SinglePredictor<MGH10> {
  static constexpr int kNumParameters = 3;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    using std::exp;
    residual[0] = b[0] * exp(b[1] / (x + b[2])) - y;
    return true;
  }
  static ModelSpec spec() { return make_spec("MGH10", "higher", "y = b1 * exp[b2/(x+b3)]", kNumParameters); }
};

struct Eckerle4 : SinglePredictor<Eckerle4> {
  static constexpr int kNumParameters = 3;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    using std::exp;
    const T z = (x - b[2]) / b[1];
    residual[0] = (b[0] / b[1]) * exp(-0.5 * (z * z)) - y;
    return true;
  }
  static ModelSpec spec() {
    return make_spec("Eckerle4", "higher", "y = (b1/b2) * exp[-0.5*((x-b3)/b2)**2]", kNumParameters);
  }
};

struct Rat43 : SinglePredictor<Rat43> {
  static constexpr int kNumParameters = 4;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    using std::exp;
    using std::pow;
    residual[0] = b[0] / pow(1.0 + exp(b[1] - b[2] * x), 1.0 / b[3]) - y;
    return true;
  }
  static ModelSpec spec() {
    return make_spec("Rat43", "higher", "y = b1 / ((1+exp[b2-b3*x])**(1/b4))", kNumParameters);
  }
};

struct Bennett5 : SinglePredictor<Bennett5> {
  static constexpr int kNumParameters = 3;
  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    using std::pow;
    residual[0] = b[0] * pow(b[1] + x, -1.0 / b[2]) - y;
    return true;
  }
  static ModelSpec spec() { return make_spec("Bennett5", "higher", "y = b1 * (b2+x)**(-1/b3)", kNumParameters); }
};

}  // namespace nist
}  // namespace fitbench::models
