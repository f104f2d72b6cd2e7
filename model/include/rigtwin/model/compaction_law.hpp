#pragma once
// Densification of a vibrated (tapped) granular bed: fit a compaction law to a per-cycle series
// of packing density rho_n (the bed read once per cycle at the same phase), choose between laws,
// and extrapolate to a later time with an uncertainty that includes the choice of law.
//
// Laws (t > 0 in seconds or in cycles; tau comes back in the same unit):
//  - inverse-logarithmic, Knight, Fandrich, Lau, Jaeger & Nagel, Phys. Rev. E 51, 3957 (1995):
//    rho(t) = rho_f - drho / (1 + B ln(1 + t / tau)),
//    parameters (rho_f, drho, B, tau), B > 0, tau > 0;
//  - stretched exponential (Kohlrausch-Williams-Watts), Philippe & Bideau, Europhys. Lett. 60,
//    677 (2002):  rho(t) = rho_f - (rho_f - rho_0) exp(-(t / tau)^beta),
//    parameters (rho_f, rho_0, tau, beta), tau > 0, beta > 0 (reported range 0 < beta <~ 1.5);
//  - exponential: the stretched exponential with beta = 1 (nested), parameters (rho_f, rho_0, tau).
//
// Fitting is weighted nonlinear least squares, min sum_n w_n (rho_n - rho(t_n))^2, by
// Levenberg-Marquardt (Marquardt's diagonal scaling, Nielsen's damping update) with analytic
// Jacobians. The search runs on (rho_f, drho | rho_0, ln B, ln tau, ln beta) so B, tau and beta
// stay > 0. Starting values come from the data: both laws are linear in their two density
// parameters once (B, tau) or (tau, beta) are fixed, so a grid of tau (log-spaced from t_1 / 10
// to 3 t_N) times a few B or beta values is solved by linear least squares, and LM is run from
// the best few grid points (multi-start); the lowest converged SSR wins.
//
// Covariance of the parameters (natural, not log): C = (J^T W J)^-1 at the optimum, J = d rho /
// d theta, W = diag(w_n); multiplied by s^2 = SSR / (n - p) when sigma is not given or is only
// relative (the scipy curve_fit convention, absolute_sigma).
//
// Information criteria (Burnham & Anderson 2002, "Model Selection and Multimodel Inference",
// Sec. 2.2 for the least-squares form, 2.4 for AICc; BIC after Schwarz, Ann. Stat. 6, 461
// (1978)), Gaussian errors, terms equal for every law on the same data dropped:
//  - sigma estimated from the residuals: AIC = n ln(SSR / n) + 2K with K = p + 1 (sigma^2 is a
//    parameter); sigma given (absolute): AIC = chi^2 + 2K with K = p, chi^2 = SSR;
//  - AICc = AIC + 2K(K + 1) / (n - K - 1);  BIC = AIC - 2K + K ln n.
// A fit therefore needs n >= K + 2 points: n >= p + 2 with absolute sigma, p + 3 without.
#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace rigtwin::model {

enum class CompactionLaw {
  InverseLog,            ///< Knight et al. 1995: (rho_f, drho, B, tau)
  StretchedExponential,  ///< Philippe & Bideau 2002: (rho_f, rho_0, tau, beta)
  Exponential,           ///< beta = 1: (rho_f, rho_0, tau)
};

/// The two laws of the literature; select_compaction_law's default candidates.
inline constexpr std::array<CompactionLaw, 2> kCompactionLaws{CompactionLaw::InverseLog,
                                                              CompactionLaw::StretchedExponential};

/// "inverse_log", "stretched_exponential", "exponential".
[[nodiscard]] std::string_view law_name(CompactionLaw law) noexcept;
/// p: 4, 4, 3.
[[nodiscard]] std::size_t parameter_count(CompactionLaw law) noexcept;
/// In parameter order: {"rho_f", "drho", "B", "tau"}, {"rho_f", "rho_0", "tau", "beta"},
/// {"rho_f", "rho_0", "tau"}.
[[nodiscard]] std::span<const std::string_view> parameter_names(CompactionLaw law) noexcept;

/// rho(t) of the law for parameters theta (natural, in parameter order). Throws InputError
/// ("params") for the wrong count.
[[nodiscard]] double compaction_density(CompactionLaw law, const Eigen::VectorXd& theta, double t_s);
/// d rho(t) / d theta (analytic), same order as theta.
[[nodiscard]] Eigen::VectorXd compaction_gradient(CompactionLaw law, const Eigen::VectorXd& theta,
                                                  double t_s);

struct CompactionSeries {
  std::vector<double> t_s;    ///< t_n > 0, strictly increasing (s, or cycle numbers)
  std::vector<double> rho;    ///< packing density at t_n (solid fraction)
  /// Empty (equal weights, sigma estimated from the residuals), or one standard uncertainty
  /// per point, > 0: weights w_n = 1 / sigma_n^2.
  std::vector<double> sigma;
  /// With sigma given: true, the sigma_n are standard uncertainties (covariance not rescaled);
  /// false, only their ratios count (covariance scaled by s^2, as without sigma).
  bool absolute_sigma = true;
};

struct CompactionFitOptions {
  std::size_t tau_grid = 13;      ///< tau values of the starting grid, log-spaced t_1/10 .. 3 t_N
  std::size_t starts = 3;         ///< best grid points refined by LM (multi-start)
  int max_iterations = 200;       ///< per LM run
};

struct CompactionFit {
  CompactionLaw law = CompactionLaw::InverseLog;
  Eigen::VectorXd params;         ///< theta, natural units, parameter order
  Eigen::MatrixXd covariance;     ///< p x p, see the file comment; NaN when J^T W J is singular
  double ssr = 0.0;               ///< sum w_n r_n^2 (chi^2 with absolute sigma)
  double residual_variance = 0.0; ///< s^2 = ssr / (n - p)
  bool sigma_estimated = true;    ///< covariance scaled by s^2, K = p + 1
  std::size_t n = 0, p = 0, k = 0;  ///< points, law parameters, K of the criteria
  double aic = 0.0, aicc = 0.0, bic = 0.0;
  bool converged = false;
  int iterations = 0;             ///< LM iterations of the winning start
  std::string message;            ///< why not converged / covariance singular; empty when fine

  [[nodiscard]] double density(double t_s) const { return compaction_density(law, params, t_s); }
  /// sqrt of the covariance's diagonal.
  [[nodiscard]] Eigen::VectorXd standard_errors() const;
};

/// Throws rigtwin::InputError naming the field: "t_s[i]" (non-finite, <= 0, not increasing),
/// "rho[i]" (non-finite), "sigma[i]" (non-finite or <= 0), "rho" / "sigma" (size differs from
/// t_s's), "t_s" (fewer than K + 2 points), "options" (tau_grid or starts 0, max_iterations < 1).
/// A fit that can be made but does not converge comes back with converged = false and a message;
/// the usual cause, a series that does not yet bend towards a plateau (rho_f runs off to
/// infinity), is named as such ("asymptote is not identified").
[[nodiscard]] CompactionFit fit_compaction(const CompactionSeries& series, CompactionLaw law,
                                           const CompactionFitOptions& options = {});

/// Model selection by AICc (Burnham & Anderson 2002, Sec. 2.4-2.6; AICc rather than AIC because
/// it is the small-sample form and tends to AIC for large n): Delta_i = AICc_i - min AICc,
/// Akaike weights w_i = exp(-Delta_i / 2) / sum_j exp(-Delta_j / 2) (Sec. 2.9). Laws whose fit
/// did not converge or has a singular covariance get Delta = inf and weight 0 (e.g. the
/// inverse-log on stretched-exponential data, which runs off to B, tau -> inf at fixed B / tau).
struct CompactionSelection {
  std::vector<CompactionFit> fits;  ///< one per candidate, in the order given
  std::vector<double> delta_aicc;
  std::vector<double> weights;      ///< Akaike weights, sum 1 over the usable fits
  std::size_t best = 0;             ///< index of min AICc
};

/// Fits every law (throws as fit_compaction; InputError "laws" for an empty list, and
/// rigtwin::InputError "series" when no candidate's fit is usable).
[[nodiscard]] CompactionSelection select_compaction_law(
    const CompactionSeries& series, std::span<const CompactionLaw> laws = kCompactionLaws,
    const CompactionFitOptions& options = {});

struct CompactionExtrapolation {
  CompactionLaw law = CompactionLaw::InverseLog;
  double t_s = 0.0;
  double rho = 0.0;  ///< rho(T) of the fitted law
  /// Delta method: u^2 = g^T C g, g = d rho(T) / d theta. The standard uncertainty of the fitted
  /// curve at T given that the law is right: no per-point scatter of a future reading, no
  /// doubt about the law.
  double u = 0.0;
};

/// Throws InputError "t_target_s" (non-finite or <= 0).
[[nodiscard]] CompactionExtrapolation extrapolate(const CompactionFit& fit, double t_target_s);

/// The largest extrapolation u a law may have and still enter the model average: half the range a
/// solid fraction can take (0 to ~0.74). A larger u only says the series does not identify the
/// law (predict_compaction).
inline constexpr double cUnidentifiedExtrapolationU = 0.37;

struct CompactionPrediction {
  double t_s = 0.0;
  /// Model average rho_bar = sum_i w_i rho_i over the laws with Akaike weight w_i > 0
  /// (Burnham & Anderson 2002, Sec. 4.2).
  double rho = 0.0;
  /// Unconditional standard uncertainty, Burnham & Anderson 2002 Eq. 4.9:
  ///   u = sum_i w_i sqrt(u_i^2 + (rho_i - rho_bar)^2),
  /// u_i the delta-method u of law i (CompactionExtrapolation::u). It carries each law's
  /// parameter uncertainty and the spread between laws (the doubt about which law holds); it
  /// does not carry the scatter of a single future reading.
  double u = 0.0;
  /// Index of min AICc (as CompactionSelection::best), or of the largest weight when that law's
  /// extrapolation is unidentified.
  std::size_t selected = 0;
  /// The selected law's u combined in quadrature with the largest |rho_i - rho_selected| over
  /// the laws with weight > 0.001: a cruder bound, not used for rho / u.
  double u_selected_with_spread = 0.0;
  std::vector<CompactionExtrapolation> per_law;  ///< in the selection's order
  /// The selection's Akaike weights, those of laws whose extrapolation u is not finite or above
  /// cUnidentifiedExtrapolationU set to 0 and the rest renormalised.
  std::vector<double> weights;
};

/// Throws InputError "t_target_s" (non-finite or <= 0), and InputError "series" when no law's
/// extrapolation to t_target_s is identified (every u above cUnidentifiedExtrapolationU).
[[nodiscard]] CompactionPrediction predict_compaction(const CompactionSelection& selection,
                                                      double t_target_s);

/// Stopping rule on a per-cycle series (equally spaced cycles). The last 2W readings are split
/// into two consecutive windows of W: old (rho_{N-2W} .. rho_{N-W-1}) and new (the last W).
/// With their means m_old, m_new and the cycle-to-cycle scatter s from the mean square
/// successive difference over the 2W readings (von Neumann, Kent, Bellinson & Hart, Ann. Math.
/// Stat. 12, 153 (1941)): s^2 = sum (rho_{i+1} - rho_i)^2 / (2 (2W - 1)), which a slow drift
/// barely inflates (a within-window standard deviation would count the drift as scatter and cap
/// the statistic near sqrt(12)), the statistic is
///   z = |m_new - m_old| / s,
/// the drift of the bed over W cycles in units of one reading's scatter; settled iff
/// z <= tolerance (e.g. 0.2: over the last W cycles the bed moved by less than a fifth of one
/// reading's scatter). Unlike a t-test it does not get stricter with larger W, and under any
/// law here it is eventually met, since the drift per window -> 0. Its noise floor: on a flat
/// series with white scatter m_new - m_old has standard deviation s sqrt(2 / W), so z ~
/// sqrt(2 / W) |N(0, 1)|; choose W >= 8 / tolerance^2 for a settled bed to pass ~95 % of the
/// time (tolerance 0.2: W >= 200). s = 0 only when all 2W readings are equal: then z = 0.
struct CompactionSettled {
  bool settled = false;
  double statistic = 0.0;    ///< z; +inf while fewer than 2W readings
  double mean_change = 0.0;  ///< m_new - m_old
  double scatter = 0.0;      ///< s (from successive differences)
  /// Standard error of the mean change, s sqrt(2 / W), for judging whether it is significant.
  double standard_error = 0.0;
};

/// Throws InputError "window" (< 2), "tolerance" (non-finite or < 0), "rho[i]" (non-finite).
/// Fewer than 2W readings: not settled, statistic +inf (calling early is not an error).
[[nodiscard]] CompactionSettled compaction_settled(std::span<const double> rho, std::size_t window,
                                                   double tolerance);

}  // namespace rigtwin::model
