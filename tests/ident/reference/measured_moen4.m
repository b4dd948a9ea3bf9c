## Octave control's moen4 (SLICOT IB01) on the four DaISy records of ../shared/data, estimated on
## the first 2/3 and validated on the last 1/3, as scripts/measured_identification.py runs
## vibiso: means of the estimation part removed from the whole record, free run on the
## validation part from the initial state that best fits its first 10 n samples (as vibiso's
## ValidateStateSpace does), fit % = 100 (1 - |y - yhat| / |y - mean y|). moen4 at s = 15 and
## each order n = 1 .. 10 (moen4 asks for its own order on stdin, so it is given); the table gives
## the n whose validation fit is best (chosen on the validation part itself: an optimistic
## reference) and the fit at n = 4.
##
## Run from the repository root (needs apt-get install octave octave-control):
##     octave-cli tests/ident/reference/measured_moen4.m > tests/ident/reference/measured_moen4.txt
1;
pkg load control

function fit = free_run_fit (sys, u, y)
  n = rows (sys.a); q = rows (sys.c); N = rows (y);
  M = min (N, 10 * n);
  forced = lsim (ss (sys.a, sys.b, sys.c, sys.d, 1), u);
  O = zeros (M * q, n); Ak = eye (n);
  for k = 1:M
    O((k-1)*q+1:k*q, :) = sys.c * Ak; Ak = Ak * sys.a;
  endfor
  r = (y(1:M, :) - forced(1:M, :))'; x0 = pinv (O) * r(:);
  free = lsim (ss (sys.a, zeros (n, columns (u)), sys.c, zeros (q, columns (u)), 1), zeros (N, columns (u)), [], x0);
  yhat = forced + free;
  fit = 100 * (1 - vecnorm (y - yhat) ./ vecnorm (y - mean (y)));
endfunction

root = "../shared/data/external/";
cases = {"dryer", "daisy-dryer/dryer.dat", 1, 2;
         "CD-player arm", "daisy-cd-player-arm/CD_player_arm.dat", [1 2], [3 4];
         "robot arm", "daisy-mechanical-siso/robot_arm.dat", 1, 2;
         "flutter", "daisy-mechanical-siso/flutter.dat", 1, 2};
printf ("# moen4 (Octave %s, control %s), s = 15; written by measured_moen4.m\n", version (), ...
        pkg ("describe", "control"){1}.version);
printf ("# record | best n in 1..10 | its free-run fit %% (validation, per output) | fit at n = 4\n");
for c = 1:rows (cases)
  d = load ([root cases{c, 2}]);
  N = rows (d); k = floor (2 * N / 3);
  d = d - mean (d(1:k, :));
  u = d(:, cases{c, 3}); y = d(:, cases{c, 4});
  est = iddata (y(1:k, :), u(1:k, :), 1);
  best = -Inf; bn = 0; bf = []; f4 = [];
  for n = 1:10
    try
      s = moen4 (est, "s", 15, "n", n);
      f = free_run_fit (s, u(k+1:end, :), y(k+1:end, :));
      if (n == 4) f4 = f; endif
      if (all (isfinite (f)) && mean (f) > best)
        best = mean (f); bn = n; bf = f;
      endif
    catch
    end_try_catch
  endfor
  fmt = @(v) strjoin (arrayfun (@(x) sprintf ("%.1f", x), v, "UniformOutput", false), ", ");
  printf ("%s | %d | %s | %s\n", cases{c, 1}, bn, fmt (bf), fmt (f4));
endfor
