#pragma once
#include <array>
#include <span>
#include <type_traits>

namespace cncfnn::core {

/// How Fnn5Membership::normalise() maps the expansion back into [0, 1].
enum class Fnn5Normalisation {
  /// Lee-Teng eq. (22): shift the minimum on the interval to 0 and scale the
  /// maximum to 1, always.
  kMinMax,
  /// Only when the expansion leaves [0, 1] on its interval: map
  /// [min(lo, 0), max(hi, 1)] onto [0, 1]. A term already inside is untouched.
  kContainUnit,
};

/// Where the eq. (22) normalisation lives.
enum class Fnn5Form {
  /// value = zeta + sum_k w23_k g_k(x) (eq. 3). normalise() rescales the
  /// weights and the owner moves the scale into w45 (the paper's wording).
  kExpansion,
  /// value = (e(x) - e(x_lo)) / (e(x_hi) - e(x_lo)), e = sum_k w23_k g_k, with
  /// x_lo, x_hi the arg-min and arg-max of e over the interval found by the
  /// last normalise() (stored relative to centre and sigma). Eq. (22) built
  /// into the term: exactly in [0, 1] after each normalise(), smooth in every
  /// parameter, and learning never fights a later rescaling. zeta is unused.
  kNormalised,
};

/// Result of a normalisation: value_new = (value_old - shift) / scale on the
/// interval. A caller whose output is linear in this term (product t-norm)
/// keeps its output unchanged up to the shift by multiplying the consequent
/// weights of every rule that uses the term by `scale`.
struct Fnn5NormaliseResult {
  double scale = 1.0;
  double shift = 0.0;
  bool applied = false;  ///< false if the term was left as it was
};

/// Gradient of one membership value with respect to the term's own parameters.
struct Fnn5Gradient {
  static constexpr int kMaxComponents = 32;
  double d_centre = 0.0;
  double d_sigma = 0.0;
  double d_zeta = 0.0;
  std::array<double, kMaxComponents> d_weights{};  ///< first component_count() used
};

/// FNN5 membership function (Lee and Teng, eqs. 3 and 22): one linguistic term
/// built as
///   mu(x) = zeta + sum_k w23_k exp(-(x - m_k)^2 / s^2),
///   m_k = centre + sigma (-2 + 4 k / (N - 1)),  s = component_sigma_ratio * sigma,
/// i.e. N small Gaussians spread over the term's interval [centre - 2 sigma,
/// centre + 2 sigma]. Outside that interval the value is clamped to [0, 1]
/// (the paper normalises only on the interval; without the clamp the tails
/// would go to zeta, which can be negative). Inside the interval it is not
/// clamped: normalise() keeps it in [0, 1], and gradients stay smooth.
///
/// Fixed-size storage (at most kMaxComponents), trivially copyable, no
/// allocation anywhere; value/derivative/gradient are noexcept.
class Fnn5Membership {
 public:
  static constexpr int kMaxComponents = Fnn5Gradient::kMaxComponents;
  static constexpr int kDefaultComponents = 9;
  /// Component width relative to the term's sigma; 0.6 is Example 1's
  /// 1.2 / 2 and overlaps neighbouring components (spacing sigma / 2 for N = 9).
  static constexpr double kDefaultComponentSigmaRatio = 0.6;

  /// A term with all weights zero (value 0 inside the interval).
  Fnn5Membership() = default;

  /// A term whose weights are fitted (least squares) to the Gaussian
  /// exp(-(x - centre)^2 / sigma^2) on its interval, zeta = 0, so an FNN5
  /// starts as the plain Gaussian FNN. Throws std::invalid_argument if sigma
  /// <= 0, components not in [2, kMaxComponents], ratio <= 0, or non-finite.
  Fnn5Membership(double centre, double sigma, int components = kDefaultComponents,
                 double component_sigma_ratio = kDefaultComponentSigmaRatio);

  /// A term with explicit weights (e.g. loaded from a model file). Same checks,
  /// plus weights.size() in [2, kMaxComponents] and finite weights and zeta.
  Fnn5Membership(double centre, double sigma, double component_sigma_ratio,
                 std::span<const double> weights, double zeta);

  [[nodiscard]] double value(double x) const noexcept;
  /// d value / d x.
  [[nodiscard]] double derivative(double x) const noexcept;
  /// Gradient of value(x) w.r.t. centre, sigma, zeta and every weight. Zero
  /// where the value is clamped (outside the interval and outside [0, 1]).
  void gradient(double x, Fnn5Gradient& out) const noexcept;

  /// Switch form; kNormalised locates the extrema over the whole interval.
  void set_form(Fnn5Form form) noexcept;
  [[nodiscard]] Fnn5Form form() const noexcept { return form_; }

  /// The unclamped expansion zeta + sum_k w23_k g_k(x).
  [[nodiscard]] double raw(double x) const noexcept;

  /// Minimum and maximum of raw() over the interval, found on a dense grid and
  /// refined by safeguarded Newton steps on d raw / dx.
  struct Extrema {
    double min_value;
    double min_x;
    double max_value;
    double max_x;
  };
  [[nodiscard]] Extrema extrema() const noexcept { return extrema(lower(), upper()); }
  /// The same over [from, to] (clipped to the interval; whole interval if empty).
  [[nodiscard]] Extrema extrema(double from, double to) const noexcept;

  /// Renormalise into [0, 1] on the interval (eq. 22). kExpansion: rescales
  /// the weights and zeta (applied = true) unless the range is below 1e-12.
  /// kNormalised: re-locates x_lo and x_hi; the owner has nothing to move
  /// (applied = false).
  Fnn5NormaliseResult normalise(Fnn5Normalisation mode) noexcept {
    return normalise(mode, lower(), upper());
  }
  /// The same, with the extrema taken over [from, to] clipped to the interval:
  /// a network normalises over the part of the interval its input can reach.
  Fnn5NormaliseResult normalise(Fnn5Normalisation mode, double from, double to) noexcept;

  /// kNormalised: the arg-min x_lo and arg-max x_hi that normalise() located,
  /// as (x - centre) / sigma, so they move with the term. A saved model keeps
  /// them (FnnParams::fnn5_anchor): a reloaded term is the running one exactly.
  [[nodiscard]] double anchor_lo() const noexcept { return t_lo_; }
  [[nodiscard]] double anchor_hi() const noexcept { return t_hi_; }
  /// Sets x_lo, x_hi without searching (any finite values; the value formula
  /// stays defined: 0 when e(x_hi) <= e(x_lo)).
  void set_anchors(double lo, double hi) noexcept {
    t_lo_ = lo;
    t_hi_ = hi;
  }

  [[nodiscard]] double centre() const noexcept { return centre_; }
  [[nodiscard]] double sigma() const noexcept { return sigma_; }
  [[nodiscard]] double zeta() const noexcept { return zeta_; }
  [[nodiscard]] double component_sigma_ratio() const noexcept { return ratio_; }
  [[nodiscard]] int component_count() const noexcept { return count_; }
  [[nodiscard]] double lower() const noexcept { return centre_ - 2.0 * sigma_; }
  [[nodiscard]] double upper() const noexcept { return centre_ + 2.0 * sigma_; }
  [[nodiscard]] double component_centre(int k) const noexcept;
  [[nodiscard]] double component_sigma() const noexcept { return ratio_ * sigma_; }
  [[nodiscard]] std::span<const double> weights() const noexcept {
    return {weights_.data(), static_cast<std::size_t>(count_)};
  }
  /// Mutable weights for a learning step; the caller keeps them finite.
  [[nodiscard]] std::span<double> weights() noexcept {
    return {weights_.data(), static_cast<std::size_t>(count_)};
  }
  void set_zeta(double zeta) noexcept { zeta_ = zeta; }
  /// Moves the whole term; sigma must stay > 0 (clamped to 1e-9 otherwise).
  void set_centre(double centre) noexcept { centre_ = centre; }
  void set_sigma(double sigma) noexcept { sigma_ = sigma > 1e-9 ? sigma : 1e-9; }

 private:
  [[nodiscard]] bool clamped(double x, double value) const noexcept;
  [[nodiscard]] double unclamped_value(double x) const noexcept;
  void locate_extrema(double from, double to) noexcept;
  [[nodiscard]] double raw_derivative(double x) const noexcept;
  [[nodiscard]] double raw_second_derivative(double x) const noexcept;
  void raw_and_derivative(double x, double& value, double& slope) const noexcept;
  void derivatives(double x, double& first, double& second) const noexcept;

  double centre_ = 0.0;
  double sigma_ = 1.0;
  double ratio_ = kDefaultComponentSigmaRatio;
  double zeta_ = 0.0;
  int count_ = kDefaultComponents;
  Fnn5Form form_ = Fnn5Form::kExpansion;
  double t_lo_ = -2.0;  // arg-min / arg-max of the expansion, in (x - centre) / sigma
  double t_hi_ = 0.0;
  std::array<double, kMaxComponents> weights_{};
};

static_assert(std::is_trivially_copyable_v<Fnn5Membership>);

}  // namespace cncfnn::core
