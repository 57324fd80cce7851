#pragma once
#include <Eigen/Core>
#include <span>
#include <vector>

#include "core/fnn5_membership.hpp"

namespace cncfnn::core {

/// Shape of the terms of one input of a LeeTengNetwork.
enum class LeeTengTermKind {
  kGaussian,  ///< exp(-(x - m)^2 / sigma^2), eq. (1)
  kFnn5,      ///< Fnn5Membership, eqs. (3) and (22)
};

/// One input: `terms` terms with centres evenly spaced over [lower, upper].
struct LeeTengInputSpec {
  double lower = -1.0;
  double upper = 1.0;
  int terms = 3;
  LeeTengTermKind kind = LeeTengTermKind::kGaussian;
};

struct LeeTengOptions {
  /// Term sigma = sigma_per_spacing * (distance between neighbouring centres).
  double sigma_per_spacing = 1.0;
  int fnn5_components = Fnn5Membership::kDefaultComponents;
  double fnn5_component_sigma_ratio = Fnn5Membership::kDefaultComponentSigmaRatio;
  Fnn5Normalisation normalisation = Fnn5Normalisation::kMinMax;
  /// kNormalised (default): eq. (22) inside each term; kExpansion: the
  /// paper's eq. (3) terms with the scale moved into w45 on normalisation.
  Fnn5Form fnn5_form = Fnn5Form::kNormalised;
};

/// Learning rates per parameter group (the paper's eta_w23 and eta_w45, plus
/// the centre and sigma of Gaussian terms as in the FNN of its refs. [1, 2]).
/// A rate of 0 freezes its group.
struct LeeTengRates {
  double w45 = 0.1;
  double w23 = 0.1;
  double zeta = 0.0;
  double centre = 0.0;
  double sigma = 0.0;
};

enum class LeeTengRateRule {
  /// Use the rates as given while sum_g eta_g |dy/dtheta_g|^2 < kTheorem1Limit;
  /// a step that would break Theorem 1 is scaled to the optimum (sum = 1).
  kGivenWithinTheorem1,
  /// Always the optimal rate eta* of Section 3: the rates are scaled so that
  /// sum_g eta_g |dy/dtheta_g|^2 = relaxation (the paper's eta* is 1).
  kOptimal,
};

struct LeeTengTraining {
  LeeTengRates rates;
  LeeTengRateRule rule = LeeTengRateRule::kGivenWithinTheorem1;
  double relaxation = 1.0;  ///< target of the sum for kOptimal, in (0, 2)
  /// Cap on the factor applied to the rates: eta* = 1 / sum grows without
  /// bound where the gradient vanishes (normalised-LMS steps |e| / |grad|).
  double max_rate_scale = 10.0;
  /// Renormalise FNN5 terms (eq. 22) after each epoch of train_epoch().
  bool normalise_each_epoch = true;
};

/// What one learning step did.
struct LeeTengStep {
  double output = 0.0;           ///< y before the step
  double error = 0.0;            ///< r - y before the step
  double convergence_sum = 0.0;  ///< sum_g eta_g |dy/dtheta_g|^2 with the rates used
  double rate_scale = 1.0;       ///< factor applied to the configured rates
};

/// The product t-norm fuzzy neural network of Lee and Teng, eq. (1) with
/// Gaussian terms and eq. (3)/(22) with FNN5 terms (selectable per input):
///   y(x) = sum_j w45_j prod_i mu_{i, t_i(j)}(x_i),
/// one rule per combination of terms (a full grid), no normalisation by the
/// sum of firing strengths (as in the paper). Back-propagation eqs. (8)-(11),
/// Theorem 1 checked on every update.
///
/// Sizes are fixed at construction; evaluate(), gradient() and train_step()
/// allocate nothing. Not thread-safe (scratch buffers are members).
class LeeTengNetwork {
 public:
  static constexpr double kTheorem1Limit = 2.0;
  static constexpr int kMaxInputs = 8;

  /// Throws std::invalid_argument naming the input for an empty input list,
  /// terms < 2, lower >= upper, non-finite bounds, or bad FNN5 options.
  LeeTengNetwork(std::span<const LeeTengInputSpec> inputs, const LeeTengOptions& options);

  [[nodiscard]] int input_count() const noexcept { return static_cast<int>(inputs_.size()); }
  [[nodiscard]] int rule_count() const noexcept { return rule_count_; }
  [[nodiscard]] int parameter_count() const noexcept { return parameter_count_; }

  /// y(x); x.size() must equal input_count().
  [[nodiscard]] double evaluate(std::span<const double> x) const noexcept;

  /// y(x) and dy/dtheta in the flat parameter order of parameters().
  double gradient(std::span<const double> x, std::span<double> dy_dtheta) const noexcept;

  /// Flat parameter vector: w45 of every rule, then per term either
  /// (centre, sigma) for a Gaussian term or (w23_0 .. w23_{N-1}, zeta) for FNN5.
  void parameters(std::span<double> out) const noexcept;
  void set_parameters(std::span<const double> in) noexcept;

  /// One back-propagation step towards target (eqs. 10, 11).
  LeeTengStep train_step(std::span<const double> x, double target,
                         const LeeTengTraining& training) noexcept;

  /// One epoch over the rows of `inputs` (samples x input_count()), in order,
  /// then (if configured) renormalisation. Returns the largest convergence
  /// sum seen. Throws std::invalid_argument on mismatched sizes.
  double train_epoch(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& targets,
                     const LeeTengTraining& training);

  /// Renormalise every FNN5 term into [0, 1] on its interval (eq. 22) and move
  /// the scale into the consequent weights w45 of the rules using it.
  void normalise_memberships() noexcept;

  [[nodiscard]] double mse(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& targets) const;

  /// Membership value of term `term` of input `input` at x (for plots).
  [[nodiscard]] double membership(int input, int term, double x) const noexcept;
  [[nodiscard]] const Fnn5Membership* fnn5_term(int input, int term) const noexcept;

 private:
  struct Term {
    LeeTengTermKind kind = LeeTengTermKind::kGaussian;
    double centre = 0.0;
    double sigma = 1.0;
    Fnn5Membership fnn5;
  };
  [[nodiscard]] int term_index(int input, int term) const noexcept {
    return term_offset_[static_cast<std::size_t>(input)] + term;
  }
  [[nodiscard]] double term_value(const Term& term, double x) const noexcept;
  void forward(std::span<const double> x) const noexcept;

  std::vector<LeeTengInputSpec> inputs_;
  Fnn5Normalisation normalisation_;
  std::vector<int> term_offset_;
  std::vector<Term> terms_;
  std::vector<int> term_input_;    // input of each term
  std::vector<int> rule_terms_;    // rule_count_ x input_count(), global term index
  std::vector<double> w45_;
  int rule_count_ = 0;
  int parameter_count_ = 0;
  std::vector<int> term_param_offset_;  // first flat index of each term's parameters

  // Scratch (sized at construction).
  mutable std::vector<double> mu_;          // per term
  mutable std::vector<double> o4_;          // per rule
  mutable std::vector<double> d_y_d_mu_;    // per term
  mutable std::vector<double> grad_;        // per parameter
  mutable std::vector<double> theta_;       // per parameter
  std::vector<int> param_group_;            // per parameter: index into a rate array
};

}  // namespace cncfnn::core
