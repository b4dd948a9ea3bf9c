## Different-algorithm check of OKID/ERA: MOESP/N4SID (moen4, SLICOT IB01AD/BD via the GNU Octave
## control package) on the same mean-removed DaISy data and at the same model orders as
## tests/ident/reference/okid_reference.py. Not used by the C++ tests.
##
## Run from the repository root:
##     octave-cli tests/ident/reference/okid_octave.m
##     /usr/bin/python3 tests/ident/reference/okid_reference.py --compare-octave
## It writes tests/ident/reference/okid_moen4_<name>.txt (sizes n m q, then A, B, C, D row-major,
## 17 significant digits). s = 15 block rows matches the Hankel block rows of the OKID cases.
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

## name, file, input columns, output columns, order (as in okid_reference.py CASES)
cases = {"cd_player", "data/daisy_cd_player_arm.dat", [1 2], [3 4], 8;
         "dryer", "data/daisy_dryer.dat", 1, 2, 4};
for c = 1:rows (cases)
  d = load (cases{c, 2});
  d = d - mean (d);
  dat = iddata (d(:, cases{c, 4}), d(:, cases{c, 3}), 1);
  sys = moen4 (dat, "s", 15, "n", cases{c, 5}, "rcond", 0.0, "tol", -1.0);
  write_model (cases{c, 1}, sys);
endfor
