function test_no_alloc(steps)
  % test_no_alloc(STEPS): after set-up, STEPS control periods through xjoint_mex (the PCTC and
  % the contact supervisor of the 4J3C, with a force measurement) make no heap allocation in
  % the C ABI: the gateway's allocation counter (the C allocator's entry points wrapped at link
  % time, see matlab/xjoint_mex.c) does not move. A constructor must move it (the counter
  % counts). Exits with status 1 on a failure (run by `make test-matlab`).
  r = xjoint.Robot('4j3c-force');
  eq = r.equilibrium(struct('x', -0.19, 'y', 0.34));
  laws = {struct('kind', 'pctc', 'outputs', 'xy', 'omega', 12, 'f_min', 10, 'f_max', 92.3), ...
          struct('kind', 'contact-supervisor', 'outputs', 'xy', 'force_outputs', 'x', 'omega', 12, 'kp_force', 0.1, ...
                 'ki_force', 10, 'f_desired', 3, 'f_min', 10, 'f_max', 92.3)};
  ok = true;
  before = xjoint_mex('allocations');
  other = xjoint.Robot('2j2c');
  if xjoint_mex('allocations') <= before
    printf('FAIL: building a robot made no counted allocation (the counter does not count)\n');
    ok = false;
  end
  delete(other);
  for k = 1:numel(laws)
    c = xjoint.Controller(r, laws{k});
    h = c.h;
    a = eq.alpha;
    ad = zeros(4, 1);
    q = [-0.19; 0.34];
    z = zeros(2, 1);
    fe = [2.5; 0];
    f = xjoint_mex('step', h, a, ad, q, z, z, fe, [], 1e-3);   % set-up: the first step
    d = c.diagnostics();
    before = xjoint_mex('allocations');
    for s = 1:steps
      a(1) = eq.alpha(1) + 1e-4 * sin(s);
      f = xjoint_mex('step', h, a, ad, q, z, z, fe, [], 1e-3);
      f = c.step(a, ad, q, z, z, 'f_ext', fe);
    end
    made = xjoint_mex('allocations') - before;
    printf('test_no_alloc: %s, %d steps after set-up: %d allocations in the C ABI\n', laws{k}.kind, 2 * steps, made);
    if made ~= 0
      ok = false;
    end
  end
  if ~ok
    printf('test_no_alloc: FAILED\n');
    exit(1);
  end
  printf('test_no_alloc: passed\n');
end
