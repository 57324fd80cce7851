#include "hal/linuxcnc_force_source.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace cncfnn::hal {

LinuxCncForceSource::LinuxCncForceSource(LinuxCncConfig config, std::unique_ptr<linuxcnc::ForcePinProvider> provider)
    : config_((validate_or_throw(config), std::move(config))),
      provider_(std::move(provider)),
      seq_timeout_ns_(config_.force_seq_timeout_us * 1000) {
  if (!provider_) throw std::invalid_argument("linuxcnc: no HAL force pin provider");
}

void LinuxCncForceSource::configure() {
  if (configured_) return;
  pins_ = provider_->create_force(config_.component.c_str());
  if (!pins_.complete()) throw std::runtime_error("linuxcnc: component '" + config_.component + "' lacks force pins");
  configured_ = true;
}

void LinuxCncForceSource::activate() {
  if (!configured_) configure();
  last_seq_change_ns_ = -1;  // the timeout starts at the first read
  stale_ = false;
  active_ = true;
}

void LinuxCncForceSource::deactivate() noexcept { active_ = false; }

Status LinuxCncForceSource::read(std::int64_t now_ns, ForceBlock& out) noexcept {
  out.count = 0;
  out.fault_flags = kSensorFaultNone;
  if (!active_) return Status::kNotActive;
  const double fx = pins_.force_x.get();
  const double fy = pins_.force_y.get();
  const double fz = pins_.force_z.get();
  const bool valid = pins_.force_valid.get();
  const std::int32_t seq = pins_.force_seq.get();
  if (last_seq_change_ns_ < 0 || seq != last_seq_) {
    last_seq_ = seq;
    last_seq_change_ns_ = now_ns;
  }
  if (seq_timeout_ns_ > 0 && now_ns - last_seq_change_ns_ > seq_timeout_ns_) {
    if (!stale_) ++counters_.stream_timeouts;
    stale_ = true;
    out.t_ns = last_seq_change_ns_;
    out.fault_flags = kSensorFaultStale;
    return Status::kStale;
  }
  stale_ = false;
  std::uint32_t flags = kSensorFaultNone;
  if (!std::isfinite(fx) || !std::isfinite(fy) || !std::isfinite(fz)) flags |= kSensorFaultNotFinite;
  if (!valid) flags |= kSensorFaultRange;
  out.fault_flags = flags;
  if (flags != kSensorFaultNone) {
    ++counters_.frames_rejected;
    return Status::kFault;
  }
  out.samples[0] = ForceSample{fx, fy, fz, now_ns};
  out.count = 1;
  out.t_ns = now_ns;
  ++counters_.frames_ok;
  return Status::kOk;
}

}  // namespace cncfnn::hal
