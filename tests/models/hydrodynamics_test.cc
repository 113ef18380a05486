// The hydrodynamic function of a rectangular beam (fitbench/models/hydrodynamics.h): complex K0, K1
// and Γ_circ against independent values from scipy (AMOS), Γ_rect against the same composition with
// Sader's Ω, the asymptotic limits of Γ_circ derived from the series of K0, K1, Ω at τ = 0, the
// 000 case of notes/models.md §2, the input checks, and `fitbench hydro` end to end.
#include "fitbench/models/hydrodynamics.h"

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "fitbench/errors.h"

#include "../support/example_data.h"
#include "../support/run_fitbench.h"
#include "../support/common.h"

namespace fitbench::models::hydrodynamics {
namespace {

namespace fs = std::filesystem;
using Complex = std::complex<double>;

using testing_support::kPi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Pair {
  double re, im;
  Complex c() const { return {re, im}; }
};
constexpr Pair kNone = {kNaN, kNaN};  // Γ_rect outside Sader's range [1e-6, 1e4]

// Reference values. Computed with /usr/bin/python3 (Debian 12: scipy 1.10.1, numpy 1.24.2), by this
// script, whose output (after its first line, "// scipy 1.10.1") is pasted below as it printed it:
// the 39 rows of kRay, then the 15 of kOffRay. scipy.special.kv is AMOS (Amos 1986, TOMS 644):
// independent of the trapezoidal rule tested here. Γ_rect uses Sader's Ω from the same coefficients
// (notes/models.md §4), so it checks the evaluation and composition, not Sader's fit itself.
//
//   import numpy as np, scipy
//   from scipy.special import kv
//   def omega(Re):
//       t = np.log10(Re)
//       nr = [0.91324, -0.48274, 0.46842, -0.12886, 0.044055, -0.0035117, 0.00069085]
//       dr = [1, -0.56964, 0.48690, -0.13444, 0.045155, -0.0035862, 0.00069085]
//       ni = [-0.024134, -0.029256, 0.016294, -0.00010961, 0.000064577, -0.000044510]
//       di = [1, -0.59702, 0.55182, -0.18357, 0.079156, -0.014369, 0.0028361]
//       p = lambda c: sum(ck * t**k for k, ck in enumerate(c))
//       return p(nr) / p(dr) + 1j * p(ni) / p(di)
//   c = lambda w: "{%r, %r}" % (float(w.real), float(w.imag))
//   print("// scipy", scipy.__version__)
//   for Re in sorted(list(np.logspace(-2, 5, 36)) + [3037.5, 1e-6, 2.5e5]):
//       z = -1j * np.sqrt(1j * Re); k0, k1 = kv(0, z), kv(1, z); g = 1 + 4 * k1 / (z * k0)
//       r = c(omega(Re) * g) if Re <= 1e4 else "kNone"
//       print("    {%r, %s, %s, %s, %s, %s}," % (float(Re), c(z), c(k0), c(k1), c(g), r))
//   for r in [1e-3, 0.3, 3.0, 30.0, 500.0]:
//       for a in [0.0, np.pi / 4, -np.pi / 8]:
//           z = r * np.exp(1j * a)
//           print("    {%s, %s, %s}," % (c(z), c(kv(0, z)), c(kv(1, z))))

// {Re, z = −i √(i Re), K0(z), K1(z), Γ_circ(Re), Γ_rect(Re) or kNone}
struct RayPoint {
  double reynolds;
  Pair z, k0, k1, gamma_circ, gamma_rect;
};
const RayPoint kRay[] = {
    {1e-06, {0.0007071067811865475, -0.0007071067811865475}, {7.023686990989957, 0.7853961574757373}, {707.1038434817187, 707.1091635317403}, {62894.67291489903, 562468.3994655097}, {59600.60447438404, 547783.3112777759}},
    {0.01, {0.07071067811865475, -0.07071067811865475}, {2.420473981038171, 0.776850646536661}, {6.940242155964795, 7.146681714051971}, {46.71111724506246, 149.94074203619243}, {41.6430484098917, 140.65737551031643}},
    {0.015848931924611134, {0.08901946956877224, -0.08901946956877224}, {2.19135555274559, 0.7727624664045686}, {5.462371490228923, 5.701816862516862}, {34.71611515217689, 102.57177029632385}, {30.876350891440474, 95.8250810294959}},
    {0.025118864315095794, {0.11206887238456492, -0.11206887238456492}, {1.9628975707268523, 0.7668150488814557}, {4.280227249448879, 4.55596752294794}, {26.05341784224577, 70.5492159181384}, {23.14117780636656, 65.61330139944282}},
    {0.039810717055349734, {0.1410863513160464, -0.1410863513160464}, {1.7354779436869774, 0.7582304792746913}, {3.332144551942899, 3.6469958817809704}, {19.75465687971018, 48.81304207006387}, {17.547219611786414, 45.177445637618355}},
    {0.06309573444801933, {0.17761719292909026, -0.17761719292909026}, {1.5096848485603902, 0.7459545472372868}, {2.569280637171444, 2.925156461151602}, {15.142102966029727, 33.99314525472819}, {13.473454307837775, 31.297335936101756}},
    {0.09999999999999999, {0.22360679774997896, -0.22360679774997896}, {1.2864262988688133, 0.7285961896387919}, {1.9531180650117255, 2.3504424454679147}, {11.73940856171418, 23.839316140219022}, {10.484879689242145, 21.827531221369203}},
    {0.1584893192461114, {0.2815042799373674, -0.2815042799373674}, {1.0670878002294848, 0.7043855505205605}, {1.4535454458279438, 1.8904882704646824}, {9.210250616996992, 16.845036898832806}, {8.275425244953787, 15.335039010522223}},
    {0.25118864315095807, {0.35439289154197073, -0.35439289154197073}, {0.8537483784925574, 0.6711859710384209}, {1.0474122634240175, 1.5189508902986464}, {7.316024477708272, 11.998764245199837}, {6.628704865676654, 10.860114963917695}},
    {0.3981071705534973, {0.4461542169214011, -0.4461542169214011}, {0.6494535316135063, 0.6266204649099575}, {0.7174651029628862, 1.2143362207442208}, {5.886580227721485, 8.61918581416112}, {5.390957644602903, 7.758033041106016}},
    {0.6309573444801932, {0.5616748812614791, -0.5616748812614791}, {0.4585111143147728, 0.5684039767145944}, {0.4515599467067762, 0.9592801410119269}, {4.799912480940414, 6.245877134623127}, {4.452339607553824, 5.594215879175989}},
    {1.0, {0.7071067811865476, -0.7071067811865476}, {0.28670620872831576, 0.49499463651871983}, {0.24199596642973803, 0.7403222768419824}, {3.9680148471366348, 4.56657056632793}, {3.733959493046819, 4.074610833672524}},
    {1.584893192461114, {0.8901946956877226, -0.8901946956877226}, {0.14120853228296917, 0.4066507933770918}, {0.0847196141562539, 0.5481898626082184}, {3.326992678759475, 3.3686633105876824}, {3.1788814871856186, 2.9994086007152037}},
    {2.511886431509582, {1.1206887238456498, -1.1206887238456498}, {0.029785149786059572, 0.3068260723073165}, {-0.02197834376459676, 0.3784674222519896}, {2.830127664781547, 2.5068042277685905}, {2.745866296403485, 2.2322517307233096}},
    {3.9810717055349736, {1.410863513160464, -1.410863513160464}, {-0.041156595863018924, 0.2034431498617559}, {-0.07969776371463644, 0.2321734674965627}, {2.442996429930486, 1.881169108089399}, {2.404978837506071, 1.6797172032947982}},
    {6.309573444801936, {1.7761719292909028, -1.7761719292909028}, {-0.06988096446771937, 0.10893537791838648}, {-0.0932078555340459, 0.11519531376176059}, {2.140023930864417, 1.4228579144248563}, {2.134441071164357, 1.277591193931192}},
    {10.0, {2.23606797749979, -2.23606797749979}, {-0.06303563442548836, 0.03742634815967993}, {-0.07379387112745367, 0.035139389107048724}, {1.902042708659627, 1.0840500752481173}, {1.9183181062502739, 0.9816219701685384}},
    {15.848931924611142, {2.815042799373674, -2.815042799373674}, {-0.03677646341378532, -0.0017382109089846345}, {-0.03986803731170228, -0.004913783799853338}, {1.7145592826357343, 0.831347765992492}, {1.744804609659321, 0.7612346441264969}},
    {25.11886431509582, {3.5439289154197082, -3.5439289154197082}, {-0.011308630887268412, -0.011177057012316877}, {-0.011360889585841617, -0.012709125347109171}, {1.5665185088355917, 0.6412617701075763}, {1.6049906935538905, 0.5952264695893713}},
    {39.810717055349734, {4.461542169214011, -4.461542169214011}, {0.000732141149455083, -0.005633436596726589}, {0.001072844778629379, -0.005908697479873295}, {1.449418768827686, 0.4971417094307039}, {1.49201742223226, 0.46880743355243576}},
    {63.095734448019364, {5.616748812614793, -5.616748812614793}, {0.001535270372710056, -0.00044806868058187534}, {0.0016225285539815028, -0.0004023966911836996}, {1.35667428818893, 0.3870826619145599}, {1.4005220282217723, 0.3715692643644477}},
    {100.0, {7.0710678118654755, -7.0710678118654755}, {0.000129466330214806, 0.0003075245690881441}, {0.0001235196023118018, 0.00032280186258960353}, {1.2831515931896607, 0.30249333568897546}, {1.3262722508652187, 0.2961017062188785}},
    {158.48931924611142, {8.901946956877227, -8.901946956877227}, {-4.730177546171044e-05, 6.510648402590206e-06}, {-4.8806409679482667e-05, 5.4000811983858014e-06}, {1.2248289479868781, 0.23711329817614352}, {1.2659121173047267, 0.23705888225279634}},
    {251.18864315095823, {11.206887238456497, -11.206887238456497}, {2.3959769175442915e-06, -3.512185637793338e-06}, {2.526057435987753e-06, -3.538157281944152e-06}, {1.1785431142718596, 0.18633548291547264}, {1.2167726455274634, 0.19053326164026052}},
    {398.1071705534977, {14.108635131604647, -14.108635131604647}, {-7.338178077852816e-08, 1.9502132716367986e-07}, {-7.807797711119571e-08, 1.9719701936062659e-07}, {1.141798684353428, 0.14673657098855217}, {1.1767245664341943, 0.15363470656309167}},
    {630.9573444801943, {17.76171929290904, -17.76171929290904}, {3.6881958263191108e-09, -3.097457763000938e-09}, {3.783090043158833e-09, -3.0898373532316984e-09}, {1.1126228185888378, 0.11574923988570715}, {1.1440624107535875, 0.12420361219277054}},
    {1000.0, {22.360679774997898, -22.360679774997898}, {-3.134544179337155e-11, -2.976228048945185e-11}, {-3.136669763926511e-11, -3.0441577129459375e-11}, {1.089453416827302, 0.09143155469724967}, {1.117413861956032, 0.10061148321140427}},
    {1584.893192461114, {28.150427993736738, -28.150427993736738}, {-1.1373623628410627e-13, -3.106292386541648e-14}, {-1.1447270204703062e-13, -3.234001238630137e-14}, {1.0710522870691543, 0.07230319355165557}, {1.0956695543619401, 0.08161953385476022}},
    {2511.886431509582, {35.439289154197084, -35.439289154197084}, {-2.108965778146967e-17, -6.864702259901058e-17}, {-2.0757526824638866e-17, -6.927897280195548e-17}, {1.0564372713996695, 0.057227948141233415}, {1.077928997366445, 0.06627699208749692}},
    {3037.5, {38.97114317029974, -38.97114317029974}, {-1.8475849916340243e-19, 1.994928984304299e-18}, {-1.9866006353865994e-19, 2.0065477269752767e-18}, {1.0513220827554388, 0.05197634923713291}, {1.071599481993712, 0.06083179046183833}},
    {3981.0717055349774, {44.61542169214014, -44.61542169214014}, {3.442482173817788e-21, 5.660995889395064e-21}, {3.430225444164923e-21, 5.711897912962236e-21}, {1.0448289254790903, 0.04532851924614342}, {1.0634588709437152, 0.05384740333969067}},
    {6309.573444801943, {56.16748812614795, -56.16748812614795}, {5.679668674727445e-26, 5.916448606399182e-28}, {5.704685577189654e-26, 8.459635041966757e-28}, {1.0356084808743855, 0.03592406120261638}, {1.0516606337855192, 0.04375505959240713}},
    {10000.0, {70.71067811865476, -70.71067811865476}, {-9.898417996730815e-33, 2.236535526041439e-32}, {-1.001220921443518e-32, 2.2409553461611175e-32}, {1.028284619856067, 0.02848391774771862}, {1.0420450902297251, 0.03554598027951008}},
    {15848.931924611143, {89.01946956877227, -89.01946956877227}, {3.013841850576213e-41, 2.4196218105900394e-40}, {2.954543439153139e-41, 2.4272609452012724e-40}, {1.0224671704738326, 0.02259300953997643}, kNone},
    {25118.864315095823, {112.06887238456498, -112.06887238456498}, {1.7074055616781214e-50, -1.2614966571156528e-50}, {1.7140222158849676e-50, -1.260510367530607e-50}, {1.0178462566985291, 0.017925701307793192}, kNone},
    {39810.71705534977, {141.08635131604646, -141.08635131604646}, {-4.702790642518392e-63, -5.048402901051461e-64}, {-4.710230789093096e-63, -5.1405330770159324e-64}, {1.0141757598576817, 0.014225908882295638}, kNone},
    {63095.73444801943, {177.61719292909038, -177.61719292909038}, {-2.805259963638936e-79, 5.0203641675536316e-79}, {-2.8162647636321296e-79, 5.023487488272664e-79}, {1.0112601933801635, 0.011291846754179062}, kNone},
    {100000.0, {223.60679774997897, -223.60679774997897}, {-3.1897861911693394e-99, -4.424342895886272e-99}, {-3.188411424021317e-99, -4.432851760402624e-99}, {1.0089442830405138, 0.008964260729832349}, kNone},
    {250000.0, {353.5533905932738, -353.5533905932738}, {-7.870109720426335e-156, 1.3849958794705231e-155}, {-7.88546120743461e-156, 1.3854191106275804e-155}, {1.0056568570699371, 0.0056648514210828295}, kNone},
};

// {z, K0(z), K1(z)}: |z| = 1e-3 … 500 at arg z = 0, π/4, −π/8 (the rest of the Bessel domain).
struct OffRayPoint {
  Pair z, k0, k1;
};
const OffRayPoint kOffRay[] = {
    {{0.001, 0.0}, {7.023688800562382, 0.0}, {999.9962381560855, 0.0}},
    {{0.0007071067811865476, 0.0007071067811865475}, {7.023686990989957, -0.7853961574757373}, {707.1038434817189, -707.1091635317403}},
    {{0.0009238795325112868, -0.0003826834323650898}, {7.023688282461437, 0.3926977327178013}, {923.8759818812306, 382.68469055737944}},
    {{0.3, 0.0}, {1.3724600605442976, 0.0}, {3.0559920334573247, 0.0}},
    {{0.21213203435596426, 0.21213203435596423}, {1.337218637529977, -0.7331019122948635}, {2.082834752255858, -2.470742358334005}},
    {{0.27716385975338603, -0.11480502970952693}, {1.363110657672892, 0.36167974645489986}, {2.8025838201425186, 1.3294289646399253}},
    {{3.0, 0.0}, {0.034739504386279256, 0.0}, {0.04015643112819419, 0.0}},
    {{2.121320343559643, 2.1213203435596424}, {-0.06702923330379867, -0.05112188404598678}, {-0.08027022252392219, -0.049898307787514924}},
    {{2.77163859753386, -1.1480502970952693}, {0.010349099000847975, 0.04249547470174305}, {0.00944547332192928, 0.04927508127102901}},
    {{30.0, 0.0}, {2.132477496463056e-14, 0.0}, {2.1677320018915488e-14, 0.0}},
    {{21.213203435596427, 21.213203435596423}, {-1.293826937602077e-10, -5.289996606628353e-11}, {-1.3152334703795953e-10, -5.201599505837467e-11}},
    {{27.716385975338603, -11.480502970952694}, {1.3156427700159388e-13, -1.627835438393014e-13}, {1.3460032951624876e-13, -1.644476476662132e-13}},
    {{500.0, 0.0}, {3.9923216091177934e-219, 0.0}, {3.996311938546004e-219, 0.0}},
    {{353.5533905932738, 353.5533905932737}, {-7.870109720425548e-156, -1.3849958794705679e-155}, {-7.885461207433824e-156, -1.385419110627625e-155}},
    {{461.93976625564335, -191.3417161825449}, {-1.3441373815838261e-202, 1.3375261268773788e-203}, {-1.345429865632975e-202, 1.333622316314518e-203}},
};

double relative_error(Complex computed, Complex expected) { return std::abs(computed - expected) / std::abs(expected); }

using testing_support::contains;

// ---- K0, K1 -------------------------------------------------------------------------------------

TEST(HydroBessel, MatchesScipyOnTheRayOfGammaCirc) {
  double worst_k0 = 0.0, worst_k1 = 0.0;
  for (const RayPoint& p : kRay) {
    const double e0 = relative_error(bessel_k0(p.z.c()), p.k0.c());
    const double e1 = relative_error(bessel_k1(p.z.c()), p.k1.c());
    EXPECT_LE(e0, kBesselRelativeAccuracy) << "K0 at Re = " << p.reynolds;
    EXPECT_LE(e1, kBesselRelativeAccuracy) << "K1 at Re = " << p.reynolds;
    worst_k0 = std::max(worst_k0, e0);
    worst_k1 = std::max(worst_k1, e1);
  }
  std::cout << "[ measured ] max relative error on the ray: K0 " << worst_k0 << ", K1 " << worst_k1 << "\n";
}

TEST(HydroBessel, MatchesScipyOverTheRestOfTheDomain) {
  double worst = 0.0;
  for (const OffRayPoint& p : kOffRay) {
    const double e0 = relative_error(bessel_k0(p.z.c()), p.k0.c());
    const double e1 = relative_error(bessel_k1(p.z.c()), p.k1.c());
    EXPECT_LE(e0, kBesselRelativeAccuracy) << "K0 at z = " << p.z.c();
    EXPECT_LE(e1, kBesselRelativeAccuracy) << "K1 at z = " << p.z.c();
    worst = std::max({worst, e0, e1});
  }
  std::cout << "[ measured ] max relative error off the ray: " << worst << "\n";
}

TEST(HydroBessel, RealAxisAgreesWithTheStandardLibrary) {
  // std::cyl_bessel_k (real argument only) is a second independent implementation.
  for (double x = kBesselMinModulus; x <= kBesselMaxModulus; x *= 1.7) {
    EXPECT_LE(relative_error(bessel_k0(x), std::cyl_bessel_k(0.0, x)), 1e-13) << x;
    EXPECT_LE(relative_error(bessel_k1(x), std::cyl_bessel_k(1.0, x)), 1e-13) << x;
    EXPECT_NEAR(bessel_k0(x).imag(), 0.0, 1e-300) << x;
  }
}

TEST(HydroBessel, ScaledFormsAreExpZTimesK) {
  for (const RayPoint& p : kRay) {
    if (p.reynolds > 1e4) continue;  // e^{z} K there multiplies two numbers far apart in scale
    const Complex z = p.z.c();
    EXPECT_LE(relative_error(bessel_k0_scaled(z), std::exp(z) * p.k0.c()), 1e-13) << p.reynolds;
    EXPECT_LE(relative_error(bessel_k1_scaled(z), std::exp(z) * p.k1.c()), 1e-13) << p.reynolds;
  }
  // At |z| = 500 the scaled value is O(|z|^{-1/2}): √(π/(2z)) to the first term of its series.
  const Complex z(500.0, 0.0);
  EXPECT_NEAR(bessel_k0_scaled(z).real(), std::sqrt(kPi / 1000.0) * (1.0 - 1.0 / 4000.0), 1e-7);
}

TEST(HydroBessel, RefusesArgumentsOutsideItsDomain) {
  const Complex outside[] = {{0.9e-3, 0.0}, {501.0, 0.0}, {0.0, 1.0}, {1.0, -1.01}, {-1.0, 0.0}, {kNaN, 0.0},
                             {std::numeric_limits<double>::infinity(), 0.0}};
  for (const Complex& z : outside) {
    try {
      bessel_k0(z);
      ADD_FAILURE() << "bessel_k0 accepted z = " << z;
    } catch (const InputError& e) {
      EXPECT_EQ(e.where(), "bessel_k0(z)");
      EXPECT_TRUE(contains(e.what(), "outside the domain")) << e.what();
    }
    EXPECT_THROW(bessel_k1_scaled(z), InputError) << z;
  }
  EXPECT_NO_THROW(bessel_k1(std::polar(kBesselMaxModulus, -kPi / 4.0)));
  EXPECT_NO_THROW(bessel_k1(std::polar(kBesselMinModulus, kPi / 4.0)));
}

// ---- Γ_circ, Ω, Γ_rect --------------------------------------------------------------------------

TEST(HydroGamma, CircularMatchesScipy) {
  double worst = 0.0;
  for (const RayPoint& p : kRay) {
    const double e = relative_error(hydrodynamic_function_circular(p.reynolds), p.gamma_circ.c());
    EXPECT_LE(e, 2.0 * kBesselRelativeAccuracy) << "Re = " << p.reynolds;
    worst = std::max(worst, e);
  }
  std::cout << "[ measured ] max relative error of Gamma_circ: " << worst << "\n";
}

TEST(HydroGamma, RectangularMatchesTheReferenceComposition) {
  std::size_t checked = 0;
  double worst = 0.0;
  for (const RayPoint& p : kRay) {
    if (std::isnan(p.gamma_rect.re)) {
      EXPECT_GT(p.reynolds, kSaderReynoldsMax);
      continue;
    }
    const double e = relative_error(hydrodynamic_function_rectangular(p.reynolds), p.gamma_rect.c());
    EXPECT_LE(e, 2.0 * kBesselRelativeAccuracy) << "Re = " << p.reynolds;
    worst = std::max(worst, e);
    ++checked;
  }
  EXPECT_EQ(checked, 33u);
  std::cout << "[ measured ] max relative error of Gamma_rect: " << worst << "\n";
}

TEST(HydroGamma, LargeReynoldsLimitOfTheCircle) {
  // K_ν(z) ~ √(π/2z) e^{−z} Σ a_k(ν)/z^k  ⇒  Γ_circ = 1 + 4/z + 2/z² − 1/(2z³) + 1/(2z⁴) − …
  for (double re : {1e3, 1e4, 1e5, 2.5e5}) {
    const Complex z = std::polar(std::sqrt(re), -kPi / 4.0);
    const Complex series = 1.0 + 4.0 / z + 2.0 / (z * z) - 0.5 / (z * z * z);
    EXPECT_LE(std::abs(hydrodynamic_function_circular(re) - series), 1.0 / std::pow(std::abs(z), 4)) << re;
  }
  // In Re: 1 + 2√2 (1 + i)/√Re + 2i/Re + O(Re^{-3/2}); the imaginary (damping) part is positive.
  const double re = 1e5;
  const Complex leading = 1.0 + 2.0 * std::sqrt(2.0) * Complex(1.0, 1.0) / std::sqrt(re) + Complex(0.0, 2.0) / re;
  EXPECT_LE(std::abs(hydrodynamic_function_circular(re) - leading), 1.0 / std::pow(re, 1.5));
}

TEST(HydroGamma, SmallReynoldsLimitOfTheCircle) {
  // K0(z) ≈ −ln(z/2) − γ_E, K1(z) ≈ 1/z  ⇒  Γ_circ ≈ 1 + 4 / (z² (−ln(z/2) − γ_E)), relative O(z² ln z).
  constexpr double kEulerGamma = 0.57721566490153286061;
  const double re = 1e-6;
  const Complex z = std::polar(std::sqrt(re), -kPi / 4.0);
  const Complex limit = 1.0 + 4.0 / (z * z * (-std::log(z / 2.0) - kEulerGamma));
  EXPECT_LE(relative_error(hydrodynamic_function_circular(re), limit), 1e-4);
}

TEST(HydroSader, CorrectionAtReOneIsTheLeadingCoefficients) {
  // τ = log10 1 = 0: Ω = 0.91324 − 0.024134i exactly (notes §4).
  EXPECT_DOUBLE_EQ(sader_correction(1.0).real(), 0.91324);
  EXPECT_DOUBLE_EQ(sader_correction(1.0).imag(), -0.024134);
  // Near 1 at the top of its range (the inviscid plate's added mass is m_d), never far from it.
  EXPECT_NEAR(std::abs(sader_correction(kSaderReynoldsMax)), 1.0, 0.02);
}

TEST(HydroSader, TheIpmcBeamOf000) {
  // notes §2: W = 15 mm, ω1 = 54 rad/s, water ⇒ Re ≈ 3040, Γ ≈ 1.072 + 0.061j (000 prints 1.07 + 0.04j).
  const double re = beam_reynolds_number(0.015, 54.0);
  EXPECT_NEAR(re, 3037.5, 1e-9);
  const Complex g = hydrodynamic_function_rectangular(re);
  EXPECT_NEAR(g.real(), 1.072, 5e-4);
  EXPECT_NEAR(g.imag(), 0.061, 5e-4);
  const BeamHydrodynamics b = beam_hydrodynamics(0.015, 54.0);
  EXPECT_DOUBLE_EQ(b.reynolds, re);
  EXPECT_EQ(b.gamma_rectangular, g);
  EXPECT_EQ(b.gamma_rectangular, b.correction * b.gamma_circular);
  EXPECT_NEAR(b.displaced_mass_per_length, 1000.0 * kPi * 0.015 * 0.015 / 4.0, 1e-15);
  EXPECT_NEAR(b.added_mass_per_length, b.displaced_mass_per_length * g.real(), 1e-15);
  EXPECT_NEAR(b.damping_per_length, b.displaced_mass_per_length * 54.0 * g.imag(), 1e-15);
  EXPECT_GT(b.damping_per_length, 0.0);
}

// ---- input checks -------------------------------------------------------------------------------

TEST(HydroInput, NonPositiveOrNonFiniteInputsNameTheirArgument) {
  const double bad[] = {0.0, -1.0, kNaN, std::numeric_limits<double>::infinity()};
  const char* names[] = {"width_m", "omega_rad_s", "rho_kg_m3", "eta_pa_s"};
  for (int which = 0; which < 4; ++which) {
    for (double v : bad) {
      double x[4] = {0.015, 54.0, kWaterDensity, kWaterViscosity};
      x[which] = v;
      try {
        beam_reynolds_number(x[0], x[1], x[2], x[3]);
        ADD_FAILURE() << names[which] << " = " << v << " accepted";
      } catch (const InputError& e) {
        EXPECT_EQ(e.where(), std::string("beam_reynolds_number: ") + names[which]);
        EXPECT_TRUE(contains(e.problem(), "must be finite and > 0")) << e.what();
      }
      EXPECT_THROW(beam_hydrodynamics(x[0], x[1], x[2], x[3]), InputError);
    }
  }
}

TEST(HydroInput, ReynoldsNumbersOutsideTheRangesAreRefused) {
  for (double re : {0.9e-6, 2.6e5, kNaN, -1.0}) EXPECT_THROW(hydrodynamic_function_circular(re), InputError) << re;
  EXPECT_NO_THROW(hydrodynamic_function_circular(kCircularReynoldsMin));
  EXPECT_NO_THROW(hydrodynamic_function_circular(kCircularReynoldsMax));
  // Γ_circ exists at 2e4, but Sader's Ω is not extrapolated past 1e4.
  EXPECT_NO_THROW(hydrodynamic_function_circular(2e4));
  for (double re : {0.9e-6, 1.0001e4, 2e4, kNaN}) {
    try {
      hydrodynamic_function_rectangular(re);
      ADD_FAILURE() << "Re = " << re << " accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.where(), "hydrodynamic_function_rectangular(Re)");
      EXPECT_TRUE(contains(e.problem(), "is outside [1e-06, 10000]")) << e.what();
    }
    EXPECT_THROW(sader_correction(re), InputError) << re;
  }
  EXPECT_NO_THROW(hydrodynamic_function_rectangular(kSaderReynoldsMin));
  EXPECT_NO_THROW(hydrodynamic_function_rectangular(kSaderReynoldsMax));
  EXPECT_THROW(beam_hydrodynamics(0.05, 60.0), InputError);  // Re = 37500
}

// ---- fitbench hydro -----------------------------------------------------------------------------

using Outcome = testing_support::CliOutcome;

class HydroCli : public testing_support::ScratchFolderTest {
 protected:
  Outcome hydro(std::vector<std::string> args) const {
    args.insert(args.begin(), "hydro");
    return testing_support::run_fitbench(args, dir_, dir_);
  }
};

TEST_F(HydroCli, PrintsTheReportWithUnits) {
  const Outcome o = hydro({"--width", "0.015", "--omega", "54"});
  ASSERT_EQ(o.exit_code, kExitSuccess) << o.err;
  for (const char* line : {"Re = ρ W² ω / (4 η)", "3037.5", "Γ = Ω Γ_circ", "1.0716 + 0.0608318i", "Ω(Re)",
                           "1.01966 + 0.00745138i", "1.05132 + 0.0519763i", "0.176715 kg/m", "0.189367 kg/m",
                           "0.580493 kg/(m s)", "1000 kg/m^3", "0.001 Pa s", "8.59437 Hz"}) {
    EXPECT_TRUE(contains(o.out, line)) << line << "\n" << o.out;
  }
  EXPECT_TRUE(o.err.empty()) << o.err;
}

TEST_F(HydroCli, JsonCarriesTheSameNumbersAtFullPrecision) {
  const Outcome o = hydro({"--width", "15 mm", "--frequency-hz", "8.6", "--rho", "998.2", "--eta", "1.002 mPa.s", "--json"});
  ASSERT_EQ(o.exit_code, kExitSuccess) << o.err;
  const auto j = nlohmann::json::parse(o.out);
  const double omega = 2.0 * kPi * 8.6;
  const BeamHydrodynamics b = beam_hydrodynamics(0.015, omega, 998.2, 1.002e-3);
  EXPECT_NEAR(j["inputs"]["width"]["value"].get<double>(), 0.015, 1e-15);
  EXPECT_EQ(j["inputs"]["width"]["unit"], "m");
  EXPECT_NEAR(j["inputs"]["omega"]["value"].get<double>(), omega, 1e-12);
  EXPECT_NEAR(j["inputs"]["eta"]["value"].get<double>(), 1.002e-3, 1e-18);
  EXPECT_NEAR(j["reynolds"]["value"].get<double>(), b.reynolds, 1e-9);
  EXPECT_NEAR(j["gamma_rectangular"]["re"].get<double>(), b.gamma_rectangular.real(), 1e-14);
  EXPECT_NEAR(j["gamma_rectangular"]["im"].get<double>(), b.gamma_rectangular.imag(), 1e-14);
  EXPECT_NEAR(j["gamma_circular"]["im"].get<double>(), b.gamma_circular.imag(), 1e-14);
  EXPECT_NEAR(j["sader_correction"]["re"].get<double>(), b.correction.real(), 1e-14);
  EXPECT_NEAR(j["added_mass_per_length"]["value"].get<double>(), b.added_mass_per_length, 1e-14);
  EXPECT_EQ(j["added_mass_per_length"]["unit"], "kg/m");
  EXPECT_NEAR(j["damping_per_length"]["value"].get<double>(), b.damping_per_length, 1e-13);
  EXPECT_EQ(j["damping_per_length"]["unit"], "kg/(m s)");
}

TEST_F(HydroCli, BadInputExitsAsBadInputNamingTheOption) {
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const Case cases[] = {
      {{"--width", "-0.015", "--omega", "54"}, "hydro --width: must be finite and > 0 [m], got '-0.015'"},
      {{"--width", "0.015", "--omega", "0"}, "hydro --omega: must be finite and > 0 [rad/s]"},
      {{"--width", "0.015", "--omega", "inf"}, "hydro --omega: must be finite and > 0"},
      {{"--width", "0.015", "--omega", "54", "--eta", "nan"}, "hydro --eta: must be finite and > 0"},
      {{"--width", "0.015", "--omega", "54", "--rho", "lots"}, "hydro --rho: 'lots' is not a number"},
      {{"--width", "15 s", "--omega", "54"}, "hydro --width: unit 's' has the wrong dimension"},
      {{"--width", "0.015", "--omega", "54 Hz"}, "hydro --omega: give a plain number in rad/s"},
      {{"--width", "0.015"}, "hydro --omega: missing"},
      {{"--width", "0.05", "--omega", "60"}, "Re = rho W^2 omega / (4 eta) = 37500 is outside [1e-06, 10000]"},
      {{"--width", "0.015", "--omega", "54", "--frequency-hz", "8.6"}, "--omega excludes --frequency-hz"}};
  for (const Case& c : cases) {
    const Outcome o = hydro(c.args);
    EXPECT_EQ(o.exit_code, kExitBadInput) << c.message;
    EXPECT_TRUE(contains(o.err, c.message)) << o.err;
    EXPECT_TRUE(o.out.empty()) << o.out;
  }
}

}  // namespace
}  // namespace fitbench::models::hydrodynamics
