#include "sine_problem.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "rigtwin/model/error.hpp"

namespace rigtwin::daq::detail {

namespace {
constexpr const char* kWhere = "sine fit";

double median_in_place(std::vector<double>& v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}
}  // namespace

SineProblem::SineProblem(std::span<const double> t_s, std::span<const double> y,
                         std::size_t min_samples) {
  if (t_s.size() != y.size()) {
    throw InputError(kWhere, "time and value arrays differ in length (" + std::to_string(t_s.size()) +
                                 " vs " + std::to_string(y.size()) + ")");
  }
  mT.reserve(t_s.size());
  mY.reserve(t_s.size());
  double sum = 0.0;
  for (std::size_t i = 0; i < t_s.size(); ++i) {
    if (!std::isfinite(t_s[i]) || !std::isfinite(y[i])) continue;
    if (!mT.empty() && !(t_s[i] > mT.back())) {
      throw InputError(kWhere, "time stamps must increase; t[" + std::to_string(i) + "] = " +
                                   std::to_string(t_s[i]) + " s after " + std::to_string(mT.back()) + " s");
    }
    mT.push_back(t_s[i]);
    mY.push_back(y[i]);
    sum += y[i];
  }
  mMissing = t_s.size() - mT.size();
  if (mT.size() < min_samples) {
    throw InputError(kWhere, "need at least " + std::to_string(min_samples) +
                                 " finite samples, got " + std::to_string(mT.size()));
  }
  mMean = sum / static_cast<double>(mY.size());
  for (double& v : mY) v -= mMean;
  mCentre_s = 0.5 * (mT.front() + mT.back());
  mSpan_s = mT.back() - mT.front();
  mTau.resize(mT.size());
  for (std::size_t i = 0; i < mT.size(); ++i) mTau[i] = mT[i] - mCentre_s;
  // Uniform to 1e-10 of the interval (tick-based logs are, up to rounding): the basis may then
  // be built by rotation. Gaps (skipped NaN) break uniformity and use the direct path.
  const double dt = mSpan_s / static_cast<double>(mT.size() - 1);
  bool uniform = dt > 0.0;
  for (std::size_t i = 1; uniform && i < mT.size(); ++i) {
    uniform = std::abs((mT[i] - mT[i - 1]) - dt) <= 1e-10 * dt;
  }
  mUniformDt_s = uniform ? dt : 0.0;
  mUse.assign(mT.size(), 1);
  mUsed = mT.size();
  mSin.resize(mT.size());
  mCos.resize(mT.size());
}

double SineProblem::used_span_s() const {
  std::size_t first = 0, last = mUse.size();
  while (first < mUse.size() && !mUse[first]) ++first;
  while (last > first && !mUse[last - 1]) --last;
  return last > first ? mT[last - 1] - mT[first] : 0.0;
}

void SineProblem::ensure_basis(double omega) {
  if (omega == mBasisOmega) return;
  const std::size_t n = mTau.size();
  if (mUniformDt_s > 0.0) {
    // Uniform time stamps: rotate by omega dt between exact anchors every 64 samples (the
    // rounding drift over 64 rotations is ~1e-14, far below any noise), ~10x cheaper than
    // sin and cos per sample. This dominates the fit's cost on long records.
    const double cr = std::cos(omega * mUniformDt_s), sr = std::sin(omega * mUniformDt_s);
    for (std::size_t i = 0; i < n; ++i) {
      if (i % 64 == 0) {
        const double x = omega * mTau[i];
        mSin[i] = std::sin(x);
        mCos[i] = std::cos(x);
      } else {
        mSin[i] = mSin[i - 1] * cr + mCos[i - 1] * sr;
        mCos[i] = mCos[i - 1] * cr - mSin[i - 1] * sr;
      }
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      const double x = omega * mTau[i];
      mSin[i] = std::sin(x);
      mCos[i] = std::cos(x);
    }
  }
  mBasisOmega = omega;
}

LinearSolution SineProblem::solve_linear(double omega) {
  ensure_basis(omega);
  double sss = 0, ssc = 0, ss = 0, scc = 0, sc = 0, n = 0, sys = 0, syc = 0, sy = 0;
  for (std::size_t i = 0; i < mTau.size(); ++i) {
    if (!mUse[i]) continue;
    const double s = mSin[i], c = mCos[i], v = mY[i];
    sss += s * s;
    ssc += s * c;
    ss += s;
    scc += c * c;
    sc += c;
    n += 1.0;
    sys += v * s;
    syc += v * c;
    sy += v;
  }
  Eigen::Matrix3d m;
  m << sss, ssc, ss, ssc, scc, sc, ss, sc, n;
  const Eigen::Vector3d rhs(sys, syc, sy);
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(m);
  LinearSolution out;
  // omega -> 0 makes cos collinear with the constant: no sine is resolvable there.
  if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-13)) return out;
  const Eigen::Vector3d x = ldlt.solve(rhs);
  double ssr = 0.0;
  for (std::size_t i = 0; i < mTau.size(); ++i) {
    if (!mUse[i]) continue;
    const double r = mY[i] - (x[0] * mSin[i] + x[1] * mCos[i] + x[2]);
    ssr += r * r;
  }
  out.a = x[0];
  out.b = x[1];
  out.c = x[2] + mMean;
  out.ssr = ssr;
  return out;
}

namespace {
struct Normal4 {
  Eigen::Matrix4d jtj = Eigen::Matrix4d::Zero();
  Eigen::Vector4d jtr = Eigen::Vector4d::Zero();
};
}  // namespace

double SineProblem::gauss_newton_delta(double omega, const LinearSolution& lin) {
  ensure_basis(omega);
  // Accumulate the upper triangle by hand: Eigen's rank updates per sample would be slower.
  double m[4][4] = {};
  double v[4] = {};
  const double c0 = lin.c - mMean;
  for (std::size_t i = 0; i < mTau.size(); ++i) {
    if (!mUse[i]) continue;
    const double s = mSin[i], c = mCos[i];
    const double j[4] = {s, c, 1.0, mTau[i] * (lin.a * c - lin.b * s)};
    const double r = mY[i] - (lin.a * s + lin.b * c + c0);
    for (int p = 0; p < 4; ++p) {
      v[p] += j[p] * r;
      for (int q = p; q < 4; ++q) m[p][q] += j[p] * j[q];
    }
  }
  Eigen::Matrix4d jtj;
  Eigen::Vector4d jtr;
  for (int p = 0; p < 4; ++p) {
    jtr[p] = v[p];
    for (int q = p; q < 4; ++q) jtj(p, q) = jtj(q, p) = m[p][q];
  }
  const Eigen::LDLT<Eigen::Matrix4d> ldlt(jtj);
  if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-15)) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return ldlt.solve(jtr)[3];
}

Eigen::Matrix4d SineProblem::covariance4(double omega, const LinearSolution& lin) {
  ensure_basis(omega);
  Eigen::Matrix4d jtj = Eigen::Matrix4d::Zero();
  for (std::size_t i = 0; i < mTau.size(); ++i) {
    if (!mUse[i]) continue;
    const double s = mSin[i], c = mCos[i];
    const Eigen::Vector4d j(s, c, 1.0, mTau[i] * (lin.a * c - lin.b * s));
    jtj.selfadjointView<Eigen::Upper>().rankUpdate(j);
  }
  jtj = jtj.selfadjointView<Eigen::Upper>();
  const double dof = static_cast<double>(mUsed) - 4.0;
  return (lin.ssr / dof) * jtj.inverse();
}

Eigen::Matrix3d SineProblem::covariance3(double omega, const LinearSolution& lin) {
  ensure_basis(omega);
  Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < mTau.size(); ++i) {
    if (!mUse[i]) continue;
    const Eigen::Vector3d j(mSin[i], mCos[i], 1.0);
    jtj.selfadjointView<Eigen::Upper>().rankUpdate(j);
  }
  jtj = jtj.selfadjointView<Eigen::Upper>();
  const double dof = static_cast<double>(mUsed) - 3.0;
  return (lin.ssr / dof) * jtj.inverse();
}

bool SineProblem::reject_outliers(double omega, const LinearSolution& lin, double k_sigma) {
  ensure_basis(omega);
  const double c0 = lin.c - mMean;
  std::vector<double> r(mTau.size());
  for (std::size_t i = 0; i < mTau.size(); ++i) {
    r[i] = mY[i] - (lin.a * mSin[i] + lin.b * mCos[i] + c0);
  }
  std::vector<double> dev(r.size());
  std::transform(r.begin(), r.end(), dev.begin(), [](double x) { return std::abs(x); });
  // The fitted offset makes the residual median ~0, so |r| is the deviation from it.
  const double mad = median_in_place(dev);
  // Floor: on noise-free data the residuals are rounding noise and nothing is an outlier.
  const double scale = std::hypot(lin.a, lin.b) + std::abs(lin.c);
  const double sigma = std::max(1.4826 * mad, 1e-12 * scale);
  const double limit = k_sigma * sigma;
  std::size_t kept = 0;
  for (double x : r) kept += std::abs(x) <= limit ? 1 : 0;
  if (kept < 8) return false;
  bool changed = false;
  for (std::size_t i = 0; i < r.size(); ++i) {
    const unsigned char use = std::abs(r[i]) <= limit ? 1 : 0;
    changed = changed || use != mUse[i];
    mUse[i] = use;
  }
  mUsed = kept;
  return changed;
}

}  // namespace rigtwin::daq::detail
