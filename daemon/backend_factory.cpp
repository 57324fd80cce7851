#include "daemon/backend_factory.hpp"

#include "sim/sim_fanuc_cnc.hpp"
#include "hal/socketcan_cnc_interface.hpp"
#include "hal/socketcan_force_source.hpp"
#include "hal/linuxcnc_cnc_interface.hpp"
#include "hal/linuxcnc_force_source.hpp"
#ifdef CNCFNN_HAVE_LINUXCNC
#include "hal/linuxcnc_hal_component.hpp"
#endif
#ifdef CNCFNN_HAVE_COMEDI
#include "hal/comedi_force_source.hpp"
#endif

#include <memory>
#include <stdexcept>
#include <string>

namespace cncfnn::daemon {

namespace {

template <class... Fs>
struct Overloaded : Fs... {
  using Fs::operator()...;
};
template <class... Fs>
Overloaded(Fs...) -> Overloaded<Fs...>;

#ifndef CNCFNN_HAVE_LINUXCNC
[[noreturn]] void no_linuxcnc(const char* key) {
  throw std::runtime_error(std::string(key) +
                           " = linuxcnc: this cncfnnd was built without the LinuxCNC backend "
                           "(linuxcnc-uspace-dev was not found at build time; docs/linuxcnc.md)");
}
#endif

}  // namespace

Backends make_backends(const BackendConfig& config) {
  Backends b;
#ifdef CNCFNN_HAVE_LINUXCNC
  // One HAL component for both sides when both are linuxcnc (hal_ready closes it).
  const bool lcnc_force = std::holds_alternative<LinuxCncForceConfig>(config.force);
  const bool lcnc_cnc = std::holds_alternative<LinuxCncCncConfig>(config.cnc);
  std::shared_ptr<hal::linuxcnc::HalComponent> hal_component;
  if (lcnc_force || lcnc_cnc) {
    hal_component = std::make_shared<hal::linuxcnc::HalComponent>(hal::linuxcnc::PinGroups{lcnc_cnc, lcnc_force});
  }
#endif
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
                        [&](const LinuxCncForceConfig& c) {
#ifdef CNCFNN_HAVE_LINUXCNC
                          b.force = std::make_unique<hal::LinuxCncForceSource>(
                              c.linuxcnc, std::make_unique<hal::linuxcnc::SharedPins>(hal_component));
                          b.force_name = "linuxcnc";
#else
                          (void)c;
                          no_linuxcnc("hal.force_source");
#endif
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
                              c.linuxcnc, std::make_unique<hal::linuxcnc::SharedPins>(hal_component));
                          b.cnc_name = "linuxcnc";
#else
                          (void)c;
                          no_linuxcnc("hal.cnc");
#endif
                        }},
             config.cnc);
  b.force->configure();
  b.cnc->configure();
  return b;
}

}  // namespace cncfnn::daemon
