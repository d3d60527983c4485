function per_step = test_step_time(steps)
  % per_step = test_step_time(STEPS): the time of one PCTC step of the 4J3C robot called from
  % Octave / MATLAB (a loop of STEPS calls of Controller.step, and of xjoint_mex directly), in
  % microseconds; printed, never asserted (the machine's load sets it). The same loop from
  % Python: matlab/tests/step_time.py; from C: examples/c/rt_latency.c (make bench-c).
  r = xjoint.Robot('4j3c-force');
  eq = r.equilibrium(struct('x', -0.19, 'y', 0.34));
  c = xjoint.Controller(r, struct('kind', 'pctc', 'outputs', 'xy', 'omega', 12, 'f_min', 10, 'f_max', 92.3));
  a = eq.alpha;
  ad = zeros(4, 1);
  q = [-0.19; 0.34];
  z = zeros(2, 1);
  f = c.step(a, ad, q, z, z);            % warm up
  h = c.h;
  tic;
  for k = 1:steps
    f = xjoint_mex('step', h, a, ad, q, z, z, [], [], 1e-3);
  end
  direct = toc / steps * 1e6;
  tic;
  for k = 1:steps
    f = c.step(a, ad, q, z, z);
  end
  method = toc / steps * 1e6;
  fprintf('one PCTC step of the 4J3C from Octave (%d steps): %.2f us through xjoint_mex, %.2f us through Controller.step\n', ...
         steps, direct, method);
  per_step = [direct, method];
end
