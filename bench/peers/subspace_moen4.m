## Octave control's moen4 (SLICOT IB01AD/BD/CD) on the workloads of bench/subspace_bench.cc: a
## random stable 6-input, 6-output discrete plant (8 and 12 states) driven by white noise, 1 %
## output noise; N = 10 000 at s = 10, n = 8 and N = 100 000 at s = 20, n = 12. Times moen4
## alone (tic/toc). Run with one BLAS thread, as vibiso's benchmark runs on one core:
##     OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 octave-cli bench/peers/subspace_moen4.m
pkg load control
rand("seed",1); randn("seed",1);
N = 10000; m = 6; q = 6; n = 8;
A = randn(n); A = 0.9 * A / max(abs(eig(A))); sys = ss(A, randn(n, m), randn(q, n), zeros(q, m), 1);
u = randn(N, m);
y = lsim(sys, u);
y = y + 0.01 * std(y(:)) * randn(size(y));
dat = iddata(y, u, 1);
tic; s = moen4(dat, "s", 10, "n", n); t = toc;
printf("moen4 N=%d s=10 n=%d: %.3f s\n", N, n, t);
n2 = 12; A = randn(n2); A = 0.9 * A / max(abs(eig(A))); sys = ss(A, randn(n2, m), randn(q, n2), zeros(q, m), 1);
N = 100000; u = randn(N, m); y = lsim(sys, u); y = y + 0.01 * std(y(:)) * randn(size(y));
dat = iddata(y, u, 1);
tic; s = moen4(dat, "s", 20, "n", 12); t = toc;
printf("moen4 N=%d s=20 n=12: %.3f s\n", N, t);
