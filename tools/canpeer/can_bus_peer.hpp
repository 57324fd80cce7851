#pragma once
// The bus peer: plays the dynamometer node and the FANUC gateway of
// docs/can-protocol.md on a CAN interface, driven by a simulated machine in
// real time, with fault injection. Used by tools/cncfnn-canpeer and the HIL
// tests, so the daemon runs unchanged against a separate process.
//
// Gateway semantics: an accepted override command with "control active"
// is written to the CNC (latched at the next PMC scan by the plant); a command
// with it clear, or no valid command for command_timeout_s, hands the CNC
// back to the panel override (100 %). A feed hold the daemon requested
// (the hand-back's "hold latched by AFC" bit, or the last command in control)
// stays latched through the hand-back until the operator's cycle start at the
// panel (operator_cycle_start()); docs/can-protocol.md, "Hand-back".

#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "hal/socketcan_config.hpp"
#include "hal/socketcan_socket.hpp"
#include "sim/ad_decoder.hpp"
#include "sim/machine_model.hpp"

namespace cncfnn::canpeer {

/// What the peer needs from a simulated machine.
class PeerPlant {
 public:
  virtual ~PeerPlant() = default;
  /// Advance to `t_ns` (since the start), monotonically.
  virtual void advance_to(std::int64_t t_ns) noexcept = 0;
  virtual void command(int override_pct, bool feed_hold) noexcept = 0;
  virtual void force_n(double& fx, double& fy, double& fz) const noexcept = 0;
  [[nodiscard]] virtual int applied_override_pct() const noexcept = 0;
  [[nodiscard]] virtual double actual_feed_mm_per_min() const noexcept = 0;
  [[nodiscard]] virtual double programmed_feed_mm_per_min() const noexcept = 0;
  [[nodiscard]] virtual bool feed_hold() const noexcept = 0;
  [[nodiscard]] virtual bool cycle_running() const noexcept = 0;
  /// The amplifier's input was saturated during the last millisecond.
  [[nodiscard]] virtual bool overload() const noexcept { return false; }
  /// The active tool (T word); 0: none reported.
  [[nodiscard]] virtual int tool_number() const noexcept { return 0; }
};

/// The simulated machine (sim::MachineModel: cutting force, Kistler 9257A,
/// charge amplifier, PCL-818HG, FANUC CNC) behind the peer. The dynamometer
/// node converts the A/D words to newtons as the card's driver does
/// (decode_ad_block) and sends the mean of the scans of the last millisecond
/// (decimation from the A/D scan rate to the node's frame rate). Override and
/// feed hold go to the CNC model as G012 / *SP, latched at its PMC scan.
class MachinePlant final : public PeerPlant {
 public:
  /// Throws std::invalid_argument (from MachineModel) on a bad config.
  MachinePlant(const sim::MachineConfig& config, std::uint64_t seed);
  void advance_to(std::int64_t t_ns) noexcept override;
  void command(int override_pct, bool feed_hold) noexcept override;
  void force_n(double& fx, double& fy, double& fz) const noexcept override;
  [[nodiscard]] int applied_override_pct() const noexcept override { return model_.cnc().applied_override_pct(); }
  [[nodiscard]] double actual_feed_mm_per_min() const noexcept override {
    return model_.cnc().actual_feed_mm_per_min();
  }
  [[nodiscard]] double programmed_feed_mm_per_min() const noexcept override {
    return model_.cnc().programmed_feed_mm_per_min();
  }
  [[nodiscard]] bool feed_hold() const noexcept override { return model_.cnc().feed_hold(); }
  [[nodiscard]] bool cycle_running() const noexcept override { return model_.cnc().cycle_running(); }
  [[nodiscard]] bool overload() const noexcept override { return overload_; }
  [[nodiscard]] int tool_number() const noexcept override { return model_.config().cnc.tool_number; }
  [[nodiscard]] const sim::MachineModel& model() const noexcept { return model_; }

 private:
  sim::MachineModel model_;
  bool overload_ = false;
  sim::AdDecoderConfig decoder_;
  std::vector<sim::DecodedForce> scans_;  // sized for one 1 ms advance
  std::uint32_t decode_flags_ = 0;
  sim::DecodedForce last_{};
};

/// A small stand-in machine with known, simple dynamics (used by tests that
/// need a plant whose gain they know): FANUC timing
/// (override and feed hold latched once per 8 ms PMC scan, 20 ms drive dead
/// time, 100 ms first-order feed lag), mean cutting force proportional to the
/// actual feed and to the axial depth (which doubles between 2 s and 4 s, as
/// in Zhou et al.'s varying-depth test), plus a tooth-passing ripple at
/// 40 Hz.
class ProfilePlant final : public PeerPlant {
 public:
  struct Params {
    double programmed_feed_mm_per_min = 240.0;
    double force_n_per_mm_per_min = 3.125;  ///< 750 N at 240 mm/min, nominal depth
    double depth_step_start_s = 2.0;
    double depth_step_end_s = 4.0;
    double depth_step_factor = 2.0;
    double tooth_frequency_hz = 40.0;  ///< 1200 rpm, 2 teeth (the simulator's default scenario)
    double ripple_share = 0.3;
    double pmc_scan_s = 0.008;
    double drive_dead_time_s = 0.020;
    double drive_time_constant_s = 0.100;
    double noise_n = 0.0;  ///< rms of white measurement noise on Fx (amplifier noise; 0 = none)
    std::uint64_t seed = 1;
  };
  explicit ProfilePlant(const Params& p);
  void advance_to(std::int64_t t_ns) noexcept override;
  void command(int override_pct, bool feed_hold) noexcept override;
  void force_n(double& fx, double& fy, double& fz) const noexcept override;
  [[nodiscard]] int applied_override_pct() const noexcept override { return applied_pct_; }
  [[nodiscard]] double actual_feed_mm_per_min() const noexcept override { return feed_; }
  [[nodiscard]] double programmed_feed_mm_per_min() const noexcept override { return p_.programmed_feed_mm_per_min; }
  [[nodiscard]] bool feed_hold() const noexcept override { return hold_; }
  [[nodiscard]] bool cycle_running() const noexcept override { return true; }

 private:
  Params p_;
  std::int64_t t_ns_ = 0;
  std::int64_t next_scan_ns_ = 0;
  int requested_pct_ = 100;
  bool requested_hold_ = false;
  int applied_pct_ = 100;
  bool hold_ = false;
  double feed_ = 0.0;
  std::vector<double> dead_time_;  // commanded feed per ms, ring
  std::size_t dead_index_ = 0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
  double noise_x_n_ = 0.0;  // this millisecond's noise
};

enum class PeerFault : std::uint8_t {
  kDrop,           ///< drop a share of the frames
  kDelay,          ///< hold every frame back by delay_s
  kCorruptCrc,     ///< flip a CRC bit
  kFreezeCounter,  ///< repeat the same counter value
  kSilent,         ///< send nothing (data and heartbeat)
  kBabble,         ///< flood babble_id with garbage frames
  kOutOfRange,     ///< Fx = 7000 N (force) / actual feed 65000 mm/min (status)
};

enum class PeerNode : std::uint8_t { kDynamometer, kGateway };

/// Force samples one step skipped because the peer fell behind real time
/// (the host or the VM did not run it): indices [first, first + count) of
/// the force stream, sample i being due at (i + 1) / force_rate_hz. Lets a
/// test tell a starved peer from frames lost on the way.
struct SkippedSpan {
  std::uint64_t first = 0;
  std::uint64_t count = 0;
};

struct FaultWindow {
  PeerFault kind = PeerFault::kSilent;
  PeerNode node = PeerNode::kDynamometer;
  double start_s = 0.0;
  double duration_s = 0.0;
  double drop_share = 0.5;
  double delay_s = 0.05;
  std::uint32_t babble_id = 0x110;
  int babble_frames_per_ms = 20;
};

struct CanPeerConfig {
  hal::SocketCanConfig bus;         ///< interface and IDs, the daemon's own struct
  double force_rate_hz = 1000.0;
  double status_period_s = 0.008;   ///< one status per PMC scan
  double heartbeat_period_s = 0.1;
  double command_timeout_s = 0.1;   ///< no valid command this long -> panel override
  std::uint64_t seed = 1;
};

struct CanPeerStats {
  std::uint64_t force_sent = 0;
  std::uint64_t samples_skipped = 0;  ///< not measured: the peer fell behind real time
  std::uint64_t skipped_spans_lost = 0;  ///< skips beyond the span log's capacity
  std::int64_t max_step_gap_ns = 0;   ///< longest time between two step() calls (stalls)
  std::uint64_t status_sent = 0;
  std::uint64_t heartbeats_sent = 0;
  std::uint64_t dropped = 0;
  std::uint64_t delayed = 0;
  std::uint64_t corrupted = 0;
  std::uint64_t babble_sent = 0;
  std::uint64_t send_failed = 0;
  std::uint64_t commands_ok = 0;
  std::uint64_t commands_rejected = 0;
  std::uint64_t command_timeouts = 0;
  std::uint64_t operator_releases = 0;  ///< latched holds released by operator_cycle_start()
  int last_command_pct = -1;
};

class CanBusPeer {
 public:
  /// Throws std::invalid_argument on a bad config or fault window.
  CanBusPeer(const CanPeerConfig& config, PeerPlant& plant, std::vector<FaultWindow> faults);
  /// Opens the socket (throws with the interface name).
  void open();
  /// One real-time step at `t_ns` since the start: receive commands, advance
  /// the plant, send what is due. No allocation, no blocking.
  void step(std::int64_t t_ns) noexcept;
  /// What step() does with one received override command frame (public for
  /// tests without CAN).
  void accept_command(const hal::can::Frame& f, std::int64_t t_ns) noexcept;
  [[nodiscard]] const CanPeerStats& stats() const noexcept { return stats_; }
  [[nodiscard]] bool control_accepted() const noexcept { return control_accepted_; }
  /// The skips so far, oldest first (the first kMaxSkippedSpans of them).
  [[nodiscard]] std::span<const SkippedSpan> skipped_spans() const noexcept {
    return {skipped_.data(), skipped_count_};
  }
  static constexpr std::size_t kMaxSkippedSpans = 65536;
  /// The operator presses cycle start at the panel: releases a latched hold.
  void operator_cycle_start() noexcept;
  /// A hold the daemon requested is latched and waits for the operator.
  [[nodiscard]] bool hold_latched() const noexcept { return hold_latched_; }

 private:
  struct Pending {
    hal::can::Frame frame;
    std::int64_t due_ns;
  };
  const FaultWindow* active_fault(PeerNode node, std::int64_t t_ns) const noexcept;
  void receive_commands(std::int64_t t_ns) noexcept;
  void hand_back(bool hold_requested) noexcept;
  void emit(PeerNode node, hal::can::Frame f, std::int64_t t_ns) noexcept;
  void transmit(const hal::can::Frame& f) noexcept;
  void flush_delayed(std::int64_t t_ns) noexcept;

  CanPeerConfig config_;
  PeerPlant& plant_;
  std::vector<FaultWindow> faults_;
  hal::CanSocket socket_;
  std::vector<Pending> delayed_;  // ring, sized at construction
  std::vector<SkippedSpan> skipped_;  // sized at construction
  std::size_t skipped_count_ = 0;
  std::size_t delayed_head_ = 0;
  std::size_t delayed_count_ = 0;
  std::mt19937_64 rng_;
  std::uint64_t force_index_ = 0;
  std::int64_t next_status_ns_ = 0;
  std::int64_t next_heartbeat_ns_ = 0;
  std::int64_t last_command_ns_ = 0;
  std::int64_t last_step_ns_ = -1;
  std::uint8_t force_counter_ = 0;
  std::uint8_t status_counter_ = 0;
  std::uint8_t dyn_hb_counter_ = 0;
  std::uint8_t gw_hb_counter_ = 0;
  bool control_accepted_ = false;
  bool afc_hold_ = false;      // the last command in control requested feed hold
  bool hold_latched_ = false;  // kept through the hand-back until the operator
  hal::can::CounterCheck command_counter_;
  CanPeerStats stats_;
};

}  // namespace cncfnn::canpeer
