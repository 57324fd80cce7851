#include "hal/linuxcnc_hal_component.hpp"

#include <dlfcn.h>
#include <hal.h>

#include <stdexcept>
#include <string>

namespace cncfnn::hal::linuxcnc {
namespace {

// The pin slots, in HAL shared memory (hal_malloc): HAL repoints them when a
// pin is linked to a signal, so they must live where halcmd can reach them.
struct HalSlots {
  hal_float_t* adaptive_feed;
  hal_bit_t* feed_hold;
  hal_bit_t* adaptive_enable;
  hal_bit_t* program_running;
  hal_float_t* feed_override;
  hal_float_t* current_vel;
  hal_float_t* programmed_feed;
  hal_float_t* spindle_speed;
  hal_s32_t* tool_number;
};
struct HalForceSlots {
  hal_float_t* force_x;
  hal_float_t* force_y;
  hal_float_t* force_z;
  hal_bit_t* force_valid;
  hal_s32_t* force_seq;
};

// LinuxCNC's HAL library, opened at start-up only when hal.cnc is linuxcnc:
// cncfnnd itself does not link it, so it runs (and its package installs)
// where LinuxCNC is not installed.
constexpr const char* kHalLibrary = "liblinuxcnchal.so.0";

struct HalApi {
  decltype(&::hal_init) init = nullptr;
  decltype(&::hal_exit) exit = nullptr;
  decltype(&::hal_malloc) malloc = nullptr;
  decltype(&::hal_ready) ready = nullptr;
  decltype(&::hal_pin_float_new) pin_float_new = nullptr;
  decltype(&::hal_pin_bit_new) pin_bit_new = nullptr;
  decltype(&::hal_pin_s32_new) pin_s32_new = nullptr;
  decltype(&::hal_get_pin_value_by_name) get_pin_value_by_name = nullptr;
};

template <class F>
void load(void* lib, const char* symbol, F& out) {
  out = reinterpret_cast<F>(dlsym(lib, symbol));
  if (out == nullptr) {
    throw std::runtime_error(std::string("linuxcnc: ") + kHalLibrary + " has no " + symbol +
                             " (LinuxCNC 2.9 or later is needed)");
  }
}

// Opened once and kept: LinuxCNC's library is not made to be unloaded.
const HalApi& hal_api() {
  static const HalApi api = [] {
    void* lib = dlopen(kHalLibrary, RTLD_NOW | RTLD_LOCAL);
    if (lib == nullptr) {
      const char* why = dlerror();
      throw std::runtime_error(std::string("linuxcnc: cannot load ") + kHalLibrary + " (" +
                               (why != nullptr ? why : "?") + "): install linuxcnc-uspace (docs/linuxcnc.md)");
    }
    HalApi a;
    load(lib, "hal_init", a.init);
    load(lib, "hal_exit", a.exit);
    load(lib, "hal_malloc", a.malloc);
    load(lib, "hal_ready", a.ready);
    load(lib, "hal_pin_float_new", a.pin_float_new);
    load(lib, "hal_pin_bit_new", a.pin_bit_new);
    load(lib, "hal_pin_s32_new", a.pin_s32_new);
    load(lib, "hal_get_pin_value_by_name", a.get_pin_value_by_name);
    return a;
  }();
  return api;
}

template <class T>
PinRef<T> ref(volatile T** slot) {
  return PinRef<T>(const_cast<volatile T* volatile*>(slot));
}

[[noreturn]] void fail(const std::string& what, const char* name, int rc) {
  throw std::runtime_error("linuxcnc: " + what + " for HAL component '" + std::string(name) + "' failed (" +
                           std::to_string(rc) + "); is LinuxCNC running, as this user (docs/linuxcnc.md)?");
}

}  // namespace

HalComponent::~HalComponent() {
  if (comp_id_ >= 0) hal_api().exit(comp_id_);
}

Pins HalComponent::create(const char* name) {
  if (!groups_.cnc) throw std::logic_error("linuxcnc: HAL component built without the CNC pins");
  make(name);
  return cnc_;
}

ForcePins HalComponent::create_force(const char* name) {
  if (!groups_.force) throw std::logic_error("linuxcnc: HAL component built without the force pins");
  make(name);
  return force_;
}

void HalComponent::make(const char* name) {
  if (comp_id_ >= 0) {
    if (name_ != name) throw std::logic_error("linuxcnc: one HAL component, asked for as '" + name_ + "' and '" + name + "'");
    return;
  }
  const HalApi& hal = hal_api();
  const int id = hal.init(name);
  if (id < 0) fail("hal_init", name, id);
  comp_id_ = id;
  // hal_init succeeds without LinuxCNC too (it creates an empty HAL of its
  // own): without motion's pin the daemon would command nothing, unnoticed.
  hal_type_t type{};
  hal_data_u* value = nullptr;
  bool connected = false;
  if (hal.get_pin_value_by_name("motion.adaptive-feed", &type, &value, &connected) != 0) {
    hal.exit(comp_id_);
    comp_id_ = -1;
    throw std::runtime_error(std::string("linuxcnc: no pin motion.adaptive-feed in HAL: LinuxCNC (motmod) is not "
                                         "running for this user, or its HAL file has not loaded motion yet; start "
                                         "LinuxCNC first or load cncfnnd after motmod (docs/linuxcnc.md); component '") +
                             name + "' removed");
  }
  const std::string prefix(name);
  auto check = [&](int rc, const char* pin) {
    if (rc == 0) return;
    hal.exit(comp_id_);
    comp_id_ = -1;
    fail("hal_pin_new " + prefix + "." + pin, name, rc);
  };
  auto alloc = [&](std::size_t size) {
    void* p = hal.malloc(static_cast<long>(size));
    if (p == nullptr) {
      hal.exit(comp_id_);
      comp_id_ = -1;
      fail("hal_malloc", name, 0);
    }
    return p;
  };
  auto p = [&](const char* pin) { return prefix + "." + pin; };
  if (groups_.cnc) {
    auto* s = static_cast<HalSlots*>(alloc(sizeof(HalSlots)));
    check(hal.pin_float_new(p("adaptive-feed").c_str(), HAL_OUT, &s->adaptive_feed, id), "adaptive-feed");
    check(hal.pin_bit_new(p("feed-hold").c_str(), HAL_OUT, &s->feed_hold, id), "feed-hold");
    check(hal.pin_bit_new(p("adaptive-enable").c_str(), HAL_OUT, &s->adaptive_enable, id), "adaptive-enable");
    check(hal.pin_bit_new(p("program-running").c_str(), HAL_IN, &s->program_running, id), "program-running");
    check(hal.pin_float_new(p("feed-override").c_str(), HAL_IN, &s->feed_override, id), "feed-override");
    check(hal.pin_float_new(p("current-vel").c_str(), HAL_IN, &s->current_vel, id), "current-vel");
    check(hal.pin_float_new(p("programmed-feed").c_str(), HAL_IN, &s->programmed_feed, id), "programmed-feed");
    check(hal.pin_float_new(p("spindle-speed").c_str(), HAL_IN, &s->spindle_speed, id), "spindle-speed");
    check(hal.pin_s32_new(p("tool-number").c_str(), HAL_IN, &s->tool_number, id), "tool-number");
    // Defaults while unconnected: the programmed feed, LinuxCNC's override at 100 %.
    *s->adaptive_feed = 1.0;
    *s->feed_override = 1.0;
    cnc_ = Pins{ref<double>(&s->adaptive_feed),   ref<bool>(&s->feed_hold),       ref<bool>(&s->adaptive_enable),
                ref<bool>(&s->program_running),   ref<double>(&s->feed_override), ref<double>(&s->current_vel),
                ref<double>(&s->programmed_feed), ref<double>(&s->spindle_speed), ref<std::int32_t>(&s->tool_number)};
  }
  if (groups_.force) {
    auto* f = static_cast<HalForceSlots*>(alloc(sizeof(HalForceSlots)));
    check(hal.pin_float_new(p("force-x").c_str(), HAL_IN, &f->force_x, id), "force-x");
    check(hal.pin_float_new(p("force-y").c_str(), HAL_IN, &f->force_y, id), "force-y");
    check(hal.pin_float_new(p("force-z").c_str(), HAL_IN, &f->force_z, id), "force-z");
    check(hal.pin_bit_new(p("force-valid").c_str(), HAL_IN, &f->force_valid, id), "force-valid");
    check(hal.pin_s32_new(p("force-seq").c_str(), HAL_IN, &f->force_seq, id), "force-seq");
    // Unconnected force-valid reads TRUE: the bit is optional (docs/linuxcnc.md).
    *f->force_valid = true;
    force_ = ForcePins{ref<double>(&f->force_x), ref<double>(&f->force_y), ref<double>(&f->force_z),
                       ref<bool>(&f->force_valid), ref<std::int32_t>(&f->force_seq)};
  }
  check(hal.ready(id), "(hal_ready)");
  name_ = name;
}

}  // namespace cncfnn::hal::linuxcnc
