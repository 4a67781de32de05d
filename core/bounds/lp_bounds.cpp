#include "mmrel/core/bounds/lp_bounds.hpp"

#include <glpk.h>

#include <Eigen/LU>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/bounds/detail/boolean_lp.hpp"

namespace mmrel {

// The rank of (i, j, k) among the triples a < b < c < m in lexicographic order, in O(1): the triples
// with a < i, then those with a = i and b < j, then those with (a, b) = (i, j) and c < k.
std::size_t TripleProbabilities::index(int m, int i, int j, int k) {
  auto choose2 = [](std::size_t n) { return n * (n - 1) / 2; };
  auto choose3 = [](std::size_t n) { return n * (n - 1) * (n - 2) / 6; };
  const auto n = static_cast<std::size_t>(m);
  const auto a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j),
             c = static_cast<std::size_t>(k);
  return choose3(n) - choose3(n - a) + choose2(n - a - 1) - choose2(n - b) + (c - b - 1);
}

namespace {

struct GlpDeleter {
  void operator()(glp_prob* p) const { glp_delete_prob(p); }
};

// The objective at the optimal basis, recomputed to full precision: GLPK's own primal values satisfy
// the equality constraints only to about 1e-11, so the basic variables are solved again from the
// basis equations in long double. Row r reads sum_c a_rc x_c = aux_r; non-basic columns sit at 0 and
// non-basic auxiliaries at their bound; the unknowns are the basic columns and basic auxiliaries.
double basisObjective(glp_prob* lp) {
  const int rows = glp_get_num_rows(lp), cols = glp_get_num_cols(lp);
  using MatrixL = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  using VectorL = Eigen::Matrix<long double, Eigen::Dynamic, 1>;
  MatrixL a = MatrixL::Zero(rows, rows);
  VectorL rhs = VectorL::Zero(rows);
  std::vector<int> basic_cols;
  std::vector<int> ind(static_cast<std::size_t>(rows) + 1);
  std::vector<double> val(static_cast<std::size_t>(rows) + 1);
  int unknown = 0;
  for (int c = 1; c <= cols; ++c) {
    if (glp_get_col_stat(lp, c) != GLP_BS) continue;
    const int len = glp_get_mat_col(lp, c, ind.data(), val.data());
    for (int k = 1; k <= len; ++k)
      a(ind[static_cast<std::size_t>(k)] - 1, unknown) = val[static_cast<std::size_t>(k)];
    basic_cols.push_back(c);
    ++unknown;
  }
  for (int r = 1; r <= rows; ++r) {
    if (glp_get_row_stat(lp, r) == GLP_BS) {
      if (unknown >= rows) return glp_get_obj_val(lp);  // not a proper basis: keep GLPK's value
      a(r - 1, unknown++) = -1.0L;
    } else {
      const int type = glp_get_row_type(lp, r);
      rhs[r - 1] = type == GLP_UP ? glp_get_row_ub(lp, r) : glp_get_row_lb(lp, r);
    }
  }
  if (unknown != rows) return glp_get_obj_val(lp);
  const VectorL x = a.fullPivLu().solve(rhs);
  long double objective = glp_get_obj_coef(lp, 0);
  for (std::size_t k = 0; k < basic_cols.size(); ++k) {
    objective +=
        static_cast<long double>(glp_get_obj_coef(lp, basic_cols[k])) * x[static_cast<Eigen::Index>(k)];
  }
  return static_cast<double>(objective);
}

constexpr int kMinIterationLimit = 20000, kIterationsPerRow = 50;
constexpr int kExactIterationLimit = 100, kMaxExactRows = 150;

// Solves one direction. Variables q_s = p_s / scale for the 2^m - 1 basic events with at least one
// failure (p_0 = 1 - sum is implied); scaling by the largest P_i keeps GLPK's absolute tolerances
// relative to the data. The simplex result is then polished by GLPK's exact (rational) simplex; returns
// whether that confirmed the optimum (always true without exact_polish).
bool solve(glp_prob* lp, int direction, bool exact_polish) {
  glp_set_obj_dir(lp, direction);
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.presolve = GLP_OFF;
  parm.tol_dj = 1e-10;  // below the column-generation pricing tolerance
  // GLPK's primal simplex can stall on these degenerate masters (13 components of probability ~0.85:
  // over 100 s in one warm-started solve). A master of r rows needs a few hundred pivots (at most
  // 600 seen for r = 300); past the limit the solve restarts from scratch, then by the dual simplex.
  parm.it_lim = std::max(kMinIterationLimit, kIterationsPerRow * glp_get_num_rows(lp));
  int status = glp_simplex(lp, &parm);
  if (status != 0 || glp_get_status(lp) != GLP_OPT) {
    parm.presolve = GLP_ON;  // a fresh start if the warm one failed
    status = glp_simplex(lp, &parm);
  }
  if (status == GLP_EITLIM) {
    parm.presolve = GLP_OFF;
    parm.meth = GLP_DUALP;
    glp_adv_basis(lp, 0);
    status = glp_simplex(lp, &parm);
  }
  if (status == GLP_EITLIM) {
    throw LpError("lp bounds: GLPK's simplex made no progress in " + std::to_string(parm.it_lim) +
                  " iterations, from a warm start, a fresh start and by the dual simplex");
  }
  if (status == GLP_ENOPFS || (status == 0 && glp_get_status(lp) == GLP_NOFEAS)) {
    throw InputError("lp bounds: the given probabilities are inconsistent (no joint distribution has them)");
  }
  if (status != 0 || glp_get_status(lp) != GLP_OPT) throw LpError("lp bounds: GLPK did not find an optimum");
  if (!exact_polish) return true;  // a column-generation round: the duals are enough
  if (glp_get_num_rows(lp) > kMaxExactRows) return false;
  glp_smcp exact;
  glp_init_smcp(&exact);
  exact.msg_lev = GLP_MSG_OFF;
  // The rational simplex usually confirms the floating basis without a pivot (the benchmarks' data);
  // on degenerate data (8 components of probability 1/2, rho 0.8) it needs thousands while its
  // rationals grow (minutes), and over 150 rows (lp3 beyond 9 components) a pivot can take seconds.
  // Past either limit the floating-point optimum stands, from a floating re-solve of the basis it left.
  exact.it_lim = kExactIterationLimit;
  const int status_exact = glp_exact(lp, &exact);
  if (status_exact == GLP_EITLIM) {
    solve(lp, direction, /*exact_polish=*/false);
    return false;
  }
  if (status_exact != 0 || glp_get_status(lp) != GLP_OPT) {
    throw LpError("lp bounds: GLPK's exact simplex did not confirm the optimum");
  }
  return true;
}

}  // namespace

namespace {

// Reduced-cost pricing over every basic event: val(s) = sum of the duals of the rows event s enters.
// Built over subsets by removing the lowest bit: val(s) = val(t) + y_i + sum_{j in t} y_ij (+ triples).
void priceAll(int m, const std::vector<double>& y_marginal, const std::vector<double>& y_pair,
              const std::vector<double>* y_triple, double y_total, std::vector<double>& val) {
  const std::uint32_t events = 1u << m;
  val.assign(events, 0.0);
  for (std::uint32_t s = 1; s < events; ++s) {
    const int i = std::countr_zero(s);
    const std::uint32_t t = s & (s - 1);
    double v = val[t] + y_marginal[static_cast<std::size_t>(i)];
    for (std::uint32_t rest = t; rest != 0; rest &= rest - 1) {
      const int j = std::countr_zero(rest);
      v += y_pair[static_cast<std::size_t>(i * m + j)];
      if (y_triple != nullptr) {
        for (std::uint32_t rest2 = rest & (rest - 1); rest2 != 0; rest2 &= rest2 - 1) {
          const int k = std::countr_zero(rest2);
          v += (*y_triple)[TripleProbabilities::index(m, i, j, k)];
        }
      }
    }
    val[s] = v;
  }
  for (std::uint32_t s = 1; s < events; ++s) val[s] += y_total;
}

}  // namespace

namespace {

// Artificial columns make every master problem feasible; a large penalty drives them to 0 when the
// information is consistent.
constexpr double kPenalty = 1e6;
constexpr std::size_t kColumnsPerRound = 64;
constexpr double kFloatingPricingTolerance = 1e-9, kExactPricingTolerance = 1e-12;

// GLPK keeps an environment per thread (glp_init_env on first use) that lives until glp_free_env: a
// research code calling the bounds from short-lived threads would leak one per thread. The first LP
// of a thread registers this, which frees that thread's environment when the thread ends.
struct GlpkThreadEnvironment {
  GlpkThreadEnvironment() = default;
  GlpkThreadEnvironment(const GlpkThreadEnvironment&) = delete;
  GlpkThreadEnvironment& operator=(const GlpkThreadEnvironment&) = delete;
  ~GlpkThreadEnvironment() { glp_free_env(); }
};

glp_prob* createThreadProblem() {
  static thread_local const GlpkThreadEnvironment environment;
  return glp_create_prob();
}

// The LP over the 2^m - 1 basic events with at least one failure, by column generation: the master
// problem holds the columns added so far; the pricing step scans every basic event exactly (no column
// is missed), so the final optimum is the full LP's. Variables q_s = p_s / scale (p_0 = 1 - sum is
// implied).
class LpMaster {
 public:
  LpMaster(const ComponentProbabilities& p, const SystemStructure& structure, bool use_pairs,
           const TripleProbabilities* triples)
      : m_(static_cast<int>(p.pf.size())),
        events_(1u << m_),
        scale_(std::max(p.pf.maxCoeff(), 1e-300)),
        use_pairs_(use_pairs),
        triples_(triples),
        lp_(createThreadProblem()) {
    glp_term_out(GLP_OFF);
    addRows(p);
    const bool fails_when_none_fail = structure.failsWhen(0);
    cost_.assign(events_, 0.0);
    for (std::uint32_t s = 1; s < events_; ++s)
      cost_[s] = (structure.failsWhen(s) ? 1.0 : 0.0) - (fails_when_none_fail ? 1.0 : 0.0);
    glp_set_obj_coef(lp_.get(), 0, fails_when_none_fail ? 1.0 / scale_ : 0.0);
    column_of_.assign(events_, 0);
    for (int r = 1; r <= equality_rows_; ++r) {
      for (double sign : {1.0, -1.0}) {
        const int col = glp_add_cols(lp_.get(), 1);
        glp_set_col_bnds(lp_.get(), col, GLP_LO, 0.0, 0.0);
        int ind[2] = {0, r};
        double val[2] = {0.0, sign};
        glp_set_mat_col(lp_.get(), col, 1, ind, val);
        artificial_.push_back(col);
        event_of_column_.push_back(0);
      }
    }
    y_marginal_.resize(static_cast<std::size_t>(m_));
    y_pair_.resize(static_cast<std::size_t>(m_ * m_));
    y_triple_.resize(triple_row_.size());
  }

  int rows() const { return rows_; }
  /// Whether every optimum so far was confirmed by the rational simplex.
  bool exact() const { return exact_; }
  double scale() const { return scale_; }

  // The optimum of one direction (GLP_MIN or GLP_MAX), times 1 / scale.
  double optimize(int direction) {
    const double sign = direction == GLP_MAX ? 1.0 : -1.0;
    for (int col : artificial_) glp_set_obj_coef(lp_.get(), col, -sign * kPenalty);
    glp_set_obj_dir(lp_.get(), direction);
    drops_left_ = 200;
    addInitialColumns();
    // Floating-point rounds down to GLPK's own optimality tolerance: pricing finer than the simplex
    // would only add columns it will not pivot in.
    for (int round = 0; round < 10000; ++round) {
      solve(lp_.get(), direction, /*exact=*/false);
      priceCandidates(sign, kFloatingPricingTolerance);
      if (candidates_.empty()) break;
      dropUnpromisingColumns(sign);
      for (const auto& c : candidates_) addColumn(c.second);
    }
    // Exact rounds: the rational simplex on the master, then pricing from its duals at a fine
    // tolerance, until no basic event outside the master improves the objective. If the rational
    // simplex does not finish, the rest of the rounds are floating point.
    bool exact = true;
    for (int round = 0; round < 1000; ++round) {
      exact = solve(lp_.get(), direction, exact) && exact;
      exact_ = exact_ && exact;
      priceCandidates(sign, exact ? kExactPricingTolerance : kFloatingPricingTolerance);
      if (candidates_.empty()) break;
      for (const auto& c : candidates_) addColumn(c.second);
    }
    double artificial_mass = 0.0;
    for (int col : artificial_) artificial_mass += glp_get_col_prim(lp_.get(), col);
    // The system's probability at the optimal basis, without the artificial columns' penalty (round-off
    // in the data can leave them at ~1e-18, which the penalty would magnify).
    for (int col : artificial_) glp_set_obj_coef(lp_.get(), col, 0.0);
    const double objective = basisObjective(lp_.get());
    if (artificial_mass > 1e-9) {
      throw InputError(
          "lp bounds: the given probabilities are inconsistent (no joint distribution has them)");
    }
    return objective;
  }

 private:
  int addRow(double value) {
    const int r = glp_add_rows(lp_.get(), 1);
    glp_set_row_bnds(lp_.get(), r, GLP_FX, value / scale_, value / scale_);
    ++rows_;
    return r;
  }

  // Rows: marginals, pairs, triples (optional), and sum_{s != 0} q_s <= 1 / scale (p_0 >= 0).
  void addRows(const ComponentProbabilities& p) {
    marginal_row_.resize(static_cast<std::size_t>(m_));
    for (int i = 0; i < m_; ++i) marginal_row_[static_cast<std::size_t>(i)] = addRow(p.pf[i]);
    pair_row_.assign(static_cast<std::size_t>(m_ * m_), 0);
    for (int i = 0; use_pairs_ && i < m_; ++i) {
      for (int j = i + 1; j < m_; ++j) {
        pair_row_[static_cast<std::size_t>(i * m_ + j)] = pair_row_[static_cast<std::size_t>(j * m_ + i)] =
            addRow(p.pf_pair(i, j));
      }
    }
    if (triples_ != nullptr) {
      std::size_t n = 0;
      for (int i = 0; i < m_; ++i) {
        for (int j = i + 1; j < m_; ++j) {
          for (int k = j + 1; k < m_; ++k) triple_row_.push_back(addRow(triples_->values.at(n++)));
        }
      }
    }
    equality_rows_ = rows_;
    total_row_ = glp_add_rows(lp_.get(), 1);
    glp_set_row_bnds(lp_.get(), total_row_, GLP_UP, 0.0, 1.0 / scale_);
    ++rows_;
  }

  void addColumn(std::uint32_t s) {
    const int col = glp_add_cols(lp_.get(), 1);
    column_of_[s] = col;
    event_of_column_.resize(static_cast<std::size_t>(col) + 1, 0);
    event_of_column_[static_cast<std::size_t>(col)] = s;
    glp_set_col_bnds(lp_.get(), col, GLP_LO, 0.0, 0.0);
    glp_set_obj_coef(lp_.get(), col, cost_[s]);
    index_.resize(1);
    for (std::uint32_t a = s; a != 0; a &= a - 1) {
      const int i = std::countr_zero(a);
      index_.push_back(marginal_row_[static_cast<std::size_t>(i)]);
      for (std::uint32_t b = use_pairs_ ? a & (a - 1) : 0; b != 0; b &= b - 1) {
        const int j = std::countr_zero(b);
        index_.push_back(pair_row_[static_cast<std::size_t>(i * m_ + j)]);
        if (triples_ == nullptr) continue;
        for (std::uint32_t c = b & (b - 1); c != 0; c &= c - 1)
          index_.push_back(triple_row_[TripleProbabilities::index(m_, i, j, std::countr_zero(c))]);
      }
    }
    index_.push_back(total_row_);
    value_.assign(index_.size(), 1.0);
    value_[0] = 0.0;
    glp_set_mat_col(lp_.get(), col, static_cast<int>(index_.size() - 1), index_.data(), value_.data());
  }

  // Initial columns of each direction: every basic event of up to three failures, where the optimal
  // mass mostly sits, and the event that all fail.
  void addInitialColumns() {
    for (std::uint32_t s = 1; s < events_; ++s) {
      if (column_of_[s] == 0 && (std::popcount(s) <= 3 || s == events_ - 1)) addColumn(s);
    }
  }

  // Column management: GLPK's pricing cost grows with the master's width, so once the master holds
  // more than a few bases' worth of columns, the non-basic ones whose reduced cost is clearly
  // unfavourable leave it (exact pricing brings any of them back if they become attractive again).
  // Only in the first rounds, so that a degenerate cycle of dropping and re-adding cannot go on.
  void dropUnpromisingColumns(double sign) {
    const int cols = glp_get_num_cols(lp_.get());
    if (drops_left_ == 0 || cols - static_cast<int>(artificial_.size()) < 4 * rows_) return;
    --drops_left_;
    doomed_.resize(1);
    for (int col = 1; col <= cols; ++col) {
      const std::uint32_t s = event_of_column_[static_cast<std::size_t>(col)];
      if (s == 0 || glp_get_col_stat(lp_.get(), col) == GLP_BS) continue;
      if (sign * (cost_[s] - priced_[s]) < -1e-9) doomed_.push_back(col);
    }
    if (doomed_.size() == 1) return;
    glp_del_cols(lp_.get(), static_cast<int>(doomed_.size() - 1), doomed_.data());
    // GLPK renumbers the remaining columns in their old order.
    std::vector<std::uint32_t> kept(1, 0);
    std::size_t next_doomed = 1;
    for (int col = 1; col <= cols; ++col) {
      const std::uint32_t s = event_of_column_[static_cast<std::size_t>(col)];
      if (next_doomed < doomed_.size() && doomed_[next_doomed] == col) {
        column_of_[s] = 0;
        ++next_doomed;
        continue;
      }
      if (s != 0) column_of_[s] = static_cast<int>(kept.size());
      kept.push_back(s);
    }
    event_of_column_.swap(kept);
  }

  // Reduced cost c_s - y'a_s of every basic event outside the master, from the current duals;
  // improving ones (> threshold after the sign: > 0 when maximizing, < 0 when minimizing), best first.
  void priceCandidates(double sign, double threshold) {
    glp_prob* lp = lp_.get();
    for (int i = 0; i < m_; ++i)
      y_marginal_[static_cast<std::size_t>(i)] =
          glp_get_row_dual(lp, marginal_row_[static_cast<std::size_t>(i)]);
    for (int i = 0; i < m_; ++i) {
      for (int j = 0; j < m_; ++j) {
        const auto k = static_cast<std::size_t>(i * m_ + j);
        y_pair_[k] = i == j || !use_pairs_ ? 0.0 : glp_get_row_dual(lp, pair_row_[k]);
      }
    }
    for (std::size_t t = 0; t < triple_row_.size(); ++t) y_triple_[t] = glp_get_row_dual(lp, triple_row_[t]);
    priceAll(m_, y_marginal_, y_pair_, triples_ != nullptr ? &y_triple_ : nullptr,
             glp_get_row_dual(lp, total_row_), priced_);
    candidates_.clear();
    for (std::uint32_t s = 1; s < events_; ++s) {
      if (column_of_[s] != 0) continue;
      const double reduced = sign * (cost_[s] - priced_[s]);
      if (reduced > threshold) candidates_.emplace_back(reduced, s);
    }
    const std::size_t take = std::min<std::size_t>(candidates_.size(), kColumnsPerRound);
    std::partial_sort(candidates_.begin(), candidates_.begin() + static_cast<std::ptrdiff_t>(take),
                      candidates_.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    candidates_.resize(take);
  }

  const int m_;
  const std::uint32_t events_;
  const double scale_;
  const bool use_pairs_;
  const TripleProbabilities* triples_;
  std::unique_ptr<glp_prob, GlpDeleter> lp_;
  int rows_ = 0, equality_rows_ = 0, total_row_ = 0;
  std::vector<int> marginal_row_, pair_row_, triple_row_;
  std::vector<double> cost_;
  std::vector<int> column_of_;
  std::vector<std::uint32_t> event_of_column_ = std::vector<std::uint32_t>(1, 0);  // 0: artificial
  std::vector<int> artificial_;
  std::vector<int> index_ = std::vector<int>(1, 0);
  std::vector<double> value_;
  std::vector<double> y_marginal_, y_pair_, y_triple_, priced_;
  std::vector<std::pair<double, std::uint32_t>> candidates_;
  int drops_left_ = 200;
  bool exact_ = true;
  std::vector<int> doomed_ = std::vector<int>(1, 0);
};

// The LP with pairs (and triples, if given) by the interior point method over the whole cube
// (boolean_lp.hpp), or nothing where it did not converge in either direction (then the simplex
// decides, and refuses inconsistent data).
struct CertifiedBounds {
  Interval bounds;
  int rows = 0;
};

std::optional<CertifiedBounds> interiorPointBounds(const ComponentProbabilities& p,
                                                   const SystemStructure& structure,
                                                   const TripleProbabilities* triples) {
  const detail::BooleanLp lp = detail::booleanLpOf(p, structure, triples);
  const detail::BooleanLpBound lower = detail::booleanLpBound(lp, /*maximize=*/false);
  const detail::BooleanLpBound upper = detail::booleanLpBound(lp, /*maximize=*/true);
  if (!lower.converged || !upper.converged || !(lower.value <= upper.value)) return std::nullopt;
  return CertifiedBounds{{std::clamp(lower.value, 0.0, 1.0), std::clamp(upper.value, 0.0, 1.0)},
                         static_cast<int>(lp.rows.size())};
}

LpBoundsResult solveLpBounds(const ComponentProbabilities& p, const SystemStructure& structure,
                             bool use_pairs, const TripleProbabilities* triples) {
  p.validate();
  const int m = static_cast<int>(p.pf.size());
  if (m > kMaxLpComponents) {
    throw InputError("lp bounds: 2^m basic events; m = " + std::to_string(m) + " is beyond the limit of " +
                     std::to_string(kMaxLpComponents));
  }
  structure.validate();
  if (structure.components != m) {
    throw InputError("lp bounds: the structure has " + std::to_string(structure.components) +
                     " components, the probabilities " + std::to_string(m));
  }
  LpBoundsResult r;
  r.variables = static_cast<int>(1u << m);
  r.used_triples = triples != nullptr;
  // lp3 beyond the reports' sizes: the simplex's column generation needs tens of thousands of pivots
  // on several hundred dense rows (minutes at m = 16); the interior point method over the whole cube
  // about a hundred factorizations, and its bounds are certified by weak duality.
  if (triples != nullptr && use_pairs && m >= kMinInteriorPointComponents) {
    if (const std::optional<CertifiedBounds> certified = interiorPointBounds(p, structure, triples)) {
      r.bounds = certified->bounds;
      r.constraints = certified->rows;
      r.exact = false;
      r.interior_point = true;
      return r;
    }
  }
  LpMaster master(p, structure, use_pairs, triples);
  r.constraints = master.rows();
  double lower = master.optimize(GLP_MIN) * master.scale();
  double upper = master.optimize(GLP_MAX) * master.scale();
  // min <= max in exact arithmetic; an unconfirmed floating optimum of degenerate data can cross the
  // other by ~1e-8 (found by fuzz_bounds), and then the interval spans both.
  if (lower > upper) std::swap(lower, upper);
  r.bounds = {std::clamp(lower, 0.0, 1.0), std::clamp(upper, 0.0, 1.0)};
  r.exact = master.exact();
  // An unconfirmed floating optimum of degenerate data can lie inside the true one (0.6 % found, 6 of
  // 9 with uneven rho): the interval then reaches out to the interior point method's certified bounds.
  if (!r.exact && use_pairs) {
    if (const std::optional<CertifiedBounds> certified = interiorPointBounds(p, structure, triples)) {
      r.bounds = {std::min(r.bounds.lower, certified->bounds.lower),
                  std::max(r.bounds.upper, certified->bounds.upper)};
      r.interior_point = true;
    }
  }
  return r;
}

}  // namespace

LpBoundsResult lpBounds(const ComponentProbabilities& p, const SystemStructure& structure,
                        const TripleProbabilities* triples) {
  return solveLpBounds(p, structure, /*use_pairs=*/true, triples);
}

LpBoundsResult lpBoundsMarginalsOnly(const ComponentProbabilities& p, const SystemStructure& structure) {
  return solveLpBounds(p, structure, /*use_pairs=*/false, nullptr);
}

}  // namespace mmrel
