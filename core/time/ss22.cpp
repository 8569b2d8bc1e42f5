// SS22: one factorization per dt, one back-substitution per step.
#include "core/time/ss22.h"

#include "core/error.h"

#include <Eigen/OrderingMethods>

#include <algorithm>
#include <cstring>

namespace iw {
namespace {

// Two doubles as one SSE2 register on x86-64 (a GNU vector; plain scalar pairs elsewhere).
// Without FMA contraction (ISO mode, -ffp-contract=off) each lane rounds as scalar code would.
typedef double V2 __attribute__((vector_size(16)));
inline V2 load2(const double* p) {
  V2 r;
  std::memcpy(&r, p, sizeof r);
  return r;
}
inline void store2(double* p, V2 x) { std::memcpy(p, &x, sizeof x); }
inline V2 splat(double x) { return V2{x, x}; }

// A square matrix of 2 x 2 blocks stored by block row: block b of row I is column index[b],
// its values value[4b..4b+3] = (a00, a01, a10, a11) (row by row).
struct BlockRows {
  std::vector<int> start, index;
  std::vector<double> value;
};

struct Entry {
  int row, col, sub;   // block row, block column, position in the block (0-3)
  double value;
};

// Sorts (block row, block column) entries and sums them into 2 x 2 blocks (missing entries 0).
void compress(std::vector<Entry>& entries, int n_blocks, std::vector<int>& start,
              std::vector<int>& index, std::vector<double>& value) {
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return a.row != b.row ? a.row < b.row : a.col < b.col;
  });
  start.assign(static_cast<std::size_t>(n_blocks) + 1, 0);
  index.clear();
  value.clear();
  for (std::size_t e = 0; e < entries.size(); ++e) {
    const Entry& x = entries[e];
    if (e == 0 || x.row != entries[e - 1].row || x.col != entries[e - 1].col) {
      index.push_back(x.col);
      value.insert(value.end(), 4, 0.0);
      ++start[static_cast<std::size_t>(x.row) + 1];
    }
    value[value.size() - 4 + static_cast<std::size_t>(x.sub)] += x.value;
  }
  for (int i = 0; i < n_blocks; ++i) start[i + 1] += start[i];
}

// A as 2 x 2 block rows; pos = position of each free DOF in the padded, block-permuted vector.
BlockRows block_rows(const Eigen::SparseMatrix<double>& a, const std::vector<int>& pos,
                     int n_blocks) {
  std::vector<Entry> entries;
  entries.reserve(static_cast<std::size_t>(a.nonZeros()));
  for (int j = 0; j < a.outerSize(); ++j)
    for (Eigen::SparseMatrix<double>::InnerIterator it(a, j); it; ++it) {
      const int pi = pos[static_cast<std::size_t>(it.row())], pj = pos[static_cast<std::size_t>(j)];
      entries.push_back({pi / 2, pj / 2, 2 * (pi % 2) + pj % 2, it.value()});
    }
  BlockRows out;
  compress(entries, n_blocks, out.start, out.index, out.value);
  return out;
}

// Block row i of A times x: (a_r0 . x_J, a_r1 . x_J) summed lane by lane in two
// accumulators over the row's blocks, then across the lanes.
inline V2 row_product(const BlockRows& a, int i, const double* x) {
  V2 r0 = splat(0.0), r1 = splat(0.0);
  for (int b = a.start[i]; b < a.start[i + 1]; ++b) {
    const V2 xj = load2(x + 2 * a.index[b]);
    r0 += load2(&a.value[4 * b]) * xj;
    r1 += load2(&a.value[4 * b + 2]) * xj;
  }
  return V2{r0[0] + r0[1], r1[0] + r1[1]};
}

}  // namespace

// The blocked path's data: DOFs in pairs (2 nb padded unknowns, a pair's inert partner when a
// DOF is alone: S = 1 there, zero coupling, so it stays 0), pairs in minimum-degree order, and
// S = L D L' with L unit block lower (identity 2 x 2 diagonal blocks) and D block diagonal.
struct Ss22::Blocked {
  int n = 0, nb = 0;
  std::vector<int> pos;     // free DOF -> padded position
  std::vector<int> dof;     // padded position -> free DOF, -1 for an inert slot
  std::vector<int> inert;   // padded positions without a DOF
  BlockRows k, c;
  bool damped = false;
  // L below its diagonal blocks twice: by block row (`rows`, (l00, l01, l10, l11), ascending
  // columns) for the forward solve, and by block column (`cols`: block j's "row" list holds
  // the block rows below it in descending order, values (l00, l10, l01, l11)) for the backward
  // one. d_inv: D^-1 per block as (a, b, b, c).
  BlockRows rows, cols;
  std::vector<double> d_inv;
  mutable Eigen::VectorXd w, vel, y;   // padded: u + theta1 dt v, v, the right-hand side

  // The forward sweep L z = y, row by row, in place; with `w` (and `vel`, damped), y_j first
  // loses the block row j of K w (and C vel): the right-hand side is built as the sweep goes,
  // and those independent products fill the wait on the sweep's previous rows.
  void forward(double* y, const double* w, const double* vel) const {
    for (int j = 0; j < nb; ++j) {
      V2 yj = load2(y + 2 * j);
      if (w) {
        yj -= row_product(k, j, w);
        if (damped) yj -= row_product(c, j, vel);
      }
      store2(y + 2 * j, yj - row_product(rows, j, y));
    }
  }
  // The backward sweep L' x = D^-1 z, block column by block column (the most recent value last
  // in each sum), in place; done(j) is called once block j of x is final.
  template <class Done>
  void backward(double* y, Done&& done) const {
    for (int j = nb - 1; j >= 0; --j) {
      const double* d = &d_inv[4 * static_cast<std::size_t>(j)];
      const V2 dz = load2(d) * splat(y[2 * j]) + load2(d + 2) * splat(y[2 * j + 1]);
      store2(y + 2 * j, dz - row_product(cols, j, y));
      done(j);
    }
  }

  // S's factor in the given (block) order.
  using NaturalLdlt =
      Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower, Eigen::NaturalOrdering<int>>;

  // Groups S's DOFs into blocks (nb of them): consecutive DOFs whose columns of S have the same
  // rows (the x and y of a node) form a pair, any other DOF a block alone (`single`, its second
  // slot inert). Each DOF's block and slot in it into block_of and sub_of.
  void pair_dofs(const SparseMatrix& s, std::vector<int>& block_of, std::vector<int>& sub_of,
                 std::vector<char>& single) {
    for (int i = 0; i < n;) {
      const bool pair = i + 1 < n && same_rows(s, i, i + 1);
      block_of[static_cast<std::size_t>(i)] = nb;
      sub_of[static_cast<std::size_t>(i)] = 0;
      if (pair) {
        block_of[static_cast<std::size_t>(i) + 1] = nb;
        sub_of[static_cast<std::size_t>(i) + 1] = 1;
      }
      single.push_back(pair ? 0 : 1);
      ++nb;
      i += pair ? 2 : 1;
    }
  }

  // Whether columns i and j of S have the same rows.
  static bool same_rows(const SparseMatrix& s, int i, int j) {
    const int* idx = s.innerIndexPtr();
    const int* outer = s.outerIndexPtr();
    return outer[i + 1] - outer[i] == outer[j + 1] - outer[j] &&
           std::equal(idx + outer[i], idx + outer[i + 1], idx + outer[j]);
  }

  // Orders the blocks by approximate minimum degree on their graph and sets pos and dof;
  // returns each block's place in that order.
  std::vector<int> order_blocks(const SparseMatrix& s, const std::vector<int>& block_of,
                                const std::vector<int>& sub_of) {
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(static_cast<std::size_t>(s.nonZeros()));
    for (int j = 0; j < n; ++j)
      for (SparseMatrix::InnerIterator it(s, j); it; ++it)
        t.emplace_back(block_of[static_cast<std::size_t>(it.row())],
                       block_of[static_cast<std::size_t>(j)], 1.0);
    SparseMatrix graph(nb, nb);
    graph.setFromTriplets(t.begin(), t.end());
    Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> elimination;
    Eigen::AMDOrdering<int>()(graph, elimination);   // elimination.indices()(k): k-th block
    std::vector<int> new_block(static_cast<std::size_t>(nb));
    for (int k = 0; k < nb; ++k) new_block[static_cast<std::size_t>(elimination.indices()(k))] = k;
    pos.resize(static_cast<std::size_t>(n));
    dof.assign(2 * static_cast<std::size_t>(nb), -1);
    for (int i = 0; i < n; ++i) {
      pos[static_cast<std::size_t>(i)] =
          2 * new_block[static_cast<std::size_t>(block_of[static_cast<std::size_t>(i)])] +
          sub_of[static_cast<std::size_t>(i)];
      dof[static_cast<std::size_t>(pos[static_cast<std::size_t>(i)])] = i;
    }
    return new_block;
  }

  // Factorizes S on the padded, permuted unknowns (S = 1 on the inert slots, listed in inert)
  // and keeps the factor as rows, cols and d_inv; throws SolverError(`failed`) if it fails.
  void factorize(const SparseMatrix& s, const std::vector<char>& single,
                 const std::vector<int>& new_block, const char* failed) {
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(static_cast<std::size_t>(s.nonZeros()));
    for (int j = 0; j < n; ++j)
      for (SparseMatrix::InnerIterator it(s, j); it; ++it)
        t.emplace_back(pos[static_cast<std::size_t>(it.row())], pos[static_cast<std::size_t>(j)],
                       it.value());
    for (int k = 0; k < nb; ++k)
      if (single[static_cast<std::size_t>(k)]) {
        const int slot = 2 * new_block[static_cast<std::size_t>(k)] + 1;
        t.emplace_back(slot, slot, 1.0);
        inert.push_back(slot);
      }
    SparseMatrix sp(2 * nb, 2 * nb);
    sp.setFromTriplets(t.begin(), t.end());
    NaturalLdlt ldlt(sp);
    if (ldlt.info() != Eigen::Success) throw SolverError(failed);
    regroup_factor(ldlt);
  }

  // Eigen's L (unit lower, scalar) and D, regrouped: L = L' Ljj, Ljj = [1 0; l 1] the diagonal
  // blocks, so L' = L Ljj^-1 (block column: col0 - l col1, col1) and D' = Ljj D Ljj', whose
  // inverse is [1/d0 + l^2/d1, -l/d1; -l/d1, 1/d1]. Into cols, rows and d_inv.
  void regroup_factor(const NaturalLdlt& ldlt) {
    const SparseMatrix& l = ldlt.matrixL().nestedExpression();   // strictly lower, unit diagonal
    std::vector<double> pair(static_cast<std::size_t>(nb), 0.0);
    std::vector<Entry> by_col, by_row;
    by_col.reserve(static_cast<std::size_t>(l.nonZeros()));
    for (int j = 0; j < 2 * nb; ++j)
      for (SparseMatrix::InnerIterator it(l, j); it; ++it) {
        const int r = static_cast<int>(it.row());
        if (r / 2 == j / 2)
          pair[static_cast<std::size_t>(j / 2)] = it.value();   // L(2K+1, 2K)
        else   // listed by block column: the entry's "row" is its block column
          by_col.push_back({j / 2, r / 2, 2 * (j % 2) + r % 2, it.value()});
      }
    compress(by_col, nb, cols.start, cols.index, cols.value);
    for (int j = 0; j < nb; ++j) {
      const double lj = pair[static_cast<std::size_t>(j)];
      for (int p = cols.start[j]; p < cols.start[j + 1]; ++p) {
        double* v = &cols.value[4 * static_cast<std::size_t>(p)];
        v[0] -= lj * v[2];
        v[1] -= lj * v[3];
        const int r = cols.index[static_cast<std::size_t>(p)];
        by_row.push_back({r, j, 0, v[0]});
        by_row.push_back({r, j, 1, v[2]});
        by_row.push_back({r, j, 2, v[1]});
        by_row.push_back({r, j, 3, v[3]});
      }
      for (int p = cols.start[j], q = cols.start[j + 1] - 1; p < q; ++p, --q) {   // descending
        std::swap(cols.index[static_cast<std::size_t>(p)], cols.index[static_cast<std::size_t>(q)]);
        std::swap_ranges(&cols.value[4 * static_cast<std::size_t>(p)],
                         &cols.value[4 * static_cast<std::size_t>(p) + 4],
                         &cols.value[4 * static_cast<std::size_t>(q)]);
      }
      const double d0 = ldlt.vectorD()(2 * j), d1 = ldlt.vectorD()(2 * j + 1);
      d_inv.insert(d_inv.end(), {1.0 / d0 + lj * lj / d1, -lj / d1, -lj / d1, 1.0 / d1});
    }
    compress(by_row, nb, rows.start, rows.index, rows.value);
  }
};

Ss22::Ss22(const SparseMatrix& mass, const SparseMatrix* damping, const SparseMatrix& stiffness,
           double dt, double theta1, double theta2, Path path)
    : mass_(mass), damping_(damping), stiffness_(stiffness), dt_(dt), theta1_(theta1),
      theta2_(theta2), path_(path) {
  SparseMatrix s = mass + (0.5 * theta2 * dt * dt) * stiffness;
  if (damping) s += (theta1 * dt) * (*damping);
  const char* failed =
      "SS22: the effective matrix M + theta1 dt C + theta2 dt^2/2 K could not be factorized "
      "(is the mass matrix positive, and the mesh valid?)";
  const int n = static_cast<int>(s.rows());
  alpha_.resize(n);
  if (path == Path::reference) {
    solver_.compute(s);
    if (solver_.info() != Eigen::Success) throw SolverError(failed);
    return;
  }

  auto b = std::make_unique<Blocked>();
  b->n = n;
  std::vector<int> block_of(static_cast<std::size_t>(n)), sub_of(static_cast<std::size_t>(n));
  std::vector<char> single;   // per block: one DOF (the second slot inert)
  b->pair_dofs(s, block_of, sub_of, single);
  const std::vector<int> new_block = b->order_blocks(s, block_of, sub_of);
  b->factorize(s, single, new_block, failed);

  const int nb = b->nb;
  b->k = block_rows(stiffness, b->pos, nb);
  b->damped = damping != nullptr;
  if (damping) b->c = block_rows(*damping, b->pos, nb);
  b->w = Eigen::VectorXd::Zero(2 * nb);
  b->vel = Eigen::VectorXd::Zero(2 * nb);
  b->y = Eigen::VectorXd::Zero(2 * nb);
  blocked_ = std::move(b);
}

Ss22::~Ss22() = default;

const Eigen::VectorXd& Ss22::step(Eigen::VectorXd& u, Eigen::VectorXd& v,
                                  const Eigen::VectorXd& force_avg) {
  // Eq. (4): M alpha + C (v_n + theta1 dt alpha) + K (u_n + theta1 dt v_n + theta2 dt^2/2 alpha)
  //          = F_avg
  const double half_dt2 = 0.5 * dt_ * dt_;
  if (blocked_) {
    Blocked& b = *blocked_;
    const double c1 = theta1_ * dt_;
    double* w = b.w.data();
    double* y = b.y.data();
    double* vel = b.vel.data();
    const int* pos = b.pos.data();
    for (int i = 0; i < b.n; ++i) {   // the inert slots stay 0 in w and vel
      w[pos[i]] = u[i] + c1 * v[i];
      y[pos[i]] = force_avg[i];
    }
    for (int i : b.inert) y[i] = 0.0;   // 0 after any solve but one that met NaN
    if (b.damped)
      for (int i = 0; i < b.n; ++i) vel[pos[i]] = v[i];
    b.forward(y, w, vel);
    const int* dof = b.dof.data();
    double* alpha = alpha_.data();
    b.backward(y, [&](int j) {   // the state update of block j as soon as it is known
      for (int slot = 2 * j; slot < 2 * j + 2; ++slot) {
        const int i = dof[slot];
        if (i < 0) continue;
        const double a = y[slot];
        alpha[i] = a;
        u[i] += dt_ * v[i] + half_dt2 * a;
        v[i] += dt_ * a;
      }
    });
    return alpha_;
  }
  // Reference path. In place on buffers sized once: no heap allocation per step, and the same
  // operations in the same order as the expression forms (Eigen evaluates `f - K w` as f, then
  // K w scattered into it with factor -1; `r -= C v` through a temporary), so the same bits.
  work_ = u + (theta1_ * dt_) * v;
  rhs_ = force_avg;
  rhs_.noalias() -= stiffness_ * work_;
  if (damping_) {
    product_.noalias() = (*damping_) * v;
    rhs_ -= product_;
  }
  alpha_ = solver_.solve(rhs_);
  u += dt_ * v + half_dt2 * alpha_;
  v += dt_ * alpha_;
  return alpha_;
}

void Ss22::solve_effective(const Eigen::VectorXd& rhs, Eigen::VectorXd& x) const {
  if (!blocked_) {
    x = solver_.solve(rhs);
    return;
  }
  const Blocked& b = *blocked_;
  if (x.size() != b.n) x.resize(b.n);
  double* y = b.y.data();
  b.y.setZero();
  for (int i = 0; i < b.n; ++i) y[b.pos[i]] = rhs[i];
  b.forward(y, nullptr, nullptr);
  b.backward(y, [](int) {});
  for (int i = 0; i < b.n; ++i) x[i] = y[b.pos[i]];
}

}  // namespace iw
