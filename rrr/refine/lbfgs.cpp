#include "rrr/refine/lbfgs.h"

#include <algorithm>
#include <cmath>
#include <deque>

namespace rrr {
namespace {

// Minimiser of the cubic through (a, fa, ga) and (b, fb, gb), clamped inside [a, b] with a
// safeguard margin; bisection when the cubic has no real minimiser.
double CubicStep(double a, double fa, double ga, double b, double fb, double gb) {
  const double d1 = ga + gb - 3.0 * (fa - fb) / (a - b);
  const double disc = d1 * d1 - ga * gb;
  const double lo = std::min(a, b), hi = std::max(a, b), margin = 0.1 * (hi - lo);
  if (disc >= 0.0) {
    const double d2 = std::copysign(std::sqrt(disc), b - a);
    const double t = b - (b - a) * (gb + d2 - d1) / (gb - ga + 2.0 * d2);
    if (std::isfinite(t)) return std::clamp(t, lo + margin, hi - margin);
  }
  return 0.5 * (a + b);
}

struct LineSearchPoint {
  double step, f, slope;
};

}  // namespace

LbfgsResult MinimizeLbfgs(const LbfgsObjective& objective, Eigen::VectorXd& x, const LbfgsSettings& s) {
  LbfgsResult result;
  const Eigen::Index n = x.size();
  Eigen::VectorXd g(n), g_new(n), x_new(n);
  double f = objective(x, g);
  ++result.evaluations;
  result.initial_cost = f;
  std::deque<Eigen::VectorXd> s_hist, y_hist;
  std::deque<double> rho_hist;
  result.termination = "max_iterations";
  int stalled = 0;
  if (n == 0) {
    result.final_cost = f;
    result.termination = "gradient_tolerance";
    return result;
  }

  for (int iter = 0; iter < s.max_iterations; ++iter) {
    if (g.lpNorm<Eigen::Infinity>() <= s.gradient_tolerance * std::max(1.0, std::abs(f))) {
      result.termination = "gradient_tolerance";
      break;
    }
    // Two-loop recursion for d = -H g.
    Eigen::VectorXd q = g;
    std::vector<double> alpha(s_hist.size());
    for (int k = static_cast<int>(s_hist.size()) - 1; k >= 0; --k) {
      alpha[k] = rho_hist[k] * s_hist[k].dot(q);
      q -= alpha[k] * y_hist[k];
    }
    double gamma = 1.0;
    if (!s_hist.empty()) gamma = s_hist.back().dot(y_hist.back()) / y_hist.back().squaredNorm();
    Eigen::VectorXd d = gamma * q;
    for (std::size_t k = 0; k < s_hist.size(); ++k) {
      const double beta = rho_hist[k] * y_hist[k].dot(d);
      d += (alpha[k] - beta) * s_hist[k];
    }
    d = -d;
    double slope0 = g.dot(d);
    if (!(slope0 < 0.0)) {  // not a descent direction: restart from steepest descent
      s_hist.clear(), y_hist.clear(), rho_hist.clear();
      d = -g;
      slope0 = g.dot(d);
    }
    double step = s_hist.empty() ? std::min(1.0, 1.0 / g.lpNorm<Eigen::Infinity>()) : 1.0;

    // Strong-Wolfe line search: bracket, then zoom with cubic interpolation.
    auto eval = [&](double a) {
      x_new = x + a * d;
      const double fa = objective(x_new, g_new);
      ++result.evaluations;
      return LineSearchPoint{a, fa, g_new.dot(d)};
    };
    const LineSearchPoint p0{0.0, f, slope0};
    LineSearchPoint prev = p0, found{-1.0, 0.0, 0.0};
    bool ok = false;
    Eigen::VectorXd g_found(n), x_found(n);
    int evals = 0;
    auto accept = [&](const LineSearchPoint& p) {
      found = p;
      g_found = g_new;
      x_found = x_new;
      ok = true;
    };
    // Approximate Wolfe conditions (Hager & Zhang 2005): near the optimum f differences drown in
    // rounding while the slope is still exact, so a point whose slope satisfies the curvature
    // condition and whose cost did not rise beyond rounding is accepted too.
    const double f_noise = 1e-13 * std::max(1e-300, std::abs(f));
    auto approx_wolfe = [&](const LineSearchPoint& p) {
      return p.f <= f + f_noise && std::abs(p.slope) <= -s.wolfe_c2 * slope0;
    };
    auto zoom = [&](LineSearchPoint lo, LineSearchPoint hi) {
      while (evals < s.max_line_search_evaluations) {
        const double a = CubicStep(lo.step, lo.f, lo.slope, hi.step, hi.f, hi.slope);
        const LineSearchPoint p = eval(a);
        ++evals;
        if (approx_wolfe(p)) {
          accept(p);
          return;
        }
        if (p.f > f + s.wolfe_c1 * a * slope0 || p.f >= lo.f) {
          hi = p;
        } else {
          if (std::abs(p.slope) <= -s.wolfe_c2 * slope0) {
            accept(p);
            return;
          }
          if (p.slope * (hi.step - lo.step) >= 0.0) hi = lo;
          lo = p;
        }
        if (std::abs(hi.step - lo.step) <= 1e-16 * std::max(1.0, lo.step)) break;
      }
      // Out of evaluations: take the best point found if it decreased f.
      if (lo.step > 0.0 && lo.f < f) {
        eval(lo.step);
        accept(lo);
      }
    };
    while (evals < s.max_line_search_evaluations) {
      const LineSearchPoint p = eval(step);
      ++evals;
      if (std::isfinite(p.f) && approx_wolfe(p)) {
        accept(p);
        break;
      }
      if (!std::isfinite(p.f) || p.f > f + s.wolfe_c1 * step * slope0 || (evals > 1 && p.f >= prev.f)) {
        if (!std::isfinite(p.f)) {  // shrink until finite
          step *= 0.1;
          continue;
        }
        zoom(prev, p);
        break;
      }
      if (std::abs(p.slope) <= -s.wolfe_c2 * slope0) {
        accept(p);
        break;
      }
      if (p.slope >= 0.0) {
        zoom(p, prev);
        break;
      }
      prev = p;
      step *= 2.0;
    }
    if (!ok) {
      result.termination = "line_search";
      break;
    }
    const Eigen::VectorXd s_k = x_found - x;
    const Eigen::VectorXd y_k = g_found - g;
    const double f_old = f;
    x = x_found;
    g = g_found;
    f = found.f;
    result.iterations = iter + 1;
    const double sy = s_k.dot(y_k);
    if (sy > 1e-300) {
      s_hist.push_back(s_k);
      y_hist.push_back(y_k);
      rho_hist.push_back(1.0 / sy);
      if (static_cast<int>(s_hist.size()) > s.memory) {
        s_hist.pop_front(), y_hist.pop_front(), rho_hist.pop_front();
      }
    }
    // Several stalled iterations in a row (not one: approximate-Wolfe steps may stall f while
    // the gradient still shrinks).
    stalled = f_old - f <= s.function_tolerance * std::abs(f) ? stalled + 1 : 0;
    if (stalled >= 5) {
      result.termination = "function_tolerance";
      break;
    }
  }
  result.final_cost = f;
  result.gradient_max_norm = g.lpNorm<Eigen::Infinity>();
  return result;
}

}  // namespace rrr
