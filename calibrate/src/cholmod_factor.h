#pragma once
// A CHOLMOD supernodal Cholesky factor A = P·L·Lᵀ·Pᵀ that several threads can solve against at
// once (private to calibrate/src). Eigen's CholmodSupernodalLLT keeps one cholmod_common for
// all calls, which is not thread-safe; here the factor is read-only after construction and each
// thread solves through its own Workspace (cholmod_common and buffers), as CHOLMOD's
// documentation prescribes for concurrent solves.
#include <Eigen/Core>
#include <Eigen/SparseCore>

struct cholmod_factor_struct;
struct cholmod_common_struct;
struct cholmod_dense_struct;

namespace calibrate {

class CholmodFactor {
 public:
  // A: symmetric positive definite, n×n, compressed (std::logic_error otherwise); only its
  // lower triangle is read. Throws th::EnvironmentError when CHOLMOD fails (out of memory; a
  // matrix that is not positive definite cannot come from the grid's M-matrix).
  explicit CholmodFactor(const Eigen::SparseMatrix<double>& A);
  ~CholmodFactor();
  CholmodFactor(const CholmodFactor&) = delete;
  CholmodFactor& operator=(const CholmodFactor&) = delete;

  long long nonzeros() const;  // nnz(L)
  bool supernodal() const;

  // Per-thread solve state: its own cholmod_common and the solve's buffers, reused from one
  // block of right-hand sides to the next (no fresh 10⁷-entry allocations and page faults per
  // block). One per thread; a Workspace must not outlive its factor.
  class Workspace {
   public:
    explicit Workspace(const CholmodFactor& factor);
    ~Workspace();
    Workspace(const Workspace&) = delete;
    Workspace& operator=(const Workspace&) = delete;
    // X = A⁻¹·B for a dense n×k B (column-major; n rows or std::logic_error); X is resized to
    // n×k. Throws th::EnvironmentError when CHOLMOD fails (out of memory).
    void solve(const Eigen::MatrixXd& B, Eigen::MatrixXd& X);

   private:
    const CholmodFactor& factor_;
    cholmod_common_struct* common_;
    cholmod_dense_struct *x_ = nullptr, *y_ = nullptr, *e_ = nullptr;
  };

 private:
  cholmod_factor_struct* factor_ = nullptr;
  cholmod_common_struct* common_ = nullptr;  // the one used to analyse and factorise
  int n_ = 0;
};

// While alive, OpenBLAS (if it is the BLAS in the process) runs on the calling thread only, so
// that threads each solving their own right-hand sides do not also fork BLAS threads (on 2
// cores that oversubscribes). Restores the previous thread count. Process-wide: one at a time.
class SingleThreadedBlas {
 public:
  SingleThreadedBlas();
  ~SingleThreadedBlas();
  SingleThreadedBlas(const SingleThreadedBlas&) = delete;
  SingleThreadedBlas& operator=(const SingleThreadedBlas&) = delete;

 private:
  int previous_ = 0;
};

}  // namespace calibrate
