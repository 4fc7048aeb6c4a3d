% SLICOT's n4sid (IB01AD/BD/CD through Octave's control package) on the DaISy records, with the same order
% n, block rows s and split as ctrlkit's comparison (tests/identification/subspace/daisy_test.cpp,
% docs/subspace.md), and its time on the multi-output shapes of tests/benchmarks/subspace_bench.cpp.
% Run through run.sh (which skips cleanly when Octave or its control package is missing):
%   tools/slicot_compare/run.sh /path/to/shared/data/daisy
% Prints, per record and preprocessing, the validation fit % of the simulated model (x0 estimated on the
% validation half by least squares, as ctrlkit's estimate_initial_state) and of the one-step predictor
% with SLICOT's Kalman gain, and the median time of the n4sid call alone (iddata built beforehand; for the
% benchmark shapes both wall and process CPU time).
% SLICOT's n4sid computes the MOESP weighting (ctrlkit's SubspaceMethod::moesp = slicot_n4sid).
function slicot_n4sid(daisy_dir, repetitions)
  if nargin < 2
    repetitions = 21;
  end
  pkg load control
  v = ver('control');
  printf('# Octave %s, control package %s (SLICOT IB01AD/BD, n4sid = method 1 = METH N, ALG = C), %s UTC\n', ...
         version(), v.Version, datestr(now_utc(), 'yyyy-mm-dd HH:MM'));
  records = {'dryer.dat', 1, 4, 10; 'CD_player_arm.dat', 2, 4, 15; 'robot_arm.dat', 1, 4, 10};
  printf('record | preprocessing | n | s | simulation fit %% | predictor fit %% | n4sid time [ms]\n');
  for r = 1:rows(records)
    [file, m, n, s] = records{r, :};
    path = fullfile(daisy_dir, file);
    if exist(path, 'file') ~= 2
      printf('%s | not found under %s: skipped\n', file, daisy_dir);
      continue;
    end
    t = load(path);
    h = floor(rows(t) / 2);
    e = t(1:h, :);
    w = t(h + 1:end, :);
    for mode = 1:2
      if mode == 1  % each half's own mean removed
        ee = e - mean(e);
        vv = w - mean(w);
        label = 'own means';
      else          % the estimation half's mean removed from both halves
        ee = e - mean(e);
        vv = w - mean(e);
        label = 'estimation mean';
      end
      [sim_fit, pred_fit, ms] = identify(ee(:, 1:m), ee(:, m + 1:end), vv(:, 1:m), vv(:, m + 1:end), n, s, ...
                                         repetitions);
      printf('%s | %s | %d | %d | %s | %s | %.2f\n', file, label, n, s, fmt(sim_fit), fmt(pred_fit), ms);
    end
  end
  % The multi-output shapes of BM_Subspace_Shape: m = 2, p = 6, n = 6, 5 % output noise. SLICOT's time
  % depends on the shape, not on the values, so a seeded Octave record stands in for the benchmark's own.
  printf('\nshape (m, p, s, N) | n4sid wall time [ms] | n4sid CPU time [ms] (medians of %d)\n', repetitions);
  shapes = [2 6 15 1000; 2 6 15 10000; 2 6 10 4000; 2 2 15 1024; 1 1 10 500; 1 1 10 512];
  for k = 1:rows(shapes)
    [u, y] = synthetic(shapes(k, 1), shapes(k, 2), min(6, shapes(k, 2) * (shapes(k, 3) - 1)), shapes(k, 4));
    dat = iddata(y, u);
    [ms, cpu_ms] = time_n4sid(dat, min(6, shapes(k, 2) * (shapes(k, 3) - 1)), shapes(k, 3), repetitions);
    printf('%d, %d, %d, %d | %.2f | %.2f\n', shapes(k, :), ms, cpu_ms);
  end
end

function [sim_fit, pred_fit, ms] = identify(ue, ye, uv, yv, n, s, repetitions)
  dat = iddata(ye, ue);
  [sys, ~, info] = n4sid(dat, n, 's', s, 'alg', 'C');
  ms = time_n4sid(dat, n, s, repetitions);
  [a, b, c, d] = ssdata(sys);
  x0 = initial_state(a, b, c, d, uv, yv);
  sim_fit = fit_percent(yv, simulate(a, b, c, d, uv, x0));
  k = info.K;
  % One-step predictor x+ = (A - K C) x + (B - K D) u + K y, yhat = C x + D u, from the same x0.
  yp = simulate(a - k * c, [b - k * d, k], c, [d, zeros(rows(c), columns(k))], [uv, yv], x0);
  pred_fit = fit_percent(yv, yp);
end

function [ms, cpu_ms] = time_n4sid(dat, n, s, repetitions)
  % Wall time (tic/toc) and process CPU time (cputime), medians; on a loaded machine the CPU time is the
  % figure to compare with Google Benchmark's CPU column.
  t = zeros(repetitions, 1);
  c = zeros(repetitions, 1);
  for i = 1:repetitions
    c0 = cputime();
    tic;
    sys = n4sid(dat, n, 's', s, 'alg', 'C');
    t(i) = toc;
    c(i) = cputime() - c0;
  end
  ms = 1e3 * median(t);
  cpu_ms = 1e3 * median(c);
end

function y = simulate(a, b, c, d, u, x0)
  x = x0;
  y = zeros(rows(u), rows(c));
  for k = 1:rows(u)
    y(k, :) = (c * x + d * u(k, :)')';
    x = a * x + b * u(k, :)';
  end
end

% Least-squares x0 of y_k = C A^k x0 + (response from x0 = 0), as ctrlkit's estimate_initial_state.
function x0 = initial_state(a, b, c, d, u, y)
  n = rows(a);
  e = y - simulate(a, b, c, d, u, zeros(n, 1));
  p = rows(c);
  o = zeros(rows(u) * p, n);
  cak = c;
  for k = 1:rows(u)
    o((k - 1) * p + 1:k * p, :) = cak;
    cak = cak * a;
  end
  x0 = o \ reshape(e', [], 1);
end

function f = fit_percent(y, yhat)
  f = 100 * (1 - sqrt(sum((y - yhat) .^ 2)) ./ sqrt(sum((y - mean(y)) .^ 2)));
end

function s = fmt(v)
  s = strjoin(arrayfun(@(x) sprintf('%.1f', x), v, 'UniformOutput', false), ' / ');
end

function [u, y] = synthetic(m, p, n, samples)
  rand('seed', 12345);
  a = zeros(n);
  for i = 1:2:n - 1
    r = 0.6 + 0.3 * (i - 1) / n;
    th = 0.3 + 0.5 * (i - 1);
    a(i:i + 1, i:i + 1) = r * [cos(th), sin(th); -sin(th), cos(th)];
  end
  if mod(n, 2)
    a(n, n) = 0.5;
  end
  b = 2 * rand(n, m) - 1;
  c = 2 * rand(p, n) - 1;
  u = 2 * rand(samples, m) - 1;
  y = simulate(a, b, c, zeros(p, m), u, zeros(n, 1));
  y = y + 0.05 * sqrt(3) * sqrt(mean(y .^ 2)) .* (2 * rand(samples, p) - 1);
end

function t = now_utc()
  t = datenum([1970 1 1 0 0 0]) + time() / 86400;
end
