#pragma once
// Robust neuro-fuzzy tracking controller for coupled m-output plants
// y^(r) = f(x) + G(x) u + d (Lin, Tsai and Liu, Fuzzy Sets and Systems 2001).
//
// N Gaussian rules on the state plus a Takagi-Sugeno rule c' = y_d^(r) - alpha^T e
// give f^ = theta^T f_theta and G^_ij = omega_ij^T g_omega; the resolved law
// (eq. 18) is u = G^-1 (-f^ + c' - a_LR f_LR) with the decoupling of eqs.
// (14)-(16) built in. Parameters adapt by the gradient law (eqs. 23-25) or the
// robust law with sigma-modification and a_LR = vartheta tanh(b^T P e f_LR / eps)
// (eqs. 27-31). Sizes are fixed at construction; step() allocates nothing.
// docs/lin-tsai-liu.md lists every formula and every deviation from the paper.

#include <Eigen/Dense>
#include <cstdint>
#include <vector>

namespace cncfnn::core {

/// Which adaptation law updates the parameters.
enum class RobustAdaptationLaw : std::uint8_t {
  kGradient = 0,  ///< eqs. (23)-(25): dead zone, projection, P from the Riccati-like eq.; a_LR = 0
  kRobust = 1,    ///< eqs. (27)-(31): sigma-modification, projection, self-tuned a_LR; P from Lyapunov
};

/// Flags of one step, beyond the shared ControllerFlag bits (feed_controller.hpp)
/// kControllerFlagUpdateRejected, kControllerFlagBadInput and kControllerFlagParamClamped.
enum RobustNfcFlag : std::uint32_t {
  kRobustNfcFlagDeadZone = 1u << 8,         ///< e^T P b b^T P e <= d0^2: no adaptation this step
  kRobustNfcFlagRegularised = 1u << 9,      ///< G^ ill-conditioned: damped least-squares inverse used
  kRobustNfcFlagSaturated = 1u << 10,       ///< an input hit its limit
  kRobustNfcFlagProjectionActive = 1u << 11,  ///< a parameter block is in its boundary layer
};

/// Construction-time description. Units are those of the plant (the robot: rad, s, N m).
struct RobustNfcConfig {
  Eigen::VectorXi relative_degree;       ///< r_i, one per output, each >= 1; n = sum r_i
  Eigen::MatrixXd rule_centres;          ///< N x n: m_k^j of eq. (2)
  Eigen::MatrixXd rule_curvatures;       ///< N x n: a_k^j > 0 of eq. (2), exp(-(x - m)^2 / a)
  std::vector<Eigen::VectorXd> alpha;    ///< per output, length r_i, s^r + alpha_r s^(r-1) + .. Hurwitz
  RobustAdaptationLaw law = RobustAdaptationLaw::kRobust;
  std::vector<Eigen::MatrixXd> q;        ///< per output r_i x r_i, > 0: Q_i of (25) or Q'_i of the Lyapunov eq.
  double rho = 0.01;                     ///< attenuation level of the Riccati-like equation (25), gradient law
  Eigen::VectorXd theta_rate;            ///< m: R^-1 on the theta_i block (the paper's R is block-scalar)
  Eigen::MatrixXd omega_rate;            ///< m x m: R^-1 on the omega_ij block
  Eigen::VectorXd vartheta_rate;         ///< m: 1 / r_vartheta_i (robust law)
  double sigma_theta = 0.002;            ///< sigma_1 (robust law)
  double sigma_vartheta = 0.002;         ///< sigma_2 (robust law)
  double tanh_width = 0.005;             ///< epsilon of a_LR and w' (eq. 31)
  double dead_zone = 0.0;                ///< d0: no adaptation while e^T P b b^T P e <= d0^2
  double theta_max = 1e3;                ///< radius of M_theta (each theta_i block)
  double omega_max = 1e2;                ///< radius of M_omega (each omega_ij block)
  double vartheta_max = 1e2;             ///< bound of M_vartheta
  double boundary_layer = 1.0;           ///< epsilon_theta = epsilon_vartheta: thickness of the projection layer
  double min_rcond = 1e-8;               ///< below this reciprocal condition of G^ the inverse is damped
  Eigen::VectorXd input_limit;           ///< m: |u_i| <= limit (inf allowed)
  /// Eq. (8) read literally: the credit of the always-fired rule N+1 in the
  /// i-th rule base is 1, so omega_ii^(N+1) is held at 1 and not adapted.
  /// false: it is one more adaptive weight (the bias of G^_ii).
  bool fixed_ts_credit = false;
};

/// Adjustable parameters: column i of `weights` is the bold theta_i of the paper,
/// [theta_i (N); omega_i1 (N+1); ...; omega_im (N+1)], with theta_i^j = omega^j c_i^j
/// and the last element of each omega block the weight of the always-fired rule N+1.
struct RobustNfcParameters {
  Eigen::MatrixXd weights;   ///< (N + m (N+1)) x m
  Eigen::VectorXd vartheta;  ///< m: auxiliary parameter of a_LR (robust law)
};

/// What one step did (flags combine ControllerFlag and RobustNfcFlag bits).
struct RobustNfcStepResult {
  std::uint32_t flags = 0;
  double spread_basis_sum = 0.0;  ///< f_LR = sum_j sqrt(A^j (1 - A^j))
};

class RobustNeuroFuzzyController {
 public:
  /// Validates the configuration (throws std::invalid_argument naming the field),
  /// solves P_i (Lyapunov or Riccati; throws std::runtime_error if (25) has no
  /// stabilising solution), allocates every buffer. Parameters start at zero.
  explicit RobustNeuroFuzzyController(RobustNfcConfig config);

  [[nodiscard]] Eigen::Index num_outputs() const noexcept { return m_; }
  [[nodiscard]] Eigen::Index num_states() const noexcept { return n_; }
  [[nodiscard]] Eigen::Index num_rules() const noexcept { return rules_; }
  [[nodiscard]] Eigen::Index num_weights() const noexcept { return weights_; }
  [[nodiscard]] const RobustNfcConfig& config() const noexcept { return config_; }
  /// P_i of the chosen law (r_i x r_i).
  [[nodiscard]] const Eigen::MatrixXd& p_matrix(Eigen::Index i) const { return p_[static_cast<std::size_t>(i)]; }

  /// Sets the parameters and makes them the sigma-modification centres
  /// theta_i0, vartheta_i0 (with fixed_ts_credit, omega_ii^(N+1) is set to 1).
  /// Throws std::invalid_argument on size or NaN.
  void set_parameters(const RobustNfcParameters& parameters);
  [[nodiscard]] const RobustNfcParameters& parameters() const noexcept { return params_; }
  /// Row of omega_ii^(N+1) (the TS rule's weight in G^_ii) in column i of weights.
  [[nodiscard]] Eigen::Index ts_credit_index(Eigen::Index i) const noexcept {
    return rules_ + i * (rules_ + 1) + rules_;
  }

  /// One control period. x: state (n) ordered [y_1, .., y_1^(r_1 - 1), y_2, ..];
  /// reference: per output [y_d, .., y_d^(r_i)] (n + m values); dt_s: time to
  /// the next step (Euler step of the adaptation laws); adapt: false freezes
  /// the parameters. u (m) receives the input. Real-time safe: no allocation,
  /// no throw. Non-finite x, reference or dt: u holds its last good value,
  /// nothing adapts, kControllerFlagBadInput. An update that would produce a
  /// non-finite parameter is rejected (kControllerFlagUpdateRejected).
  RobustNfcStepResult step(const Eigen::Ref<const Eigen::VectorXd>& x,
                           const Eigen::Ref<const Eigen::VectorXd>& reference, double dt_s,
                           bool adapt, Eigen::Ref<Eigen::VectorXd> u) noexcept;

  /// Model estimates at x with the current parameters: f^ (m) and G^ (m x m).
  void estimate_model(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> f_hat,
                      Eigen::Ref<Eigen::MatrixXd> g_hat) noexcept;

  // Values of the last step, for telemetry and tests.
  [[nodiscard]] const Eigen::VectorXd& activations() const noexcept { return activation_; }
  [[nodiscard]] const Eigen::VectorXd& tracking_error() const noexcept { return error_; }
  [[nodiscard]] const Eigen::VectorXd& weighted_error() const noexcept { return s_; }  ///< b_i^T P_i e_i
  [[nodiscard]] const Eigen::VectorXd& spread_difference() const noexcept { return a_lr_; }  ///< a_LRi
  [[nodiscard]] const Eigen::MatrixXd& model_gain() const noexcept { return g_hat_; }  ///< G^
  [[nodiscard]] const Eigen::VectorXd& synthesis() const noexcept { return v_; }  ///< -f^ + c' - a_LR f_LR

 private:
  void compute_activations(const Eigen::Ref<const Eigen::VectorXd>& x) noexcept;
  void compute_model() noexcept;
  std::uint32_t solve_input(Eigen::Ref<Eigen::VectorXd> u) noexcept;
  std::uint32_t adapt(const Eigen::Ref<const Eigen::VectorXd>& u, double dt_s) noexcept;
  std::uint32_t project_block(Eigen::Index i, Eigen::Index offset, Eigen::Index length,
                              double rate, double radius, double dt_s) noexcept;

  RobustNfcConfig config_;
  Eigen::Index m_ = 0;
  Eigen::Index n_ = 0;
  Eigen::Index rules_ = 0;
  Eigen::Index weights_ = 0;
  std::vector<Eigen::MatrixXd> p_;          // P_i
  std::vector<Eigen::Index> state_offset_;  // first state index of output i
  RobustNfcParameters params_;
  RobustNfcParameters centres_;  // theta_i0, vartheta_i0
  // Scratch, sized at construction.
  Eigen::VectorXd activation_;  // A^j, j < N
  Eigen::VectorXd g_basis_;     // g_omega = [A; 1]
  double f_lr_ = 0.0;
  Eigen::VectorXd error_;
  Eigen::VectorXd s_;
  Eigen::VectorXd f_hat_;
  Eigen::MatrixXd g_hat_;
  Eigen::VectorXd v_;
  Eigen::VectorXd a_lr_;
  Eigen::VectorXd last_u_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::MatrixXd gram_;
  Eigen::MatrixXd inverse_;
  Eigen::MatrixXd identity_;
  Eigen::VectorXd rhs_;
  Eigen::VectorXd regressor_;   // w
  Eigen::VectorXd gradient_;
  Eigen::MatrixXd candidate_;
  Eigen::VectorXd candidate_vartheta_;
};

/// Decoupling matrix M^ of eqs. (14)-(15) for a model gain G^ = C^ + D^:
/// u = u0 + M^ u0 with u0 = D^-1 (...) equals G^-1 (...). Computed as
/// -G^-1 C^, equal to the printed -(I + C^-1 D^)^-1 whenever C^ is
/// invertible and defined also when it is not (m = 1, or sparse coupling).
[[nodiscard]] Eigen::MatrixXd decoupling_matrix(const Eigen::MatrixXd& g_hat);

/// Start-up initialisation of the paper's Section 5: per output and element,
/// least squares of f_i(x_k) - theta_i^T f_theta(x_k) and g_ij(x_k) - omega_ij^T
/// g_omega(x_k) over the samples (ridge-regularised, since 32 samples do not
/// determine 81 weights; ridge = 0 gives the minimum-norm solution).
/// vartheta starts at 0. Throws std::invalid_argument on size mismatch.
[[nodiscard]] RobustNfcParameters fit_parameters_least_squares(
    const RobustNeuroFuzzyController& controller, const std::vector<Eigen::VectorXd>& states,
    const std::vector<Eigen::VectorXd>& f_samples, const std::vector<Eigen::MatrixXd>& g_samples,
    double ridge);

/// Rule grid of the paper's robot: every combination of the per-state term
/// centres (terms^n rules, the first state varying slowest), all with the
/// same curvature a (exp(-4 (x - m)^2) is a = 0.25).
void make_grid_rules(const Eigen::VectorXd& term_centres, double curvature, Eigen::Index num_states,
                     Eigen::MatrixXd& centres, Eigen::MatrixXd& curvatures);

}  // namespace cncfnn::core
