// `force_source: linuxcnc` over pin memory outside HAL (ForcePinStorage):
// one sample per read stamped with the cycle time, the fault bits for NaN,
// force-valid FALSE and a force-seq that stopped, and that read() allocates
// nothing and takes no lock.
#include "hal/linuxcnc_force_source.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include "tests/daemon/alloc_lock_counter.hpp"

namespace cncfnn::hal {
namespace {

class StorageProvider final : public linuxcnc::ForcePinProvider {
 public:
  explicit StorageProvider(linuxcnc::ForcePinStorage& s) : s_(s) {}
  linuxcnc::ForcePins create_force(const char* name) override {
    created_as = name;
    return s_.pins();
  }
  std::string created_as;

 private:
  linuxcnc::ForcePinStorage& s_;
};

struct Rig {
  linuxcnc::ForcePinStorage pins;
  StorageProvider* provider = nullptr;
  std::unique_ptr<LinuxCncForceSource> source;
  explicit Rig(LinuxCncConfig cfg = {}) {
    auto p = std::make_unique<StorageProvider>(pins);
    provider = p.get();
    source = std::make_unique<LinuxCncForceSource>(cfg, std::move(p));
  }
};

constexpr std::int64_t kMs = 1'000'000;

TEST(LinuxCncForceSource, OneSamplePerReadWithTheCycleTimeFromTheComponentsPins) {
  LinuxCncConfig cfg;
  cfg.component = "mill3";
  Rig r(cfg);
  ForceBlock b;
  EXPECT_EQ(r.source->read(0, b), Status::kNotActive);
  EXPECT_EQ(b.count, 0u);
  r.source->activate();
  EXPECT_EQ(r.provider->created_as, "mill3");
  r.pins.force_x = 120.5;
  r.pins.force_y = -33.0;
  r.pins.force_z = 7.25;
  ASSERT_EQ(r.source->read(5 * kMs, b), Status::kOk);
  ASSERT_EQ(b.count, 1u);
  EXPECT_EQ(b.samples[0].fx_n, 120.5);
  EXPECT_EQ(b.samples[0].fy_n, -33.0);
  EXPECT_EQ(b.samples[0].fz_n, 7.25);
  EXPECT_EQ(b.samples[0].t_ns, 5 * kMs);
  EXPECT_EQ(b.t_ns, 5 * kMs);
  EXPECT_EQ(b.fault_flags, 0u);
  // The same value again is still a sample (a HAL pin has no age).
  ASSERT_EQ(r.source->read(6 * kMs, b), Status::kOk);
  EXPECT_EQ(b.samples[0].t_ns, 6 * kMs);
  EXPECT_EQ(r.source->link_counters().frames_ok, 2u);
  r.source->deactivate();
  EXPECT_EQ(r.source->read(7 * kMs, b), Status::kNotActive);
}

TEST(LinuxCncForceSource, NanOrInfinityOnAnyPinIsANotFiniteFaultWithoutSample) {
  Rig r;
  r.source->activate();
  ForceBlock b;
  for (double* pin : {&r.pins.force_x, &r.pins.force_y, &r.pins.force_z}) {
    for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                       -std::numeric_limits<double>::infinity()}) {
      *pin = bad;
      EXPECT_EQ(r.source->read(kMs, b), Status::kFault);
      EXPECT_EQ(b.count, 0u);
      EXPECT_EQ(b.fault_flags, static_cast<std::uint32_t>(kSensorFaultNotFinite));
      *pin = 10.0;
    }
  }
  EXPECT_EQ(r.source->link_counters().frames_rejected, 9u);
  EXPECT_EQ(r.source->read(2 * kMs, b), Status::kOk);
  EXPECT_EQ(b.count, 1u);
}

TEST(LinuxCncForceSource, ForceValidFalseIsARangeFaultWithoutSample) {
  Rig r;
  r.source->activate();
  ForceBlock b;
  r.pins.force_x = 50.0;
  r.pins.force_valid = false;
  EXPECT_EQ(r.source->read(kMs, b), Status::kFault);
  EXPECT_EQ(b.count, 0u);
  EXPECT_EQ(b.fault_flags, static_cast<std::uint32_t>(kSensorFaultRange));
  r.pins.force_x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(r.source->read(2 * kMs, b), Status::kFault);
  EXPECT_EQ(b.fault_flags, static_cast<std::uint32_t>(kSensorFaultRange | kSensorFaultNotFinite));
  r.pins.force_x = 50.0;
  r.pins.force_valid = true;
  EXPECT_EQ(r.source->read(3 * kMs, b), Status::kOk);
}

TEST(LinuxCncForceSource, ForceSeqUnchangedBeyondTheTimeoutIsStaleUntilItStepsAgain) {
  LinuxCncConfig cfg;
  cfg.force_seq_timeout_us = 20'000;
  Rig r(cfg);
  r.source->activate();
  ForceBlock b;
  r.pins.force_seq = 7;
  EXPECT_EQ(r.source->read(100 * kMs, b), Status::kOk);  // the timeout starts here
  EXPECT_EQ(r.source->read(120 * kMs, b), Status::kOk);  // exactly the timeout: still fresh
  EXPECT_EQ(r.source->read(121 * kMs, b), Status::kStale);
  EXPECT_EQ(b.count, 0u);
  EXPECT_EQ(b.fault_flags, static_cast<std::uint32_t>(kSensorFaultStale));
  EXPECT_EQ(b.t_ns, 100 * kMs);  // the last time the counter moved
  EXPECT_EQ(r.source->read(150 * kMs, b), Status::kStale);
  EXPECT_EQ(r.source->link_counters().stream_timeouts, 1u);  // one transition
  r.pins.force_seq = 8;
  EXPECT_EQ(r.source->read(151 * kMs, b), Status::kOk);
  EXPECT_EQ(b.count, 1u);
  // Any change counts (a counter that wraps or a reader that restarts at 0).
  r.pins.force_seq = -5;
  EXPECT_EQ(r.source->read(170 * kMs, b), Status::kOk);
  EXPECT_EQ(r.source->read(191 * kMs, b), Status::kStale);
  EXPECT_EQ(r.source->link_counters().stream_timeouts, 2u);
}

TEST(LinuxCncForceSource, WithoutTimeoutForceSeqIsNotWatched) {
  Rig r;
  r.source->activate();
  ForceBlock b;
  EXPECT_EQ(r.source->read(0, b), Status::kOk);
  EXPECT_EQ(r.source->read(60'000 * kMs, b), Status::kOk);
}

TEST(LinuxCncForceSource, BadTimeoutAndNullProviderAreRefusedNamingTheKey) {
  LinuxCncConfig cfg;
  cfg.force_seq_timeout_us = -1;
  linuxcnc::ForcePinStorage storage;
  try {
    LinuxCncForceSource s(cfg, std::make_unique<StorageProvider>(storage));
    FAIL() << "accepted a negative timeout";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("hal.linuxcnc.force_seq_timeout_us = -1: must be 0..10000000"),
              std::string::npos)
        << e.what();
  }
  cfg.force_seq_timeout_us = kMaxLinuxCncForceSeqTimeoutUs + 1;
  EXPECT_EQ(validate(cfg).size(), 1u);
  cfg.force_seq_timeout_us = kMaxLinuxCncForceSeqTimeoutUs;
  EXPECT_TRUE(validate(cfg).empty());
  EXPECT_THROW(LinuxCncForceSource(LinuxCncConfig{}, nullptr), std::invalid_argument);
}

TEST(LinuxCncForceSource, RealTimeReadAllocatesNothingAndTakesNoLock) {
  LinuxCncConfig cfg;
  cfg.force_seq_timeout_us = 20'000;
  Rig r(cfg);
  r.source->activate();
  ForceBlock b;
  std::uint64_t ok = 0;
  std::uint64_t samples = 0;
  test::reset_counts();
  test::set_counting_on_this_thread(true);
  for (int i = 0; i < 100'000; ++i) {
    r.pins.force_x = 0.01 * (i % 997);
    r.pins.force_y = (i % 1000) == 0 ? std::numeric_limits<double>::quiet_NaN() : 1.0;
    r.pins.force_seq = i / 10;  // steps every 10 reads (10 ms), within the timeout
    ok += r.source->read(static_cast<std::int64_t>(i) * kMs, b) == Status::kOk;
    samples += b.count;
  }
  test::set_counting_on_this_thread(false);
  EXPECT_EQ(test::counted_allocations(), 0u);
  EXPECT_EQ(test::counted_locks(), 0u);
  EXPECT_EQ(ok, 100'000u - 100u);  // the NaN reads are the only non-ok ones
  EXPECT_EQ(samples, ok);
  test::set_counting_on_this_thread(true);
  void* volatile p = ::operator new(16);  // the counter does count
  test::set_counting_on_this_thread(false);
  ::operator delete(p);
  EXPECT_GE(test::counted_allocations(), 1u);
}

}  // namespace
}  // namespace cncfnn::hal
