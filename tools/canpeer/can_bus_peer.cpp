#include "tools/canpeer/can_bus_peer.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include "hal/monotonic_clock.hpp"

namespace cncfnn::canpeer {
namespace {

namespace can = hal::can;
using hal::kNsPerS;

constexpr std::int64_t kNsPerMs = 1000000;
constexpr std::size_t kDelayCapacity = 16384;
constexpr std::uint64_t kMaxForceBurst = 8;  // samples sent in one step at most
constexpr double kOutOfRangeForceN = 7000.0;
constexpr std::uint16_t kOutOfRangeFeed = 65000;
constexpr int kPanelOverridePct = 100;  // the operator's override switch

std::int64_t to_ns(double s) { return static_cast<std::int64_t>(std::llround(s * kNsPerS)); }

}  // namespace

// ----------------------------------------------------------- ProfilePlant
ProfilePlant::ProfilePlant(const Params& p)
    : p_(p),
      dead_time_(static_cast<std::size_t>(std::max(1.0, std::round(p.drive_dead_time_s * 1000.0))), 0.0),
      rng_(p.seed) {
  if (!(p.pmc_scan_s > 0.0) || !(p.drive_time_constant_s > 0.0) || !(p.drive_dead_time_s >= 0.0)) {
    throw std::invalid_argument("ProfilePlant: pmc_scan_s and drive_time_constant_s must be > 0, dead time >= 0");
  }
  if (!(p.noise_n >= 0.0)) throw std::invalid_argument("ProfilePlant: noise_n must be >= 0");
}

void ProfilePlant::command(int override_pct, bool feed_hold) noexcept {
  requested_pct_ = override_pct < 0 ? 0 : (override_pct > 254 ? 254 : override_pct);
  requested_hold_ = feed_hold;
}

void ProfilePlant::advance_to(std::int64_t t_ns) noexcept {
  // 1 ms internal steps: the dead time line is per ms.
  while (t_ns_ + kNsPerMs <= t_ns) {
    t_ns_ += kNsPerMs;
    if (t_ns_ >= next_scan_ns_) {  // the PMC ladder latches G012 and *SP once per scan
      applied_pct_ = requested_pct_;
      hold_ = requested_hold_;
      next_scan_ns_ += to_ns(p_.pmc_scan_s);
    }
    const double commanded = hold_ ? 0.0 : p_.programmed_feed_mm_per_min * applied_pct_ / 100.0;
    const double delayed = dead_time_[dead_index_];
    dead_time_[dead_index_] = commanded;
    dead_index_ = (dead_index_ + 1) % dead_time_.size();
    const double alpha = 1.0 - std::exp(-0.001 / p_.drive_time_constant_s);
    feed_ += alpha * (delayed - feed_);
    if (p_.noise_n > 0.0) noise_x_n_ = p_.noise_n * noise_(rng_);
  }
}

void ProfilePlant::force_n(double& fx, double& fy, double& fz) const noexcept {
  const double t_s = static_cast<double>(t_ns_) / kNsPerS;
  const bool deep = t_s >= p_.depth_step_start_s && t_s < p_.depth_step_end_s;
  const double mean = p_.force_n_per_mm_per_min * feed_ * (deep ? p_.depth_step_factor : 1.0);
  const double ripple = 1.0 + p_.ripple_share * std::sin(2.0 * std::numbers::pi * p_.tooth_frequency_hz * t_s);
  fx = mean * ripple;
  fy = 0.5 * fx;
  fz = 0.3 * fx;
  fx += noise_x_n_;
}

// ----------------------------------------------------------- MachinePlant
namespace {
sim::MachineConfig with_1ms_advance(sim::MachineConfig c) {
  c.max_advance_s = std::max(c.max_advance_s, 0.001);
  return c;
}
}  // namespace

MachinePlant::MachinePlant(const sim::MachineConfig& config, std::uint64_t seed)
    : model_(with_1ms_advance(config), seed) {
  decoder_ = model_.decoder_config();
  scans_.resize(static_cast<std::size_t>(std::ceil(model_.adc().scan_rate_hz * 0.001)) + 2);
}

void MachinePlant::advance_to(std::int64_t t_ns) noexcept {
  while (model_.t_ns() + kNsPerMs <= t_ns) {
    model_.advance(kNsPerMs);
    decode_flags_ = 0;
    const std::size_t n = sim::decode_ad_block(model_.ad_words(), decoder_, scans_, decode_flags_);
    overload_ = (decode_flags_ & sim::kAdDecodeFlagRail) != 0;
    if (n == 0) continue;
    sim::DecodedForce mean{};
    for (std::size_t i = 0; i < n; ++i) {
      mean.fx_n += scans_[i].fx_n;
      mean.fy_n += scans_[i].fy_n;
      mean.fz_n += scans_[i].fz_n;
    }
    last_ = {mean.fx_n / n, mean.fy_n / n, mean.fz_n / n};
  }
}

void MachinePlant::command(int override_pct, bool feed_hold) noexcept {
  model_.cnc().write_g012(sim::FanucCnc::g012_from_percent(override_pct));
  model_.cnc().request_feed_hold(feed_hold);
}

void MachinePlant::force_n(double& fx, double& fy, double& fz) const noexcept {
  fx = last_.fx_n;
  fy = last_.fy_n;
  fz = last_.fz_n;
}

// ------------------------------------------------------------- CanBusPeer
CanBusPeer::CanBusPeer(const CanPeerConfig& config, PeerPlant& plant, std::vector<FaultWindow> faults)
    : config_(config),
      plant_(plant),
      faults_(std::move(faults)),
      delayed_(kDelayCapacity),
      skipped_(kMaxSkippedSpans),
      rng_(config.seed),
      command_counter_(static_cast<std::uint8_t>(config.bus.max_counter_delta)) {
  hal::validate_or_throw(config_.bus, "peer.bus");
  if (!(config_.force_rate_hz >= 10.0 && config_.force_rate_hz <= 10000.0)) {
    throw std::invalid_argument("peer.force_rate_hz = " + std::to_string(config_.force_rate_hz) +
                                ": must be in [10, 10000] Hz");
  }
  if (!(config_.status_period_s >= 0.001 && config_.status_period_s <= 1.0)) {
    throw std::invalid_argument("peer.status_period_s = " + std::to_string(config_.status_period_s) +
                                ": must be in [0.001, 1] s");
  }
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    const FaultWindow& f = faults_[i];
    const std::string key = "peer.faults[" + std::to_string(i) + "]";
    if (!(f.start_s >= 0.0) || !(f.duration_s > 0.0)) {
      throw std::invalid_argument(key + ": start must be >= 0 s and duration > 0 s");
    }
    if (!(f.drop_share >= 0.0 && f.drop_share <= 1.0)) {
      throw std::invalid_argument(key + ".drop_share = " + std::to_string(f.drop_share) + ": must be in [0, 1]");
    }
    if (!(f.delay_s >= 0.0 && f.delay_s <= 5.0)) {
      throw std::invalid_argument(key + ".delay_s = " + std::to_string(f.delay_s) + ": must be in [0, 5] s");
    }
    if (f.babble_id > 0x7FF || f.babble_frames_per_ms < 1 || f.babble_frames_per_ms > 200) {
      throw std::invalid_argument(key + ": babble_id must be <= 0x7FF and babble_frames_per_ms in [1, 200]");
    }
  }
}

void CanBusPeer::open() {
  const std::uint32_t ids[] = {config_.bus.override_id, config_.bus.heartbeat_id(config_.bus.daemon_node)};
  socket_.open(config_.bus.interface, ids, /*error_frames=*/false);
}

const FaultWindow* CanBusPeer::active_fault(PeerNode node, std::int64_t t_ns) const noexcept {
  for (const FaultWindow& f : faults_) {
    if (f.node == node && t_ns >= to_ns(f.start_s) && t_ns < to_ns(f.start_s + f.duration_s)) return &f;
  }
  return nullptr;
}

void CanBusPeer::accept_command(const can::Frame& f, std::int64_t t_ns) noexcept {
  can::OverridePayload p;
  std::uint8_t counter = 0;
  if (can::decode_override(f, p, counter) != can::DecodeError::kNone) {
    ++stats_.commands_rejected;
    return;
  }
  const can::CounterVerdict v = command_counter_.check(counter);
  if (v == can::CounterVerdict::kRepeated || v == can::CounterVerdict::kJumped) {
    ++stats_.commands_rejected;
    return;
  }
  ++stats_.commands_ok;
  last_command_ns_ = t_ns;
  stats_.last_command_pct = p.override_pct;
  if (p.control_active) {
    control_accepted_ = true;
    afc_hold_ = p.feed_hold;  // in control the daemon may still release its own hold
    plant_.command(p.override_pct, p.feed_hold || hold_latched_);
  } else {
    // "Hold latched by AFC" set, or a hold the daemon requested while in
    // control: it stays through the hand-back.
    hand_back(p.feed_hold);
  }
}

void CanBusPeer::hand_back(bool hold_requested) noexcept {
  control_accepted_ = false;
  hold_latched_ = hold_latched_ || hold_requested || afc_hold_;
  afc_hold_ = false;
  plant_.command(kPanelOverridePct, hold_latched_);
}

void CanBusPeer::operator_cycle_start() noexcept {
  if (!hold_latched_) return;
  hold_latched_ = false;
  ++stats_.operator_releases;
  if (!control_accepted_) plant_.command(kPanelOverridePct, false);
}

void CanBusPeer::receive_commands(std::int64_t t_ns) noexcept {
  can::Frame f;
  for (int budget = 0; budget < 1024; ++budget) {
    const hal::CanSocket::Rx r = socket_.receive(f);
    if (r != hal::CanSocket::Rx::kFrame) break;
    if (f.id != config_.bus.override_id) continue;  // the daemon's heartbeat: not needed here
    accept_command(f, t_ns);
  }
  if (control_accepted_ && t_ns - last_command_ns_ > to_ns(config_.command_timeout_s)) {
    ++stats_.command_timeouts;
    command_counter_.reset();
    hand_back(false);
  }
}

void CanBusPeer::transmit(const can::Frame& f) noexcept {
  if (!socket_.send(f)) ++stats_.send_failed;
}

void CanBusPeer::emit(PeerNode node, can::Frame f, std::int64_t t_ns) noexcept {
  const FaultWindow* fault = active_fault(node, t_ns);
  if (fault) {
    switch (fault->kind) {
      case PeerFault::kSilent: ++stats_.dropped; return;
      case PeerFault::kDrop:
        if (std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < fault->drop_share) {
          ++stats_.dropped;
          return;
        }
        break;
      case PeerFault::kCorruptCrc:
        f.data[0] ^= 0x01;
        ++stats_.corrupted;
        break;
      case PeerFault::kDelay:
        if (delayed_count_ < delayed_.size()) {
          delayed_[(delayed_head_ + delayed_count_) % delayed_.size()] = {f, t_ns + to_ns(fault->delay_s)};
          ++delayed_count_;
          ++stats_.delayed;
        } else {
          ++stats_.dropped;
        }
        return;
      case PeerFault::kFreezeCounter:  // handled where the counter advances
      case PeerFault::kBabble:         // handled in step()
      case PeerFault::kOutOfRange:     // handled where the payload is built
        break;
    }
  }
  transmit(f);
}

void CanBusPeer::flush_delayed(std::int64_t t_ns) noexcept {
  while (delayed_count_ > 0 && delayed_[delayed_head_].due_ns <= t_ns) {
    transmit(delayed_[delayed_head_].frame);
    delayed_head_ = (delayed_head_ + 1) % delayed_.size();
    --delayed_count_;
  }
}

void CanBusPeer::step(std::int64_t t_ns) noexcept {
  const std::int64_t step_ns = last_step_ns_ >= 0 ? t_ns - last_step_ns_ : kNsPerMs;
  if (last_step_ns_ >= 0) stats_.max_step_gap_ns = std::max(stats_.max_step_gap_ns, step_ns);
  last_step_ns_ = t_ns;
  // Babble is a rate per ms: a longer step sends more (at most 8 ms worth after a stall).
  const std::int64_t babble_ms = std::clamp<std::int64_t>((step_ns + kNsPerMs / 2) / kNsPerMs, 1, 8);
  receive_commands(t_ns);
  flush_delayed(t_ns);
  const FaultWindow* dyn_fault = active_fault(PeerNode::kDynamometer, t_ns);
  const FaultWindow* gw_fault = active_fault(PeerNode::kGateway, t_ns);
  const bool dyn_frozen = dyn_fault && dyn_fault->kind == PeerFault::kFreezeCounter;
  const bool gw_frozen = gw_fault && gw_fault->kind == PeerFault::kFreezeCounter;

  // Force samples due up to t_ns at the node's rate.
  const auto due = static_cast<std::uint64_t>(static_cast<double>(t_ns) * config_.force_rate_hz / kNsPerS);
  // After a stall (or a late start) a real node has not measured the samples
  // it missed: skip them instead of sending a burst the receivers would drop.
  if (due > force_index_ + kMaxForceBurst) {
    stats_.samples_skipped += due - kMaxForceBurst - force_index_;
    if (skipped_count_ < skipped_.size()) {
      skipped_[skipped_count_++] = {force_index_, due - kMaxForceBurst - force_index_};
    } else {
      ++stats_.skipped_spans_lost;
    }
    force_index_ = due - kMaxForceBurst;
  }
  for (; force_index_ < due; ++force_index_) {
    // Each sample at its own time: with steps longer than the sample period
    // (or after a stall) the samples of one step differ.
    plant_.advance_to(std::min(t_ns, static_cast<std::int64_t>(static_cast<double>(force_index_ + 1) * kNsPerS /
                                                               config_.force_rate_hz)));
    can::ForcePayload p;
    plant_.force_n(p.fx_n, p.fy_n, p.fz_n);
    p.amplifier_overload = plant_.overload();
    if (dyn_fault && dyn_fault->kind == PeerFault::kOutOfRange) p.fx_n = kOutOfRangeForceN;
    emit(PeerNode::kDynamometer, can::encode_force(config_.bus.force_id, force_counter_, p), t_ns);
    ++stats_.force_sent;
    if (!dyn_frozen) force_counter_ = can::next_counter(force_counter_);
  }
  plant_.advance_to(t_ns);
  if (t_ns >= next_status_ns_) {
    next_status_ns_ = std::max(next_status_ns_ + to_ns(config_.status_period_s), t_ns);
    can::StatusPayload s;
    s.applied_override_pct = static_cast<std::uint8_t>(plant_.applied_override_pct());
    s.actual_feed_mm_per_min = static_cast<std::uint16_t>(std::lround(plant_.actual_feed_mm_per_min()));
    s.programmed_feed_mm_per_min = static_cast<std::uint16_t>(std::lround(plant_.programmed_feed_mm_per_min()));
    s.feed_hold = plant_.feed_hold();
    s.cycle_running = plant_.cycle_running();
    s.control_accepted = control_accepted_;
    s.tool_number = static_cast<std::uint8_t>(std::clamp(plant_.tool_number(), 0, 255));
    if (gw_fault && gw_fault->kind == PeerFault::kOutOfRange) s.actual_feed_mm_per_min = kOutOfRangeFeed;
    emit(PeerNode::kGateway, can::encode_status(config_.bus.status_id, status_counter_, s), t_ns);
    ++stats_.status_sent;
    if (!gw_frozen) status_counter_ = can::next_counter(status_counter_);
  }
  if (t_ns >= next_heartbeat_ns_) {
    next_heartbeat_ns_ = std::max(next_heartbeat_ns_ + to_ns(config_.heartbeat_period_s), t_ns);
    const auto uptime_ms = static_cast<std::uint32_t>(t_ns / kNsPerMs);
    const auto dyn = static_cast<std::uint8_t>(config_.bus.dynamometer_node);
    const auto gw = static_cast<std::uint8_t>(config_.bus.gateway_node);
    emit(PeerNode::kDynamometer,
         can::encode_heartbeat(config_.bus.heartbeat_id(dyn), dyn_hb_counter_,
                               {can::NodeState::kOperational, dyn, uptime_ms}),
         t_ns);
    emit(PeerNode::kGateway,
         can::encode_heartbeat(config_.bus.heartbeat_id(gw), gw_hb_counter_,
                               {can::NodeState::kOperational, gw, uptime_ms}),
         t_ns);
    stats_.heartbeats_sent += 2;
    if (!dyn_frozen) dyn_hb_counter_ = can::next_counter(dyn_hb_counter_);
    if (!gw_frozen) gw_hb_counter_ = can::next_counter(gw_hb_counter_);
  }
  for (const FaultWindow* f : {dyn_fault, gw_fault}) {
    if (!f || f->kind != PeerFault::kBabble) continue;
    for (std::int64_t i = 0; i < f->babble_frames_per_ms * babble_ms; ++i) {
      can::Frame b;
      b.id = f->babble_id;
      b.dlc = 8;
      const std::uint64_t r = rng_();
      for (int k = 0; k < 8; ++k) b.data[k] = static_cast<std::uint8_t>(r >> (8 * k));
      transmit(b);
      ++stats_.babble_sent;
    }
  }
}

}  // namespace cncfnn::canpeer
