#include "synth/synthesis/random.h"

namespace sppnet::synth {

namespace {

// Φ⁻¹ by bisection on erfc: run once for the table, so plain and exact beats fast.
double inverse_normal_cdf(double p) {
  double lo = -10, hi = 10;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p) lo = mid; else hi = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

NormalTable::NormalTable() {
  for (uint32_t i = 0; i < 4096; ++i) table_[i] = float(inverse_normal_cdf((i + 0.5) / 4096.0));
}

const NormalTable& NormalTable::get() {
  static const NormalTable table;
  return table;
}

}  // namespace sppnet::synth
