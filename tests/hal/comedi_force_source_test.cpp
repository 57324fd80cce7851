// The comedi force source without a device: a missing device file is a
// start-up error naming key and value (through the daemon's backend factory
// too), and read() outside activate()..deactivate() is kNotActive.

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "daemon/backend_factory.hpp"
#include "hal/comedi_force_source.hpp"

namespace cncfnn::hal {
namespace {

TEST(ComediForceSource, MissingDeviceIsAClearStartUpError) {
  ComediConfig c;
  c.device = "/dev/cncfnn-no-such-comedi";
  ComediForceSource s(c);
  try {
    s.configure();
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("hal.comedi.device = '/dev/cncfnn-no-such-comedi': cannot open: ", 0), 0u)
        << e.what();
  }
  ForceBlock out;
  out.count = 5;
  EXPECT_EQ(s.read(0, out), Status::kNotActive);
  EXPECT_EQ(out.count, 0u);
}

TEST(ComediForceSource, InvalidConfigIsRejectedAtConstruction) {
  ComediConfig c;
  c.channel = {-1, -1, -1};
  EXPECT_THROW(ComediForceSource{c}, std::invalid_argument);
}

TEST(ComediForceSource, BackendFactoryBuildsItAndPassesTheDeviceError) {
  daemon::BackendConfig b;
  ComediConfig c;
  c.device = "/dev/cncfnn-no-such-comedi";
  b.force = daemon::ComediForceConfig{c};
  try {
    (void)daemon::make_backends(b);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("hal.comedi.device = '/dev/cncfnn-no-such-comedi'"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace cncfnn::hal
