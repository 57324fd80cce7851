#pragma once
// One-slot, lock-free hand-over of the learned model from the real-time
// thread to the service thread (for LCM snapshots and periodic saves). The
// slot is sized at construction; the real-time side copies into it only when
// the service side has released it, so neither ever waits.

#include <atomic>
#include <cstdint>

#include <Eigen/Core>

#include "core/combined_learner.hpp"
#include "core/fnn_feed_controller.hpp"
#include "core/fnn_params.hpp"

namespace cncfnn::daemon {

/// The covariance is filled with RecursiveLeastSquares::copy_covariance into
/// the presized matrix (covariance() would allocate).
struct ModelSnapshot {
  core::FnnParams params;
  core::LearnerState learner;
  Eigen::MatrixXd covariance;
  Eigen::MatrixXd we_initial;   ///< the consequents before any learning, of this model
  std::int64_t t_ns = 0;
  std::uint64_t generation = 0;  ///< which live model: +1 at every tool change that swapped it (model_exchange.hpp)
};

/// Every part of the FNN's live model into `out`, sized like it (so nothing
/// allocates: real-time path).
inline void fill_snapshot(const core::FnnFeedController& fnn, std::int64_t t_ns, std::uint64_t generation,
                          ModelSnapshot& out) noexcept {
  // Every member at once (w23 of FNN5 terms included), so a new parameter
  // cannot be left out of the saved model.
  out.params = fnn.network().params();
  out.learner = fnn.learner().state();
  fnn.learner().rls(0).copy_covariance(out.covariance);  // presized: no allocation
  out.we_initial = fnn.we_initial();
  out.t_ns = t_ns;
  out.generation = generation;
}

class ModelMailbox {
 public:
  /// `shape_like` fixes the sizes (copy-assignment of equal sizes never allocates).
  explicit ModelMailbox(const ModelSnapshot& shape_like) : slot_(shape_like) {}

  /// Real-time side: the slot if it is free (then call publish()), else null.
  [[nodiscard]] ModelSnapshot* try_begin_write() noexcept {
    return state_.load(std::memory_order_acquire) == kEmpty ? &slot_ : nullptr;
  }
  void publish() noexcept { state_.store(kFull, std::memory_order_release); }

  /// Service side: the filled slot or null; call release() when done with it.
  [[nodiscard]] const ModelSnapshot* try_read() const noexcept {
    return state_.load(std::memory_order_acquire) == kFull ? &slot_ : nullptr;
  }
  void release() noexcept { state_.store(kEmpty, std::memory_order_release); }

 private:
  static constexpr int kEmpty = 0;
  static constexpr int kFull = 1;
  ModelSnapshot slot_;
  std::atomic<int> state_{kEmpty};
};

}  // namespace cncfnn::daemon
