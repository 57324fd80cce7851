// The decoder's conversion is comedilib's: to_volts agrees with
// comedi_to_phys (a range's line) and comedi_to_physical (a calibration
// polynomial) over every code, so the device-free tests test the real formula.

#include <comedilib.h>
#include <gtest/gtest.h>

#include "hal/comedi_scan_decoder.hpp"

namespace cncfnn::hal {
namespace {

TEST(ComediComedilibAgreement, LinearRangeEqualsComediToPhys) {
  comedi_set_global_oor_behavior(COMEDI_OOR_NUMBER);  // the rails as numbers, not NaN
  for (const auto& [lo, hi, maxdata] : {std::tuple{-10.0, 10.0, 65535u}, std::tuple{-0.005, 0.005, 4095u},
                                        std::tuple{0.0, 5.0, 4095u}}) {
    comedi_range r{lo, hi, UNIT_volt};
    const ComediPolynomial p = linear_range_polynomial(lo, hi, maxdata);
    for (lsampl_t code = 0; code <= maxdata; code += 7) {
      ASSERT_NEAR(to_volts(p, code), comedi_to_phys(code, &r, maxdata), 1e-12 * (hi - lo)) << code;
    }
  }
}

TEST(ComediComedilibAgreement, PolynomialEqualsComediToPhysical) {
  comedi_polynomial_t c{};
  c.order = 3;
  c.expansion_origin = 2047.5;
  c.coefficients[0] = 0.01;
  c.coefficients[1] = 0.0048;
  c.coefficients[2] = 1e-9;
  c.coefficients[3] = -2e-13;
  ComediPolynomial p;
  p.order = c.order;
  p.origin = c.expansion_origin;
  for (int i = 0; i < 4; ++i) p.c[static_cast<std::size_t>(i)] = c.coefficients[i];
  for (lsampl_t code = 0; code <= 4095; ++code) {
    ASSERT_NEAR(to_volts(p, code), comedi_to_physical(code, &c), 1e-12) << code;
  }
}

}  // namespace
}  // namespace cncfnn::hal
