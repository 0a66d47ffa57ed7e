#include "cholmod_factor.h"

#include <cholmod.h>
#include <dlfcn.h>

#include <memory>
#include <stdexcept>
#include <string>

#include "common/error.h"

namespace calibrate {
namespace {
// A cholmod_sparse view of Eigen's compressed column storage (no copy; CHOLMOD only reads it).
cholmod_sparse lowerView(const Eigen::SparseMatrix<double>& A) {
  cholmod_sparse s{};
  s.nrow = static_cast<size_t>(A.rows());
  s.ncol = static_cast<size_t>(A.cols());
  s.nzmax = static_cast<size_t>(A.nonZeros());
  s.p = const_cast<int*>(A.outerIndexPtr());
  s.i = const_cast<int*>(A.innerIndexPtr());
  s.nz = nullptr;
  s.x = const_cast<double*>(A.valuePtr());
  s.z = nullptr;
  s.stype = -1;  // symmetric, lower triangle stored (the upper part is ignored)
  s.itype = CHOLMOD_INT;
  s.xtype = CHOLMOD_REAL;
  s.dtype = CHOLMOD_DOUBLE;
  s.sorted = 1;
  s.packed = 1;
  return s;
}
}  // namespace

CholmodFactor::CholmodFactor(const Eigen::SparseMatrix<double>& A)
    : common_(new cholmod_common), n_(static_cast<int>(A.rows())) {
  if (!A.isCompressed()) {
    delete common_;
    throw std::logic_error("CholmodFactor: A must be compressed");
  }
  cholmod_start(common_);
  common_->supernodal = CHOLMOD_SUPERNODAL;
  common_->final_ll = 1;
  common_->print = 0;  // failures are thrown with CHOLMOD's status instead
  // METIS nested dissection; AMD only if METIS fails (CHOLMOD's default would stop at AMD when
  // AMD's fill looks acceptable). On the seed's generic grid (10⁴ unknowns) METIS keeps 0.73M
  // entries in L against AMD's 1.27M, and the solves' cost follows nnz(L).
  common_->nmethods = 1;
  common_->method[0].ordering = CHOLMOD_METIS;
  cholmod_sparse a = lowerView(A);
  factor_ = cholmod_analyze(&a, common_);
  if (!factor_) {
    common_->method[0].ordering = CHOLMOD_AMD;
    common_->status = CHOLMOD_OK;
    factor_ = cholmod_analyze(&a, common_);
  }
  if (!factor_ || common_->status != CHOLMOD_OK || !cholmod_factorize(&a, factor_, common_) ||
      common_->status != CHOLMOD_OK) {
    const int status = common_->status;
    if (factor_) cholmod_free_factor(&factor_, common_);
    cholmod_finish(common_);
    delete common_;
    throw th::EnvironmentError("CHOLMOD factorisation failed (status " + std::to_string(status) +
                               (status == CHOLMOD_OUT_OF_MEMORY ? ": out of memory)" : ")"));
  }
}

CholmodFactor::~CholmodFactor() {
  cholmod_free_factor(&factor_, common_);
  cholmod_finish(common_);
  delete common_;
}

long long CholmodFactor::nonzeros() const {
  // Supernodal: the entries stored in the supernodes (as Eigen's wrapper reports it).
  return static_cast<long long>(common_->lnz);
}

bool CholmodFactor::supernodal() const {
  return factor_->is_super != 0;
}

CholmodFactor::Workspace::Workspace(const CholmodFactor& factor)
    : factor_(factor), common_(new cholmod_common) {
  cholmod_start(common_);
  common_->print = 0;
}

CholmodFactor::Workspace::~Workspace() {
  cholmod_free_dense(&x_, common_);
  cholmod_free_dense(&y_, common_);
  cholmod_free_dense(&e_, common_);
  cholmod_finish(common_);
  delete common_;
}

void CholmodFactor::Workspace::solve(const Eigen::MatrixXd& B, Eigen::MatrixXd& X) {
  if (B.rows() != factor_.n_) throw std::logic_error("CholmodFactor: B has the wrong rows");
  cholmod_dense b{};
  b.nrow = static_cast<size_t>(B.rows());
  b.ncol = static_cast<size_t>(B.cols());
  b.nzmax = b.nrow * b.ncol;
  b.d = b.nrow;
  b.x = const_cast<double*>(B.data());
  b.xtype = CHOLMOD_REAL;
  b.dtype = CHOLMOD_DOUBLE;
  // The factor is only read by a solve; common_, x_, y_, e_ are this thread's own.
  if (!cholmod_solve2(CHOLMOD_A, factor_.factor_, &b, nullptr, &x_, nullptr, &y_, &e_, common_) ||
      !x_)
    throw th::EnvironmentError(
        "CHOLMOD solve failed (status " + std::to_string(common_->status) +
        (common_->status == CHOLMOD_OUT_OF_MEMORY ? ": out of memory)" : ")"));
  X = Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>(
      static_cast<double*>(x_->x), B.rows(), B.cols(),
      Eigen::OuterStride<>(static_cast<Eigen::Index>(x_->d)));
}

namespace {
using SetThreads = void (*)(int);
using GetThreads = int (*)();
}  // namespace

SingleThreadedBlas::SingleThreadedBlas() {
  // Looked up at run time: only OpenBLAS has these; any other BLAS is left as it is.
  const auto set = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  const auto get = reinterpret_cast<GetThreads>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
  if (!set || !get) return;
  previous_ = get();
  set(1);
}

SingleThreadedBlas::~SingleThreadedBlas() {
  if (previous_ <= 0) return;
  if (const auto set =
          reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads")))
    set(previous_);
}

}  // namespace calibrate
