## Different-algorithm check of OKID/ERA: MOESP/N4SID (moen4, SLICOT IB01AD/BD via the GNU Octave
## control package) on the same mean-removed DaISy data and at the same model orders as
## tests/ident/reference/okid_reference.py. Not used by the C++ tests.
##
## Run from the repository root:
##     octave-cli tests/ident/reference/okid_octave.m
##     /usr/bin/python3 tests/ident/reference/okid_reference.py --compare-octave
## It writes tests/ident/reference/okid_moen4_<name>.txt (sizes n m q, then A, B, C, D row-major,
## 17 significant digits). s = 15 block rows matches the Hankel block rows of the OKID cases.
## It also writes tests/ident/reference/okid_moen4_oe_<name>.txt, read by
## tests/ident/subspace_test.cc: for moen4's A and C, the B, D and x(0) that minimise the free-run
## (simulation) error sum_k |y(k) - C A^k x0 - sum_t C A^(k-1-t) B u(t) - D u(k)|^2, solved with
## backslash on regressor columns simulated by lsim (sizes n m q, then B, D, x0 row-major).
1;
pkg load control

function write_model (name, sys)
  f = fopen (fullfile ("tests", "ident", "reference", ["okid_moen4_" name ".txt"]), "w");
  fprintf (f, "# %s: moen4 (Octave %s, control %s); written by okid_octave.m\n", name, ...
           version (), pkg ("describe", "control"){1}.version);
  fprintf (f, "%d %d %d\n", rows (sys.a), columns (sys.b), rows (sys.c));
  for M = {sys.a, sys.b, sys.c, sys.d}
    fprintf (f, "%.17g ", M{1}.');
    fprintf (f, "\n");
  endfor
  fclose (f);
  e = eig (sys.a);
  [~, i] = sort (-abs (e));
  printf ("%s moen4 eigenvalues:", name);
  printf (" %.4f%+.4fi", [real(e(i)) imag(e(i))].');
  printf ("\n");
endfunction

function write_output_error (name, sys, u, y)
  A = sys.a; C = sys.c;
  n = rows (A); m = columns (u); q = columns (y); N = rows (y);
  Phi = zeros (N * q, n * m + q * m + n);
  col = 0;
  for j = 1:m                         # vec(B), column-major: B(i, j)
    for i = 1:n
      e = zeros (n, 1); e(i) = 1;
      r = lsim (ss (A, e, C, zeros (q, 1), 1), u(:, j));
      col += 1; Phi(:, col) = r(:);
    endfor
  endfor
  for j = 1:m                         # vec(D), column-major: D(c, j)
    for c = 1:q
      r = zeros (N, q); r(:, c) = u(:, j);
      col += 1; Phi(:, col) = r(:);
    endfor
  endfor
  for i = 1:n                         # x(0)
    e = zeros (n, 1); e(i) = 1;
    r = lsim (ss (A, zeros (n, 1), C, zeros (q, 1), 1), zeros (N, 1), [], e);
    col += 1; Phi(:, col) = r(:);
  endfor
  theta = Phi \ y(:);
  B = reshape (theta(1:n*m), n, m);
  D = reshape (theta(n*m+1:n*m+q*m), q, m);
  x0 = theta(n*m+q*m+1:end);
  f = fopen (fullfile ("tests", "ident", "reference", ["okid_moen4_oe_" name ".txt"]), "w");
  fprintf (f, "# %s: output-error B, D, x0 for moen4's A, C (Octave %s); written by okid_octave.m\n", ...
           name, version ());
  fprintf (f, "%d %d %d\n", n, m, q);
  for M = {B, D, x0}
    fprintf (f, "%.17g ", M{1}.');
    fprintf (f, "\n");
  endfor
  fclose (f);
endfunction

## name, file, input columns, output columns, order (as in okid_reference.py CASES)
cases = {"cd_player", "data/daisy_cd_player_arm.dat", [1 2], [3 4], 8;
         "dryer", "data/daisy_dryer.dat", 1, 2, 4};
for c = 1:rows (cases)
  d = load (cases{c, 2});
  d = d - mean (d);
  dat = iddata (d(:, cases{c, 4}), d(:, cases{c, 3}), 1);
  sys = moen4 (dat, "s", 15, "n", cases{c, 5}, "rcond", 0.0, "tol", -1.0);
  write_model (cases{c, 1}, sys);
  write_output_error (cases{c, 1}, sys, d(:, cases{c, 3}), d(:, cases{c, 4}));
endfor
