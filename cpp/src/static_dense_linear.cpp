// A dense symmetric-indefinite linear solver for Ipopt's KKT systems, plugged in through
// the MA27 interface of Ipopt's linear-solver loader (LSL_setMA27 in HSLLoader.h).
//
// Why: our NLPs are tiny (the hand: ~75 KKT rows) and Debian's MUMPS 5.5 costs ~0.1 ms of
// fixed overhead per call (structure save/restore, gfortran string compares, mallocs),
// several calls per Ipopt iteration, which was most of the static solver's time. A dense
// Bunch-Kaufman LDL^T (LAPACK dsytrf/dsytrs, which Ipopt links anyway) factorises a
// 75 x 75 matrix in a few microseconds and gives the inertia Ipopt needs for its
// regularisation. It keeps no global state, so it is thread-safe (unlike MUMPS).
//
// The MA27 calling convention as Ipopt 3.11's Ma27TSolverInterface uses it:
//   ma27id(ICNTL, CNTL)                      defaults
//   ma27ad(N, NZ, IRN, ICN, IW, LIW, ...)    analysis: INFO(5) = real space, INFO(6) = integer space
//   ma27bd(N, NZ, IRN, ICN, A, LA, IW, ...)  factorisation: A(1:NZ) holds the values on entry;
//                                            INFO(1) = 0 / 3 (singular) / -3, -4 (space),
//                                            INFO(15) = number of negative eigenvalues
//   ma27cd(N, A, LA, IW, LIW, W, ..., RHS)   solve in place
// We keep the factor (N x N, column-major, lower) in A and LAPACK's pivots in IW.
#include <HSLLoader.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <vector>

extern "C" {
void dsytrf_(const char* uplo, const int* n, double* a, const int* lda, int* ipiv, double* work, const int* lwork,
             int* info);
void dsytrs_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda, const int* ipiv,
             double* b, const int* ldb, int* info);
}

namespace orthograsp {

namespace {

static_assert(sizeof(ipfint) == sizeof(int), "LAPACK and Ipopt integers must agree");

// Relative size below which a pivot (1x1) or a 2x2 block's determinant counts as zero:
// Ipopt then perturbs the constraint block (delta_c), as it does for MA27's rank warning.
constexpr double kZeroPivot = 1e-14;

void dense_ma27id(ipfint* icntl, double* cntl) {
  std::fill(icntl, icntl + 30, 0);
  std::fill(cntl, cntl + 5, 0.0);
  cntl[0] = 1e-8;
}

void dense_ma27ad(ipfint* n, ipfint* nz, const ipfint*, const ipfint*, ipfint*, ipfint*, ipfint*, ipfint*,
                  ipfint* nsteps, ipfint*, ipfint*, double*, ipfint* info, double* ops) {
  std::fill(info, info + 20, 0);
  const long N = *n;
  // Ipopt allocates A with max(NZ, la_init_factor x INFO(5)) and IW with
  // liw_init_factor x INFO(6) entries.
  info[4] = static_cast<ipfint>(std::max<long>(N * N, *nz));
  info[5] = static_cast<ipfint>(N + 1);
  *nsteps = 1;
  if (ops) *ops = static_cast<double>(N) * N * N / 3.0;
}

void dense_ma27bd(ipfint* n, ipfint* nz, const ipfint* irn, const ipfint* icn, double* a, ipfint* la, ipfint* iw,
                  ipfint* liw, ipfint*, ipfint*, ipfint* maxfrt, ipfint*, ipfint*, double*, ipfint* info) {
  std::fill(info, info + 20, 0);
  const int N = *n, NZ = *nz;
  *maxfrt = std::max(1, N);
  if (static_cast<long>(*la) < static_cast<long>(N) * N) {
    info[0] = -4;
    info[1] = N * N;
    return;
  }
  if (*liw < N + 1) {
    info[0] = -3;
    info[1] = N + 1;
    return;
  }
  thread_local std::vector<double> values, work;
  values.assign(a, a + NZ);
  // Duplicates are summed, either triangle accepted (as MA27 does).
  std::fill(a, a + static_cast<long>(N) * N, 0.0);
  for (int e = 0; e < NZ; ++e) {
    const int i = irn[e] - 1, j = icn[e] - 1;
    if (i < 0 || j < 0 || i >= N || j >= N) continue;  // MA27 ignores out-of-range entries
    const int r = std::max(i, j), c = std::min(i, j);
    a[static_cast<long>(c) * N + r] += values[e];
  }
  double amax = 0.0;
  for (long k = 0; k < static_cast<long>(N) * N; ++k) amax = std::max(amax, std::abs(a[k]));
  if (N == 0) return;
  const int lwork = std::max(1, 64 * N);
  work.resize(lwork);
  int lapack_info = 0;
  const char uplo = 'L';
  dsytrf_(&uplo, &N, a, &N, iw + 1, work.data(), &lwork, &lapack_info);
  iw[0] = N;
  // Inertia from the block-diagonal D; a (near) zero pivot is a singular matrix.
  const double tiny = kZeroPivot * std::max(amax, std::numeric_limits<double>::min());
  int negative = 0, rank = 0;
  bool singular = lapack_info > 0;
  const int* ipiv = iw + 1;
  for (int k = 0; k < N;) {
    if (ipiv[k] > 0) {
      const double d = a[static_cast<long>(k) * N + k];
      if (std::abs(d) <= tiny) singular = true;
      else ++rank;
      if (d < 0.0) ++negative;
      k += 1;
    } else {
      const double p = a[static_cast<long>(k) * N + k], q = a[static_cast<long>(k) * N + k + 1],
                   r = a[static_cast<long>(k + 1) * N + k + 1];
      const double det = p * r - q * q;  // a 2x2 Bunch-Kaufman block: det < 0 by construction
      if (std::abs(det) <= tiny * tiny) singular = true;
      else rank += 2;
      if (det < 0.0) ++negative;
      else if (p + r < 0.0) negative += 2;
      k += 2;
    }
  }
  info[14] = negative;
  if (singular) {
    info[0] = 3;  // MA27's "matrix is rank deficient" warning: Ipopt treats it as singular
    info[1] = rank;
  }
}

void dense_ma27cd(ipfint* n, double* a, ipfint*, ipfint* iw, ipfint*, double*, ipfint*, double* rhs, ipfint*,
                  ipfint*, ipfint*, double*) {
  const int N = *n, one = 1;
  if (N == 0) return;
  int lapack_info = 0;
  const char uplo = 'L';
  dsytrs_(&uplo, &N, &one, a, &N, iw + 1, rhs, &N, &lapack_info);
}

}  // namespace

// Installs the dense solver as Ipopt's "ma27" (once per process; idempotent).
void install_dense_ipopt_linear_solver() {
  static std::once_flag once;
  std::call_once(once, [] { LSL_setMA27(dense_ma27ad, dense_ma27bd, dense_ma27cd, dense_ma27id); });
}

}  // namespace orthograsp
