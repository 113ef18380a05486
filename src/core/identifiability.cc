// The identifiability analysis of a fit at its optimum (rules: include/fitbench/core/identifiability.h).
#include "fitbench/core/identifiability.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include <Eigen/QR>
#include <Eigen/SVD>

#include "fitbench/core/fit.h"

namespace fitbench::core {
namespace {

constexpr const char* kRelative = "relative";
constexpr const char* kBounds = "bounds";
constexpr const char* kNone = "none";

std::string fmt(double v, int digits) {
  if (!std::isfinite(v)) return std::isnan(v) ? "-" : (v > 0 ? "inf" : "-inf");
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

// The scale of a free parameter and its size d (NaN for "none"); see the header.
std::pair<const char*, double> scale_of(const FreeParameter& p) {
  const bool sign_definite = p.lower >= 0.0 || p.upper <= 0.0;
  if (sign_definite && p.value != 0.0 && std::isfinite(p.value)) return {kRelative, std::abs(p.value)};
  if (std::isfinite(p.lower) && std::isfinite(p.upper) && p.upper > p.lower) return {kBounds, 0.5 * (p.upper - p.lower)};
  return {kNone, std::numeric_limits<double>::quiet_NaN()};
}

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

}  // namespace

Identifiability analyse_identifiability(const Eigen::MatrixXd& root, const std::vector<FreeParameter>& free,
                                        double sigma_hat, double quantile) {
  Identifiability a;
  a.sigma_hat = sigma_hat;
  a.quantile = quantile;
  a.rank_tolerance = kMinReciprocalCondition;
  a.root = root;
  a.free = free;
  // Columns of root: the eliminated ones first (nuisances and "none" the numerical rule does not
  // name), then the scaled ones; the held ones are left out.
  std::vector<Eigen::Index> eliminated, scaled;
  std::vector<double> sizes;
  std::vector<std::size_t> scaled_entry;  // index into a.parameters of each scaled column
  for (std::size_t c = 0; c < free.size(); ++c) {
    const FreeParameter& p = free[c];
    const auto [scale, size] = p.nuisance ? std::pair<const char*, double>{kNone, 0.0} : scale_of(p);
    if (!p.nuisance) {
      IdentifiedParameter e;
      e.name = p.name;
      e.scale = scale;
      e.size = size;
      // "none": the numerical rule alone; a scaled one is judged below.
      e.identified = scale == std::string(kNone) && !p.numerically_unidentifiable;
      a.parameters.push_back(e);
    }
    if (scale != std::string(kNone)) {
      scaled.push_back(static_cast<Eigen::Index>(c));
      sizes.push_back(size);
      scaled_entry.push_back(a.parameters.size() - 1);
      a.scaled.push_back(p.name);
    } else if (p.numerically_unidentifiable) {
      if (!p.nuisance) a.held.push_back(p.name);
    } else {
      eliminated.push_back(static_cast<Eigen::Index>(c));
    }
  }
  const Eigen::Index E = static_cast<Eigen::Index>(eliminated.size()), S = static_cast<Eigen::Index>(scaled.size());
  if (S > 0 && root.cols() == static_cast<Eigen::Index>(free.size())) {
    // A = [root_E root_S], at least E + S rows (zero rows add no information); its R's lower right
    // block R_SS has R_SSᵀ R_SS = the Schur complement of the eliminated block.
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(std::max(root.rows(), E + S), E + S);
    for (Eigen::Index j = 0; j < E; ++j) A.col(j).head(root.rows()) = root.col(eliminated[static_cast<std::size_t>(j)]);
    for (Eigen::Index j = 0; j < S; ++j) A.col(E + j).head(root.rows()) = root.col(scaled[static_cast<std::size_t>(j)]);
    Eigen::MatrixXd B(S, S);
    if (A.allFinite()) {
      const Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
      const Eigen::MatrixXd R = qr.matrixQR().topRows(E + S).triangularView<Eigen::Upper>();
      B = R.bottomRightCorner(S, S);
      for (Eigen::Index j = 0; j < S; ++j) B.col(j) *= sizes[static_cast<std::size_t>(j)];
    } else {
      B.setConstant(std::numeric_limits<double>::quiet_NaN());
    }
    if (B.allFinite() && std::isfinite(sigma_hat) && std::isfinite(quantile)) {
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(B, Eigen::ComputeFullV);
      const Eigen::VectorXd& s = svd.singularValues();
      Eigen::MatrixXd V = svd.matrixV();
      for (Eigen::Index i = 0; i < S; ++i) {
        a.singular_values.push_back(s(i));
        if (s(0) > 0.0 && s(i) >= a.rank_tolerance * s(0)) ++a.numerical_rank;
        Eigen::Index largest = 0;
        for (Eigen::Index k = 1; k < S; ++k) {
          if (std::abs(V(k, i)) > std::abs(V(largest, i))) largest = k;
        }
        if (V(largest, i) < 0.0) V.col(i) *= -1.0;  // the sign the SVD leaves open: the largest coefficient positive
      }
      const auto rank = static_cast<Eigen::Index>(a.numerical_rank);
      for (Eigen::Index i = 0; i < S; ++i) {
        Combination c;
        c.singular_value = s(i);
        std::string expression;
        for (Eigen::Index k = 0; k < S; ++k) {
          const std::size_t ks = static_cast<std::size_t>(k);
          const double v = V(k, i);
          c.coefficients.push_back(v);
          const FreeParameter& p = free[static_cast<std::size_t>(scaled[ks])];
          const bool relative = a.parameters[scaled_entry[ks]].scale == kRelative;
          c.value += v * (relative ? std::log(std::abs(p.value)) : p.value / sizes[ks]);
          if (std::abs(v) < kExpressionTerm) continue;
          const std::string term = relative ? "ln(" + p.name + ")" : p.name + "/" + fmt(sizes[ks], 6);
          const std::string size = fmt(std::abs(v), 3);
          expression += (expression.empty() ? (v < 0 ? "-" : "") : (v < 0 ? " - " : " + ")) + (size == "1" ? "" : size + " ") + term;
        }
        c.expression = expression;
        if (i < rank) {
          c.stderr_value = sigma_hat / s(i);
          c.half_width = quantile * *c.stderr_value;
          c.identified = *c.half_width <= kIdentifiedHalfWidth;
        }
        a.combinations.push_back(c);
      }
      for (Eigen::Index k = 0; k < S; ++k) {
        IdentifiedParameter& e = a.parameters[scaled_entry[static_cast<std::size_t>(k)]];
        double variance = 0.0, null_weight = 0.0;
        for (Eigen::Index i = 0; i < S; ++i) {
          if (i < rank) {
            variance += V(k, i) * V(k, i) / (s(i) * s(i));
          } else {
            null_weight += V(k, i) * V(k, i);
          }
        }
        if (null_weight <= kNullDirectionWeight * kNullDirectionWeight) {
          e.half_width = quantile * sigma_hat * std::sqrt(variance);
        }
        const bool flagged = free[static_cast<std::size_t>(scaled[static_cast<std::size_t>(k)])].numerically_unidentifiable;
        e.identified = !flagged && e.half_width && *e.half_width <= kIdentifiedHalfWidth;
      }
    }
  }
  for (const IdentifiedParameter& e : a.parameters) {
    if (!e.identified) a.not_identified.push_back(e.name);
  }
  return a;
}

NumericalRule numerical_rule(const Eigen::MatrixXd& root, const Eigen::VectorXd& column_norms) {
  NumericalRule rule;
  const Eigen::Index F = root.cols();
  Eigen::MatrixXd scaled = root;
  rule.flagged.assign(static_cast<std::size_t>(F), false);
  if (F == 0) return rule;  // no free parameter: nothing to decompose
  for (Eigen::Index c = 0; c < F; ++c) {
    const double norm = column_norms(c);
    if (norm > 0.0) {
      scaled.col(c) /= norm;
    } else {
      rule.flagged[static_cast<std::size_t>(c)] = true;  // no influence at all
    }
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled, Eigen::ComputeFullV);
  rule.singular_values = svd.singularValues();
  rule.V = svd.matrixV();
  const Eigen::VectorXd& s = rule.singular_values;
  rule.reciprocal_condition = (s.size() > 0 && s(0) > 0.0) ? s(s.size() - 1) / s(0) : 0.0;
  for (Eigen::Index j = 0; j < s.size(); ++j) {
    if (s(0) > 0.0 && s(j) / s(0) >= kMinReciprocalCondition) continue;
    for (Eigen::Index c = 0; c < rule.V.rows(); ++c) {
      if (std::abs(rule.V(c, j)) > kNullDirectionWeight) rule.flagged[static_cast<std::size_t>(c)] = true;
    }
  }
  return rule;
}

NumericalRule numerical_rule(const Eigen::MatrixXd& root) { return numerical_rule(root, root.colwise().norm().transpose()); }

double log_det_regularised(const Identifiability& analysis, double lambda) {
  double sum = 0.0;
  for (double s : analysis.singular_values) {
    const double information = s / analysis.sigma_hat;
    sum += std::log(information * information + lambda);
  }
  return sum;
}

std::size_t Identifiability::identified_combinations() const {
  return static_cast<std::size_t>(std::count_if(combinations.begin(), combinations.end(),
                                                [](const Combination& c) { return c.identified; }));
}

bool Identifiability::has_free_or_weak_directions() const {
  if (identified_combinations() < scaled.size() || !not_identified.empty()) return true;
  for (const IdentifiedParameter& e : parameters) {
    if (e.scale != kNone && (!e.half_width || *e.half_width > weak_threshold)) return true;
  }
  return false;
}

std::optional<double> Identifiability::worst_half_width() const {
  std::optional<double> worst;
  for (const IdentifiedParameter& e : parameters) {
    if (e.scale == kNone) continue;
    if (!e.half_width) return std::nullopt;
    worst = std::max(worst.value_or(0.0), *e.half_width);
  }
  return worst;
}

std::string Identifiability::summary() const {
  if (parameters.empty()) return "no free parameters";
  const std::size_t free_directions = combinations.size() - identified_combinations();
  const std::string directions =
      free_directions == 0 ? ""
                           : "; " + std::to_string(free_directions) + " combination" + (free_directions == 1 ? "" : "s") +
                                 " of the scaled parameters " + (free_directions == 1 ? "stays" : "stay") +
                                 " free (see the combinations)";
  if (not_identified.empty()) {
    return "the data identify every free parameter (95% half-width at most " + fmt(threshold, 3) +
           " times its own size; parameters without a natural size by the numerical rule)" + directions;
  }
  std::string names;
  for (const std::string& name : not_identified) {
    for (const IdentifiedParameter& e : parameters) {
      if (e.name != name) continue;
      const bool numerical = std::find(held.begin(), held.end(), name) != held.end() || e.scale == kNone ||
                             (e.half_width && *e.half_width <= threshold);
      names += (names.empty() ? "" : ", ") + name + " (" +
               (numerical       ? std::string("named by the numerical rule")
                : e.half_width ? "95% half-width " + fmt(*e.half_width, 3) + " times its own size"
                               : std::string("on a numerically null direction")) +
               ")";
    }
  }
  return "not identified from these data: " + names + "; no 95% interval is reported for " +
         (not_identified.size() == 1 ? "it" : "them") + directions;
}

std::string Identifiability::report() const {
  std::ostringstream o;
  o << "\nIdentifiability (sizes: a sign-definite parameter's value, half a bounded one's bound width; identified\n"
    << "when the 95% half-width h is at most " << fmt(threshold, 3) << " times the size)\n";
  o << "  sigma_hat " << fmt(sigma_hat, 4) << ", q " << fmt(quantile, 4) << "; numerical rank " << numerical_rank << " of "
    << scaled.size() << " (singular values below " << fmt(rank_tolerance, 2) << " of the largest count as 0)\n";
  if (!combinations.empty()) o << "  combinations: h, then value +- stderr of the combination\n";
  for (std::size_t i = 0; i < combinations.size(); ++i) {
    const Combination& c = combinations[i];
    std::string verdict = c.identified ? "identified" : "FREE";
    verdict.resize(12, ' ');
    std::string h = "h " + (c.half_width ? fmt(*c.half_width, 3) : std::string("inf"));
    h.resize(std::max<std::size_t>(h.size() + 1, 12), ' ');
    o << "  " << i + 1 << ". " << verdict << h << c.expression << " = " << fmt(c.value, 6)
      << (c.stderr_value ? " +- " + fmt(*c.stderr_value, 3) : std::string()) << "\n";
  }
  o << "  parameters (h):";
  for (std::size_t k = 0; k < parameters.size(); ++k) {
    const IdentifiedParameter& e = parameters[k];
    o << (k ? ", " : " ") << e.name << " "
      << (e.scale == kNone ? std::string("(no natural size: numerical rule)") : e.half_width ? fmt(*e.half_width, 3) : "inf")
      << (e.identified ? "" : " NOT IDENTIFIED");
  }
  o << "\n  " << summary() << "\n";
  if (!held.empty()) o << "  held at their values for the scaled analysis (the numerical rule names them): " << join(held) << "\n";
  if (experiments_ranked) {
    o << "  experiments that would add most (gain in log det(F + q^2 I) of the scaled information F):\n";
    if (experiments.empty()) o << "    none of the candidates could be evaluated at this estimate\n";
    for (std::size_t i = 0; i < experiments.size(); ++i) {
      const RankedExperiment& x = experiments[i];
      o << "    " << i + 1 << ". " << x.description
        << (x.identifies.empty() ? std::string(" to sharpen the weakest directions") : " to identify " + join(x.identifies))
        << ": gain " << fmt(x.log_det_gain, 3) << "; identified combinations " << x.identified_combinations_before << " -> "
        << x.identified_combinations_after << ", worst h "
        << (x.worst_half_width_before ? fmt(*x.worst_half_width_before, 3) : std::string("inf")) << " -> "
        << (x.worst_half_width_after ? fmt(*x.worst_half_width_after, 3) : std::string("inf")) << "\n";
    }
  }
  return o.str();
}

}  // namespace fitbench::core
