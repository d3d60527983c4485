function test_gateway(cases, figures)
  % test_gateway(CASES, FIGURES): the MEX gateway against the Python API, bit for bit, on the
  % cases of CASES.json / CASES.f64 (written by matlab/tests/make_cases.py), the closed-loop
  % runs those of the two examples (examples/matlab/, their figures drawn into the folder
  % FIGURES; "" or left out: not drawn) with the numbers they print, then bad inputs, which must
  % end in a MATLAB error with an xjoint:* identifier, never a crash. CASES "" tries the bad
  % inputs only (the gateway built with the sanitizers, `make test-matlab`). Exits with status
  % 1 on a failure (run by `make test-matlab`).
  global compared failures
  compared = 0;
  failures = {};
  if isempty(cases)
    bad_inputs();
    finish();
    return
  end
  if nargin < 2
    figures = "";
  end
  fig8 = [];
  data = jsondecode(fileread([cases ".json"]));
  fid = fopen([cases ".f64"], "r", "ieee-le");
  blob = fread(fid, Inf, "double");
  fclose(fid);
  list = data.cases;
  if ~iscell(list)
    list = num2cell(list);
  end
  for k = 1:numel(list)
    c = list{k};
    switch c.op
      case "evaluate"
        r = preset(c.robot);
        e = r.evaluate(H(c.alpha), H(c.alpha_dot));
        same(c, "ee", e.ee, H(c.ee));
        same(c, "J", e.J, H(c.J));
        same(c, "Z", e.Z, H(c.Z));
        same(c, "M", e.M, H(c.M));
        same(c, "d", e.d, H(c.d));
      case "forward_dynamics"
        r = preset(c.robot);
        same(c, "alpha_ddot", r.forward_dynamics(H(c.alpha), H(c.alpha_dot), H(c.tensions), H(c.f_ext)), H(c.alpha_ddot));
      case "rest_pose"
        same(c, "alpha", preset(c.robot).rest_pose(), H(c.alpha));
      case "equilibrium"
        r = preset(c.robot);
        target = structfun(@H, c.target, "UniformOutput", false);
        eq = r.equilibrium(target, "f_min", 10, "f_ext", H(c.f_ext));
        same(c, "alpha", eq.alpha, H(c.alpha));
        same(c, "tensions", eq.tensions, H(c.tensions));
        same(c, "min_cable", eq.min_cable, c.min_cable);
        same(c, "residual", eq.residual, H(c.residual));
      case "distribute_tensions"
        d = xjoint.distribute_tensions(H(c.A), H(c.gamma), "lower", H(c.lower), "upper", H(c.upper), "method", c.method);
        same(c, "tensions", d.tensions, H(c.tensions));
        same(c, "lambda", d.lambda, H(c.lam));
      case "step"
        r = preset(c.robot);
        ctrl = xjoint.Controller(r, settings(c));
        steps = c.steps;
        if ~iscell(steps)
          steps = num2cell(steps);
        end
        for s = 1:numel(steps)
          p = steps{s};
          f = ctrl.step(H(p.alpha), H(p.alpha_dot), H(p.q), H(p.q_dot), H(p.q_ddot), "f_ext", H(p.f_ext), "dt", 1e-3);
          same(c, sprintf("tensions of step %d", s), f, H(p.tensions));
        end
        same(c, "state", ctrl.state, H(c.state));
      case "linearize"
        r = preset(c.robot);
        ctrl = xjoint.Controller(r, settings(c));
        eq = r.equilibrium(structfun(@H, c.target, "UniformOutput", false), "f_ext", H(c.f_ext));
        A = ctrl.linearize(r, eq);
        same(c, "A", A, H(c.A));
        if ~isempty(c.A_closed.hex)
          same(c, "A (closed form)", ctrl.linearize(r, eq, "closed_form", true), H(c.A_closed));
        end
        % the poles: eig (LAPACK) against numpy's eigvals, to rounding
        p = sort(real(eig(A)));
        want = H(c.poles_real);
        if max(abs(p - want)) > 1e-7 * max(1, max(abs(want)))
          failures{end + 1} = sprintf("%s %s: poles differ by %.3g", c.op, c.words.kind, max(abs(p - want)));
        end
      case "stability_map"
        r = preset(c.robot);
        ctrl = xjoint.Controller(r, settings(c));
        axes = c.axes;
        if ~iscell(axes)
          axes = num2cell(axes);
        end
        m = xjoint.stability_map(r, ctrl, cellfun(@H, axes, "UniformOutput", false), "threads", 1);
        same(c, "max_real", m.max_real, H(c.max_real));
        same(c, "feasible", double(m.feasible), H(c.feasible));
        same(c, "det_jc", m.det_jc, H(c.det_jc));
        same(c, "status", m.status, H(c.status));
        same(c, "alpha", m.alpha, H(c.alpha));
      case "simulate"
        % the runs of examples/matlab/seed001_fig8.m against xjoint.simulate's
        if isempty(fig8)
          [fig8, fig8_numbers] = seed001_fig8(figures);
        end
        key = strrep(c.words.kind, "-", "_");
        run = fig8.(key);
        for name = {"t", "alpha", "tensions", "ee", "f_ext", "q_d"}
          same(c, name{1}, run.(name{1}), S(blob, c.(name{1})));
        end
        same(c, "stopped_at", run.stopped_at, H(c.stopped_at));
        mine = fig8_numbers.(key);
        py = c.summary;
        printf("seed 001 Fig. 8, %-8s            Octave (MEX)          Python\n", c.words.kind);
        printf("  %-30s %-21.12g %-21.12g\n", "first saturation t [s]", mine.t_saturation, num(py.t_saturation));
        printf("  %-30s %-21.12g %-21.12g\n", "alpha_1 there [deg]", mine.alpha_deg(1), num(py.alpha1_deg));
        printf("  %-30s %-21.12g %-21.12g\n", "alpha_2 there [deg]", mine.alpha_deg(2), num(py.alpha2_deg));
        printf("  %-30s %-21.12g %-21.12g\n", "largest tension [N]", mine.max_tension, py.max_tension);
        close_to(c, "summary", [mine.t_saturation, mine.alpha_deg, mine.max_tension], ...
                 [num(py.t_saturation), num(py.alpha1_deg), num(py.alpha2_deg), py.max_tension]);
      case "fig11"
        [run, mine] = seed000_fig11(figures);
        for name = {"t", "alpha", "alpha_measured", "tensions", "ee", "f_ext", "f_measured", "q_d"}
          same(c, name{1}, run.(name{1}), S(blob, c.(name{1})));
        end
        same(c, "lambda", run.lambda, S(blob, c.lam));
        same(c, "in_contact", double(run.in_contact), S(blob, c.in_contact));
        py = c.summary;
        keys = {"err_y_mean_mm", "tracking error of y, mean [mm]"; "err_y_max_mm", "tracking error of y, max [mm]";
                "wall_median", "wall force x, median [N]"; "wall_min", "wall force x, lowest [N]";
                "wall_max", "wall force x, highest [N]"; "wall_share", "share of the run in contact [%]";
                "t_contact", "first contact [s]"; "contact_s", "in contact [s]";
                "wall_force", "wall force at the pauses [N]"; "f_low", "lowest tension [N]";
                "f_high", "highest tension [N]"; "x_end", "end x [m]"; "y_end", "end y [m]"};
        printf("seed 000 Fig. 11                      Octave (MEX)          Python\n");
        for j = 1:size(keys, 1)
          printf("  %-35s %-21.12g %-21.12g\n", keys{j, 2}, mine.(keys{j, 1}), py.(keys{j, 1}));
          close_to(c, keys{j, 1}, mine.(keys{j, 1}), py.(keys{j, 1}));
        end
      otherwise
        failures{end + 1} = sprintf("unknown case op %s", c.op);
    end
  end
  printf("test_gateway: %d cases, %d values compared bit for bit with the Python API\n", numel(list), compared);
  bad_inputs();
  finish();
end

function finish()
  global failures
  if ~isempty(failures)
    printf("FAIL: %s\n", failures{:});
    printf("test_gateway: %d failure(s)\n", numel(failures));
    exit(1);
  end
  printf("test_gateway: all passed\n");
end

function r = preset(name)
  % One robot per preset for the whole run (they are immutable).
  persistent cache
  if isempty(cache)
    cache = struct();
  end
  key = strrep(name, "-", "_");
  key = ["p_" key];
  if ~isfield(cache, key)
    cache.(key) = xjoint.Robot(name);
  end
  r = cache.(key);
end

function s = settings(c)
  s = c.words;
  if isfield(c, "numbers")
    names = fieldnames(c.numbers);
    for k = 1:numel(names)
      s.(names{k}) = H(c.numbers.(names{k}));
    end
  end
end

function v = H(a)
  % The values of a case (hex of their bits, row-major, with their shape) in MATLAB's layout.
  if isnumeric(a)
    v = a;
    return
  end
  if isempty(a.hex)
    v = zeros(0, 1);
    return
  end
  v = hex2num(char(a.hex));
  shape = a.shape(:)';
  if numel(shape) == 1
    v = v(:);
  elseif numel(shape) == 2
    v = reshape(v, shape(2), shape(1))';
  else
    v = permute(reshape(v, fliplr(shape)), numel(shape):-1:1);
  end
end

function v = S(blob, a)
  % A series of the binary file: rows x width, row-major there.
  shape = a.shape(:)';
  v = reshape(blob(a.offset + 1 : a.offset + prod(shape)), shape(2), shape(1))';
end

function same(c, what, got, want)
  % Bit for bit (NaN equal to NaN), counting the values compared.
  global compared failures
  label = sprintf("%s %s %s", c.op, field_or(c, "robot", ""), what);
  if isfield(c, "words") && isfield(c.words, "kind")
    label = sprintf("%s %s: %s", c.op, c.words.kind, what);
  end
  if isvector(got) && isvector(want) && numel(got) == numel(want)
    got = got(:);
    want = want(:);
  end
  if ~isequal(size(got), size(want))
    failures{end + 1} = sprintf("%s: size %s, expected %s", label, mat2str(size(got)), mat2str(size(want)));
    return
  end
  g = double(got(:));
  w = double(want(:));
  equal = (typecast(g, "uint64") == typecast(w, "uint64")) | (isnan(g) & isnan(w));
  compared = compared + numel(g);
  if ~all(equal)
    k = find(~equal, 1);
    failures{end + 1} = sprintf("%s: %d of %d values differ (first at %d: %.17g, expected %.17g)", label, ...
                                sum(~equal), numel(g), k, g(k), w(k));
  end
end

function close_to(c, what, got, want)
  % The printed numbers, computed from the bit-for-bit runs by Octave's mean and median and by
  % numpy's (whose sums are pairwise) and read back from decimal JSON: equal to 1e-12 relative.
  global failures
  bad = ~((isnan(got) & isnan(want)) | abs(got - want) <= 1e-12 * max(1, abs(want)));
  if any(bad)
    failures{end + 1} = sprintf("%s %s: %s, Python %s", c.op, what, mat2str(got, 17), mat2str(want, 17));
  end
end

function v = num(x)
  % A number of the JSON, null (NaN in Python) as NaN.
  if isempty(x)
    v = NaN;
  else
    v = x;
  end
end

function v = field_or(s, name, fallback)
  if isfield(s, name)
    v = s.(name);
  else
    v = fallback;
  end
end

function bad_inputs()
  % Each call must raise a MATLAB error with the expected identifier (the gateway and the C ABI
  % check every argument): printed with its message.
  global failures
  r = xjoint.Robot("4j3c-force");
  c = xjoint.Controller(r, struct("kind", "pctc", "outputs", "xy", "omega", 12));
  z4 = zeros(4, 1);
  z2 = zeros(2, 1);
  freed = xjoint.Robot("2j2c");
  h = freed.h;
  delete(freed);
  not_toml = [tempname() ".toml"];
  fid = fopen(not_toml, "w");
  fprintf(fid, "this is [not TOML\n");
  fclose(fid);
  fc = xjoint.Controller(r, struct("kind", "pctc", "outputs", "xy"));
  hc = fc.h;
  delete(fc);
  cases = {
    "an unknown preset", "xjoint:input", @() xjoint.Robot("no-such-robot")
    "a missing file", "xjoint:input", @() xjoint.Robot("/no/such/robot.toml")
    "a missing scenario file", "xjoint:input", @() xjoint.Controller.from_scenario("/no/such/scenario.toml")
    "a robot file with a wrong field", "xjoint:input", @() xjoint_mex("robot_toml", "[geometry]\nno_such_field = 1")
    "alpha of the wrong size", "xjoint:input", @() r.evaluate(zeros(3, 1))
    "alpha with NaN", "xjoint:input", @() r.evaluate([0; NaN; 0; 0])
    "alpha with Inf in the step", "xjoint:input", @() c.step([0; 0; Inf; 0], z4, [0; 0.3], z2, z2)
    "alpha as text", "xjoint:input", @() r.evaluate("abcd")
    "complex alpha", "xjoint:input", @() r.evaluate(1i * ones(4, 1))
    "int32 alpha", "xjoint:input", @() r.evaluate(int32([0; 0; 0; 0]))
    "a reference of the wrong size", "xjoint:input", @() c.step(z4, z4, [0; 0.3; 0], zeros(3, 1), zeros(3, 1))
    "dt = 0", "xjoint:input", @() c.step(z4, z4, [0; 0.3], z2, z2, "dt", 0)
    "dt = NaN", "xjoint:input", @() c.step(z4, z4, [0; 0.3], z2, z2, "dt", NaN)
    "a state of the wrong size", "xjoint:input", @() xjoint_mex("set_state", c.h, zeros(3, 1))
    "a freed robot handle", "xjoint:handle", @() xjoint_mex("evaluate", h, z4, z4)
    "a freed controller handle", "xjoint:handle", @() xjoint_mex("step", hc, z4, z4, [0; 0.3], z2, z2, [], [], 1e-3)
    "a robot handle given as a controller", "xjoint:handle", @() xjoint_mex("step", r.h, z4, z4, [0; 0.3], z2, z2, [], [], 1e-3)
    "a handle that was never made", "xjoint:handle", @() xjoint_mex("evaluate", uint64(12345678), z4, z4)
    "a deleted object", "xjoint:handle", @() xjoint_mex("robot_free", uint64(0))
    "a double as a handle", "xjoint:input", @() xjoint_mex("evaluate", 3.0, z4, z4)
    "diagnostics before a step", "xjoint:state", @() xjoint.Controller(r, struct("kind", "pctc")).diagnostics()
    "an unreachable equilibrium", "xjoint:numerical", @() r.equilibrium(struct("x", -0.5, "y", 0.1))
    "an unknown equilibrium target", "xjoint:input", @() r.equilibrium(struct("x", -0.2, "z", 0.25))
    "a joint target numbered from 0", "xjoint:input", @() r.equilibrium(struct("x", -0.2, "alpha0", 0.1))
    "too few equilibrium targets", "xjoint:input", @() r.equilibrium(struct("x", -0.2))
    "infeasible tensions", "xjoint:infeasible", @() xjoint.distribute_tensions([1 -1 0; 0 1 -1], [0.5; -0.2], "upper", 10.3)
    "an unknown controller kind", "xjoint:input", @() xjoint.Controller(r, struct("kind", "pid"))
    "an unknown controller setting", "xjoint:input", @() xjoint.Controller(r, struct("kind", "pctc", "omgea", 3))
    "a controller setting with NaN", "xjoint:input", @() xjoint.Controller(r, struct("kind", "pctc", "omega", NaN))
    "an unknown simulate option", "xjoint:input", @() xjoint_mex("simulate", r.h, c.h, uint64(1), z4, struct("durtion", 1))
    "an unknown integrator", "xjoint:input", @() sim_with(r, c, struct("integrator", "euler"))
    "a negative duration", "xjoint:input", @() sim_with(r, c, struct("duration", -1))
    "zero substeps", "xjoint:input", @() sim_with(r, c, struct("substeps", 0))
    "a wall without position", "xjoint:input", @() sim_with(r, c, struct("wall", struct("stiffness", 1e5)))
    "a stability map of the wrong axes", "xjoint:input", @() xjoint.stability_map(r, c, {linspace(-1, 1, 3)})
    "a stability map with NaN", "xjoint:input", @() xjoint.stability_map(r, c, {[0 NaN], [0 1]})
    "an unknown command", "xjoint:input", @() xjoint_mex("no_such_command")
    "no command", "xjoint:input", @() xjoint_mex()
    "a missing argument", "xjoint:input", @() xjoint_mex("evaluate", r.h)
    "a robot file that is not TOML", "xjoint:input", @() xjoint.Robot(not_toml)
    "sparse alpha", "xjoint:input", @() r.evaluate(sparse([0; 0; 0; 0]))
    "a tension with NaN", "xjoint:input", @() r.forward_dynamics(z4, z4, [20; NaN; 20])
    "a negative tension", "xjoint:input", @() r.forward_dynamics(z4, z4, [20; -1; 20])
    "an f_ext of 4 values", "xjoint:input", @() r.forward_dynamics(z4, z4, [20; 20; 20], [1; 2; 3; 4])
    "an equilibrium target kind NaN", "xjoint:input", @() xjoint_mex("equilibrium", r.h, [NaN; 1], [0; 0], [-0.2; 0.25], 10)
    "a stability map of 10^8 points", "xjoint:input", @() xjoint.stability_map(r, c, {zeros(1, 10^4), zeros(1, 10^4)})
    "a trajectory of the wrong size", "xjoint:input", @() xjoint.simulate(r, c, xjoint.Trajectory(0.3), zeros(4, 1))
    "a 3-value reference in the trajectory", "xjoint:input", @() xjoint.Trajectory([0; 0.3]).move_to([0; 0.3; 1], 1)
    "a negative move duration", "xjoint:input", @() xjoint.Trajectory([0; 0.3]).move_to([0; 0.2], -1)
  };
  printf("bad inputs (each a MATLAB error, none a crash):\n");
  for k = 1:size(cases, 1)
    try
      cases{k, 3}();
      failures{end + 1} = sprintf("bad input '%s': no error", cases{k, 1});
    catch err
      printf("  %-40s %-18s %s\n", cases{k, 1}, err.identifier, strrep(err.message, "\n", " "));
      if ~strcmp(err.identifier, cases{k, 2})
        failures{end + 1} = sprintf("bad input '%s': identifier '%s', expected '%s' (%s)", cases{k, 1}, err.identifier, ...
                                    cases{k, 2}, err.message);
      end
    end
  end
  % the indices in the messages count from 1, as MATLAB does
  said = {"alpha with NaN", "alpha(2): must be finite"; "a negative tension", "tensions(2): a cable can only pull";
          "infeasible tensions", "cable 1 needs"};
  for k = 1:size(said, 1)
    try
      cases{strcmp(cases(:, 1), said{k, 1}), 3}();
    catch err
      if isempty(strfind(err.message, said{k, 2}))
        failures{end + 1} = sprintf("bad input '%s': the message '%s' does not say '%s'", said{k, 1}, err.message, said{k, 2});
      end
    end
  end
  printf("bad inputs: %d cases tried\n", size(cases, 1));
  delete(not_toml);
end

function run = sim_with(r, c, options)
  t = xjoint.Trajectory([0; 0.3]);
  run = xjoint.simulate(r, c, t, zeros(4, 1), options);
end
