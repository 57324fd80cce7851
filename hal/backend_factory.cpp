#include "hal/backend_factory.hpp"

#include "hal/sim_fanuc_cnc.hpp"
#include "hal/socketcan_cnc_interface.hpp"
#include "hal/socketcan_force_source.hpp"

namespace cncfnn::hal {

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
  const bool needs_machine = std::holds_alternative<EmulatedForceConfig>(config.force) ||
                             std::holds_alternative<SimFanucConfig>(config.cnc);
  if (needs_machine) b.machine = std::make_unique<EmbeddedMachine>(config.machine);

  std::visit(Overloaded{[&](const EmulatedForceConfig& c) {
               b.force = std::make_unique<EmulatedForceSource>(*b.machine, c);
               b.force_name = "emulated";
             },
                        [&](const SocketCanForceConfig& c) {
                          b.force = std::make_unique<SocketCanForceSource>(c.can);
                          b.force_name = "socketcan";
                        }},
             config.force);
  std::visit(Overloaded{[&](const SimFanucConfig&) {
               b.cnc = std::make_unique<SimFanucCnc>(*b.machine);
               b.cnc_name = "sim_fanuc";
             },
                        [&](const SocketCanCncConfig& c) {
                          b.cnc = std::make_unique<SocketCanCncInterface>(c.can);
                          b.cnc_name = "socketcan";
                        }},
             config.cnc);
  b.force->configure();
  b.cnc->configure();
  return b;
}

}  // namespace cncfnn::hal
