#include "daemon/backend_factory.hpp"

#include "sim/sim_fanuc_cnc.hpp"
#include "hal/socketcan_cnc_interface.hpp"
#include "hal/socketcan_force_source.hpp"
#include "hal/linuxcnc_cnc_interface.hpp"
#ifdef CNCFNN_HAVE_LINUXCNC
#include "hal/linuxcnc_hal_component.hpp"
#endif
#ifdef CNCFNN_HAVE_COMEDI
#include "hal/comedi_force_source.hpp"
#endif

#include <stdexcept>

namespace cncfnn::daemon {

namespace {

template <class... Fs>
struct Overloaded : Fs... {
  using Fs::operator()...;
};
template <class... Fs>
Overloaded(Fs...) -> Overloaded<Fs...>;

}  // namespace

Backends make_backends(const BackendConfig& config) {
  Backends b;
  const bool needs_machine = std::holds_alternative<sim::EmulatedForceConfig>(config.force) ||
                             std::holds_alternative<SimFanucConfig>(config.cnc);
  if (needs_machine) b.machine = std::make_unique<sim::EmbeddedMachine>(config.machine);

  std::visit(Overloaded{[&](const sim::EmulatedForceConfig& c) {
               b.force = std::make_unique<sim::EmulatedForceSource>(*b.machine, c);
               b.force_name = "emulated";
             },
                        [&](const SocketCanForceConfig& c) {
                          b.force = std::make_unique<hal::SocketCanForceSource>(c.can);
                          b.force_name = "socketcan";
                        },
                        [&](const ComediForceConfig& c) {
#ifdef CNCFNN_HAVE_COMEDI
                          b.force = std::make_unique<hal::ComediForceSource>(c.comedi);
                          b.force_name = "comedi";
#else
                          (void)c;
                          throw std::runtime_error(
                              "hal.force_source = comedi: this cncfnnd was built without the comedi force source "
                              "(libcomedi-dev was not found at build time; docs/hardware.md)");
#endif
                        }},
             config.force);
  std::visit(Overloaded{[&](const SimFanucConfig&) {
               b.cnc = std::make_unique<sim::SimFanucCnc>(*b.machine);
               b.cnc_name = "sim_fanuc";
             },
                        [&](const SocketCanCncConfig& c) {
                          b.cnc = std::make_unique<hal::SocketCanCncInterface>(c.can);
                          b.cnc_name = "socketcan";
                        },
                        [&](const LinuxCncCncConfig& c) {
#ifdef CNCFNN_HAVE_LINUXCNC
                          b.cnc = std::make_unique<hal::LinuxCncCncInterface>(
                              c.linuxcnc, std::make_unique<hal::linuxcnc::HalComponent>());
                          b.cnc_name = "linuxcnc";
#else
                          (void)c;
                          throw std::runtime_error(
                              "hal.cnc = linuxcnc: this cncfnnd was built without the LinuxCNC backend "
                              "(linuxcnc-uspace-dev was not found at build time; docs/linuxcnc.md)");
#endif
                        }},
             config.cnc);
  b.force->configure();
  b.cnc->configure();
  return b;
}

}  // namespace cncfnn::daemon
