// Wc, We, Wf, Wj and Wb (and Wk, Wd again) against the tabulated design goals of ISO 8041-1:2017
// Annex B (Tables B.1 to B.8: weighting factor and phase per one-third-octave band n, at the true
// centre 10^(n/10) Hz; Wb is the ISO 2631-4 rail weighting, Table B.1). The values are typed in
// from phonometry tests/reference_data/vibration.py (repo jmrplens/phonometry, commit
// 08749ca058d53383567ad9b9268455d945694457), which transcribes them from the standard and checks
// them against the printed dB column. Two checks per weighting:
//   * the analog response WeightingResponse() reproduces every printed factor to its print
//     rounding (4 significant figures) and every phase to its printed digits;
//   * the discrete filters (prewarped at 500 Hz, plain bilinear at 1 kHz) stay inside the
//     ISO 8041-1 Table 5 tolerances around the printed factor, with the Table 4 transition
//     frequencies of each weighting (central region +12 %/−11 %, skirts +26 %/−21 %), over the
//     bands up to the 80 Hz end of the nominal range.
// standards.md §1.3 lists the same Table 5 tolerances and the Wk/Wd rows of these tables.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "metrics/iso2631_weighting.hpp"

namespace activeseat {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct AnnexB {
  Weighting weighting;
  const char* table;
  int n_first;                 // band number of the first row
  std::vector<double> factor;  // |W| per band, n_first, n_first + 1, ...
  std::vector<double> phase;   // arg W [deg], one continuous branch from near +180°
  double ft[4];                // ISO 8041-1 Table 4 transition frequencies ft1..ft4 [Hz]
};

// Table 4: Wb, Wc, Wd, We, Wj and Wk share 10^-0.6, 10^-0.2, 10^1.8, 10^2.2 Hz; Wf has
// 10^-1.3, 10^-0.9, 10^-0.4, 10^0 Hz.
#define WBV_TRANSITIONS \
  { 0.25118864315, 0.63095734448, 63.095734448, 158.48931925 }

const std::vector<AnnexB>& Tables() {
  static const std::vector<AnnexB> t = {
      {Weighting::kWb,
       "B.1",
       -10,
       {0.02494, 0.03941, 0.06198, 0.09645, 0.1464, 0.2113,   0.2800,  0.3347, 0.3666, 0.3808,
        0.3853,  0.3864,  0.3916,  0.4168,  0.4960, 0.6653,   0.8850,  1.026,  1.054,  1.026,
        0.9745,  0.9042,  0.8144,  0.7088,  0.5973, 0.4906,   0.3950,  0.3118, 0.2389, 0.1734,
        0.1154,  0.06929, 0.03818, 0.01999, 0.0102, 0.005154, 0.002591},
       {160.0,  154.5,  147.4,  138.1,  126.0,  110.7,  93.14,  75.73,  60.94,  49.84,
        42.42,  38.51,  38.27,  41.76,  46.57,  45.79,  34.64,  17.75,  1.77,   -11.94,
        -24.56, -37.1,  -49.93, -62.89, -75.75, -88.55, -101.7, -116.0, -132.2, -150.9,
        -171.3, -191.3, -208.5, -222.2, -232.8, -240.8, -247.1},
       WBV_TRANSITIONS},
      {Weighting::kWc,
       "B.2",
       -10,
       {0.06238, 0.09858, 0.1551,  0.2415,   0.3669,   0.5302,   0.7042,  0.8442, 0.9292, 0.9716,
        0.9910,  1.000,   1.006,   1.012,    1.017,    1.023,    1.024,   1.013,  0.9739, 0.8941,
        0.7762,  0.6425,  0.5166,  0.4098,   0.3236,   0.2549,   0.2002,  0.1557, 0.1182, 0.08538,
        0.05665, 0.03394, 0.01868, 0.009772, 0.004987, 0.002518, 0.001266},
       {158.8,  153.1,  145.6,  135.8,  123.0,   107.0,  88.38,  69.65,  53.11,  39.64,
        28.88,  20.11,  12.66,  5.957,  -0.5318, -7.327, -15.0,  -24.1,  -34.91, -47.06,
        -59.37, -70.7,  -80.61, -89.43, -97.78,  -106.4, -115.9, -127.3, -141.2, -158.0,
        -177.0, -195.8, -212.1, -225.1, -235.0,  -242.6, -248.5},
       WBV_TRANSITIONS},
      {Weighting::kWd,
       "B.3",
       -10,
       {0.06242,  0.09867,  0.1553,   0.2420,    0.3682,   0.5330, 0.7097,  0.8540,
        0.9443,   0.9914,   1.011,    1.007,     0.9707,   0.8913, 0.7733,  0.6398,
        0.5143,   0.4081,   0.3226,   0.2550,    0.2017,   0.1597, 0.1266,  0.1004,
        0.07958,  0.06299,  0.04965,  0.03872,   0.02946,  0.0213, 0.01414, 0.008478,
        0.004668, 0.002442, 0.001246, 0.0006293, 0.0003164},
       {157.6,  151.5,  143.6,  133.2,  119.8,  102.8,  83.11,  62.84,  44.21,  27.86,
        13.09,  -1.131, -15.55, -30.06, -43.71, -55.44, -64.89, -72.34, -78.34, -83.39,
        -87.9,  -92.2,  -96.59, -101.3, -106.8, -113.3, -121.3, -131.4, -144.4, -160.6,
        -179.0, -197.4, -213.4, -226.1, -235.8, -243.3, -249.0},
       WBV_TRANSITIONS},
      {Weighting::kWe,
       "B.4",
       -10,
       {0.06252,  0.09893,  0.1560,    0.2435,    0.3715,   0.5394,  0.7198,   0.8635,
        0.9389,   0.9423,   0.8798,    0.7683,    0.6372,   0.5127,  0.4070,   0.3218,
        0.2543,   0.2012,   0.1594,    0.1263,    0.1002,   0.07954, 0.06314,  0.05011,
        0.03975,  0.03147,  0.02481,   0.01935,   0.01473,  0.01065, 0.007071, 0.004239,
        0.002334, 0.001221, 0.0006232, 0.0003147, 0.0001582},
       {155.9,  149.3,  140.8,  129.7,  115.1,  96.68,  74.87,  51.65,  29.04,  7.786,
        -11.85, -29.24, -43.67, -55.05, -63.83, -70.66, -76.11, -80.61, -84.51, -88.06,
        -91.49, -94.99, -98.77, -103.1, -108.1, -114.3, -122.1, -132.1, -145.0, -161.0,
        -179.3, -197.7, -213.6, -226.2, -236.0, -243.4, -249.1},
       WBV_TRANSITIONS},
      {Weighting::kWf,
       "B.5",
       -17,
       {0.02407, 0.03803, 0.06021, 0.09619, 0.1575,   0.2675,   0.4537,
        0.6951,  0.9000,  1.004,   0.9928,  0.8501,   0.6149,   0.3884,
        0.2225,  0.1157,  0.05434, 0.02352, 0.009705, 0.003916, 0.001566},
       {160.9,  156.2,  150.6,  143.7,  134.8,  121.4,  99.53,  68.36,  32.06,  -5.596, -44.61,
        -85.43, -125.5, -162.1, -195.6, -226.8, -254.6, -277.7, -295.8, -309.8, -320.6},
       {0.050118723363, 0.12589254118, 0.39810717055, 1.0}},
      {Weighting::kWj,
       "B.7",
       -10,
       {0.03099, 0.04897, 0.07703, 0.1199, 0.1821, 0.2630,  0.3489, 0.4176, 0.4585, 0.4776,
        0.4844,  0.4851,  0.4832,  0.4819, 0.4889, 0.5246,  0.6251, 0.7948, 0.9470, 1.016,
        1.030,   1.026,   1.019,   1.012,  1.006,  1.000,   0.9911, 0.9720, 0.9304, 0.8465,
        0.7075,  0.5338,  0.3700,  0.2437, 0.1565, 0.09951, 0.06297},
       {159.8,  154.2,  147.0,  137.6,  125.3,  109.9,  92.06,  74.31,  59.02, 47.18,
        38.57,  32.71,  29.31,  28.42,  30.41,  35.14,  39.31,  36.78,  27.42, 17.07,
        8.688,  2.043,  -3.729, -9.33,  -15.31, -22.16, -30.43, -40.78, -53.9, -70.15,
        -88.68, -107.1, -123.2, -135.9, -145.7, -153.2, -158.9},
       WBV_TRANSITIONS},
      {Weighting::kWk,
       "B.8",
       -10,
       {0.03121, 0.04931, 0.07756, 0.1207,  0.1832,   0.2644,   0.3504,  0.4188, 0.4588, 0.4767,
        0.4825,  0.4846,  0.4935,  0.5308,  0.6335,   0.8071,   0.9648,  1.039,  1.054,  1.037,
        0.9884,  0.8989,  0.7743,  0.6373,  0.5103,   0.4031,   0.3160,  0.2451, 0.1857, 0.1339,
        0.08873, 0.05311, 0.02922, 0.01528, 0.007795, 0.003935, 0.001978},
       {159.8,  154.3,  147.1,  137.7,  125.4,  109.9,  92.2,   74.54,  59.44,  47.96,
        40.06,  35.55,  34.48,  36.45,  37.98,  32.73,  20.35,  6.309,  -6.841, -19.73,
        -33.3,  -47.62, -61.84, -75.03, -87.02, -98.35, -109.9, -122.7, -137.6, -155.2,
        -174.8, -194.1, -210.7, -224.0, -234.2, -241.9, -247.9},
       WBV_TRANSITIONS},
  };
  return t;
}

// Half a unit in the last of `digits` significant figures of `v`.
double HalfUnit(double v, int digits) {
  return 0.5 * std::pow(10.0, std::floor(std::log10(std::abs(v))) - (digits - 1));
}

TEST(Iso8041AnnexB, TablesAreComplete) {
  for (const AnnexB& t : Tables()) {
    EXPECT_EQ(t.factor.size(), t.phase.size()) << t.table;
    EXPECT_EQ(t.factor.size(), t.weighting == Weighting::kWf ? 21u : 37u) << t.table;
  }
}

TEST(Iso8041AnnexB, AnalogFactorsMatchEveryRowToPrintRounding) {
  for (const AnnexB& t : Tables()) {
    for (size_t i = 0; i < t.factor.size(); ++i) {
      const int n = t.n_first + static_cast<int>(i);
      const double f = std::pow(10.0, n / 10.0);
      const double got = std::abs(WeightingResponse(t.weighting, f));
      // 4 significant figures; a little slack for the table's own rounding of the last digit.
      EXPECT_NEAR(got, t.factor[i], 1.02 * HalfUnit(t.factor[i], 4))
          << WeightingName(t.weighting) << " Table " << t.table << " n = " << n;
    }
  }
}

TEST(Iso8041AnnexB, AnalogPhasesMatchEveryRowToPrintedDigits) {
  for (const AnnexB& t : Tables()) {
    double prev = 0.0;
    for (size_t i = 0; i < t.phase.size(); ++i) {
      const int n = t.n_first + static_cast<int>(i);
      const double f = std::pow(10.0, n / 10.0);
      double deg = std::arg(WeightingResponse(t.weighting, f)) * 180.0 / kPi;
      // Unwrap onto the table's continuous branch (the first row is near +180°).
      if (i > 0) deg += 360.0 * std::round((prev - deg) / 360.0);
      prev = deg;
      // Printed to 4 significant figures, at least to 0.1° (e.g. "-15.0", "1.77").
      const double tol = std::max(HalfUnit(t.phase[i], 4), 0.005) * 1.02;
      EXPECT_NEAR(deg, t.phase[i], std::max(tol, 0.0051))
          << WeightingName(t.weighting) << " Table " << t.table << " n = " << n;
    }
  }
}

// ISO 8041-1 Table 5 limits around the design goal: f <= ft1 or f >= ft4: +26 %/−100 %;
// ft1 < f < ft2 or ft3 < f < ft4: +26 %/−21 %; ft2 <= f <= ft3: +12 %/−11 %.
void ExpectWithinTable5(const AnnexB& t, const WeightingFilter& filter, const std::string& what) {
  const double nyquist = 0.5 * filter.coefficients().fs_hz;
  int checked = 0;
  for (size_t i = 0; i < t.factor.size(); ++i) {
    const int n = t.n_first + static_cast<int>(i);
    const double f = std::pow(10.0, n / 10.0);
    // The nominal range of the whole-body weightings ends at 80 Hz (ISO 8041-1 Table 1, band
    // n = 19); the upper skirt (100–158 Hz) sits too close to Nyquist at these rates and is not
    // claimed (standards.md §1.4). Wf's table ends at 2 Hz.
    if (n > 19 || f >= 0.5 * nyquist) continue;
    double up = 0.26, down = 1.0;
    if (f > t.ft[0] && f < t.ft[3]) down = 0.21;
    if (f >= t.ft[1] && f <= t.ft[2]) {
      up = 0.12;
      down = 0.11;
    }
    const double got = std::abs(filter.FrequencyResponse(f));
    EXPECT_LE(got, t.factor[i] * (1.0 + up)) << what << " n = " << n;
    EXPECT_GE(got, t.factor[i] * (1.0 - down)) << what << " n = " << n;
    // In the central region the digital filter is far inside the tolerance (a few %).
    if (f >= t.ft[1] && f <= t.ft[2])
      EXPECT_NEAR(got / t.factor[i], 1.0, 0.04) << what << " n = " << n;
    ++checked;
  }
  EXPECT_GT(checked, 15) << what;
}

TEST(Iso8041AnnexB, DigitalFiltersStayWithinTable5Tolerances) {
  for (const AnnexB& t : Tables()) {
    const std::string name = WeightingName(t.weighting);
    ExpectWithinTable5(t, WeightingFilter(t.weighting, 500.0), name + " prewarped 500 Hz");
    ExpectWithinTable5(t, WeightingFilter(t.weighting, 1000.0, Discretization::kBilinear),
                       name + " bilinear 1 kHz");
  }
}

TEST(Iso8041AnnexB, WfAtTheUsualSeatRateIsWithinTolerance) {
  // Wf (motion sickness, 0.1–0.5 Hz) is used at the simulator's 500 Hz; its corners are far
  // below Nyquist, so even a 100 Hz rate keeps it inside Table 5.
  const AnnexB& wf = Tables()[4];
  ASSERT_EQ(wf.weighting, Weighting::kWf);
  ExpectWithinTable5(wf, WeightingFilter(Weighting::kWf, 100.0), "Wf prewarped 100 Hz");
}

}  // namespace
}  // namespace activeseat
