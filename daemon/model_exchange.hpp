#pragma once
// The tool change's model hand-over (daemon/tool_models.hpp), service thread
// -> real-time thread -> service thread, lock-free and without waiting:
//   1. service: try_begin_offer() gives the slot when idle; it fills it with
//      the next tool's model and calls offer();
//   2. real time, at a cycle boundary: try_take() claims the offer, copies
//      the live model into outgoing(), makes the offered one live, taken();
//   3. service: sees kTaken, saves outgoing() (the old tool's model) to the
//      old tool's file, release().
// Both slots are sized at construction, so the copies never allocate. At
// most one change is in flight: the service side waits for release before
// offering the next.

#include <atomic>

#include "daemon/model_mailbox.hpp"

namespace cncfnn::daemon {

class ModelExchange {
 public:
  enum State : int {
    kIdle = 0,
    kOffered = 1,   ///< the service side's model waits in the slot
    kSwapping = 2,  ///< the real-time side is copying
    kTaken = 3,     ///< the offered model is live; outgoing() holds the one before
    kRefused = 4,   ///< it did not fit the live controller: nothing changed
  };

  /// `shape_like` fixes the sizes of both slots.
  explicit ModelExchange(const ModelSnapshot& shape_like) : incoming_(shape_like), outgoing_(shape_like) {}

  // Service side.
  [[nodiscard]] ModelSnapshot* try_begin_offer() noexcept {
    return state_.load(std::memory_order_acquire) == kIdle ? &incoming_ : nullptr;
  }
  void offer() noexcept { state_.store(kOffered, std::memory_order_release); }
  /// An offer the loop has not claimed yet goes back (the loop has stopped, or
  /// a newer tool came first); false when the loop already has it.
  bool try_withdraw() noexcept {
    int expected = kOffered;
    return state_.compare_exchange_strong(expected, kIdle, std::memory_order_acq_rel);
  }
  [[nodiscard]] State state() const noexcept { return static_cast<State>(state_.load(std::memory_order_acquire)); }
  /// Valid in kTaken.
  [[nodiscard]] const ModelSnapshot& outgoing() const noexcept { return outgoing_; }
  void release() noexcept { state_.store(kIdle, std::memory_order_release); }

  // Real-time side.
  /// The offered model if there is one (then fill outgoing_slot() and call taken()).
  [[nodiscard]] const ModelSnapshot* try_take() noexcept {
    int expected = kOffered;
    return state_.compare_exchange_strong(expected, kSwapping, std::memory_order_acq_rel) ? &incoming_ : nullptr;
  }
  [[nodiscard]] ModelSnapshot& outgoing_slot() noexcept { return outgoing_; }
  void taken(bool adopted) noexcept { state_.store(adopted ? kTaken : kRefused, std::memory_order_release); }

 private:
  ModelSnapshot incoming_;
  ModelSnapshot outgoing_;
  std::atomic<int> state_{kIdle};
};

}  // namespace cncfnn::daemon
