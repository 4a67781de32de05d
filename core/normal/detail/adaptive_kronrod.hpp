#pragma once
// Bounded adaptive Gauss-Kronrod quadrature, shared by the bivariate and trivariate normal CDFs.
// Each piece is mapped onto [-1, 1] before Boost's 21-point rule is applied to it, so the error estimate
// max(|K21 - G10|, 2 eps |K21|) refers to the piece itself; the piece with the largest estimate is
// halved until the estimates add up to rel_tol of the total. The number of pieces is bounded, so is the
// work (Boost 1.74's own adaptive routine compares an unscaled estimate with a scaled tolerance and can
// recurse 2^20 times).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <span>

#include <boost/math/quadrature/gauss_kronrod.hpp>

namespace mmrel::detail {

struct KronrodPiece {
  double a = 0.0, b = 0.0, value = 0.0, error = 0.0;
};

template <class F>
KronrodPiece kronrodPiece(const F& f, double a, double b) {
  using Kronrod = boost::math::quadrature::gauss_kronrod<double, 21>;
  const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
  double error = 0.0;
  const double value =
      Kronrod::integrate([&](double t) { return f(mid + half * t); }, -1.0, 1.0, 0, 0.0, &error);
  return {a, b, half * value, half * error};
}

/// Integral of f over [points[0], points.back()], the points ascending (equal neighbours are skipped),
/// with at most MaxPieces pieces (21 MaxPieces evaluations), to rel_tol of the total or abs_tol,
/// whichever is larger (abs_tol ends the work on an integral that is zero).
template <std::size_t MaxPieces, class F>
double adaptiveKronrod(const F& f, std::span<const double> points, double rel_tol, double abs_tol = 0.0) {
  std::array<KronrodPiece, MaxPieces> pieces;
  std::size_t count = 0;
  for (std::size_t i = 1; i < points.size() && count < MaxPieces; ++i) {
    if (points[i] > points[i - 1]) pieces[count++] = kronrodPiece(f, points[i - 1], points[i]);
  }
  while (true) {
    double total = 0.0, error = 0.0;
    std::size_t worst = 0;
    for (std::size_t i = 0; i < count; ++i) {
      total += pieces[i].value;
      error += pieces[i].error;
      if (pieces[i].error > pieces[worst].error) worst = i;
    }
    if (error <= std::max(rel_tol * std::fabs(total), abs_tol) || count == MaxPieces) return total;
    const KronrodPiece split = pieces[worst];
    const double mid = 0.5 * (split.a + split.b);
    if (!(mid > split.a && mid < split.b)) return total;  // the piece is as short as a double allows
    pieces[worst] = kronrodPiece(f, split.a, mid);
    pieces[count++] = kronrodPiece(f, mid, split.b);
  }
}

}  // namespace mmrel::detail
