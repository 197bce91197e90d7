// The SLICOT 5.0 routines smc calls, as Fortran 77 declares them
// (Debian's libslicot-dev ships the library without a C header):
// column-major arrays (Eigen's default), INTEGER = int, LOGICAL = int, and
// gfortran's hidden CHARACTER lengths (size_t each, after the last
// argument). Used by src/design/linear.cpp and by tests/test_slicot.cpp,
// which calls SB01BD directly as the reference of its battery.
#pragma once

#include <cstddef>

extern "C" {
// SB01BD: F with eig(A + B F) = (WR, WI) for the eigenvalues of A outside
// Re < ALPHA (DICO = 'C'); Varga, IEEE TAC 26 (1981) 517-519.
void sb01bd_(const char* dico, const int* n, const int* m, const int* np, const double* alpha, double* a,
             const int* lda, double* b, const int* ldb, double* wr, double* wi, int* nfp, int* nap, int* nup,
             double* f, const int* ldf, double* z, const int* ldz, const double* tol, double* dwork,
             const int* ldwork, int* iwarn, int* info, std::size_t dico_len);
// SB03MD: op(A)^T X + X op(A) = scale C (DICO = 'C'), with SEP and FERR (JOB = 'B').
void sb03md_(const char* dico, const char* job, const char* fact, const char* trana, const int* n, double* a,
             const int* lda, double* u, const int* ldu, double* c, const int* ldc, double* scale, double* sep,
             double* ferr, double* wr, double* wi, int* iwork, double* dwork, const int* ldwork, int* info,
             std::size_t, std::size_t, std::size_t, std::size_t);
// SB02OD: Q + A^T X + X A - (L + X B) R^{-1} (L + X B)^T = 0 (DICO = 'C', JOBB = 'B').
void sb02od_(const char* dico, const char* jobb, const char* fact, const char* uplo, const char* jobl,
             const char* sort, const int* n, const int* m, const int* p, const double* a, const int* lda,
             const double* b, const int* ldb, const double* q, const int* ldq, const double* r, const int* ldr,
             const double* l, const int* ldl, double* rcond, double* x, const int* ldx, double* alfar,
             double* alfai, double* beta, double* s, const int* lds, double* t, const int* ldt, double* u,
             const int* ldu, const double* tol, int* iwork, double* dwork, const int* ldwork, int* bwork, int* info,
             std::size_t, std::size_t, std::size_t, std::size_t, std::size_t, std::size_t);
}
