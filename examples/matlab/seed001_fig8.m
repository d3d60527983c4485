function [runs, numbers] = seed001_fig8(outdir)
  % [runs, numbers] = seed001_fig8(OUTDIR): seed 001 §3.3.1, Fig. 8 through the MEX gateway: the 2J2C
  % robot (degenerate, no gravity) controlling q = x from the straight pose towards the x of
  % alpha = [60, 60] deg in 6 s (cycloidal), 1 kHz, a 10 kHz RK4 plant, tensions in [10, 140] N:
  % the task-space CTC diverges past its stability limit, the PCTC does not
  % (examples/seed001-fig8-2j2c.toml, its two variants). Draws the figure (into
  % OUTDIR/seed001_fig8.png when OUTDIR is given; "" draws nothing) and prints where the CTC
  % first saturates (the report's Fig. 8 finding; the paper reads [47.2, 47.1] deg). NUMBERS.task_ctc
  % and NUMBERS.pctc: t_saturation [s], alpha_deg (1 x 2) (NaN: never saturates), max_tension [N].
  r = xjoint.Robot('2j2c');
  start = r.end_effector([0; 0]);
  goal = r.end_effector([60; 60] * (pi / 180));
  runs = struct();
  numbers = struct();
  for law = {'task-ctc', 'pctc'}
    c = xjoint.Controller(r, struct('kind', law{1}, 'outputs', 'x', 'omega', 10, 'f_min', 10, 'f_max', 140));
    route = xjoint.Trajectory(start(1));
    route.move_to(goal(1), 6.0);
    run = xjoint.simulate(r, c, route, [0; 0], struct('duration', 8, 'f_max', 140));
    runs.(strrep(law{1}, '-', '_')) = run;
    k = find(run.saturated, 1);
    if isempty(k)
      numbers.(strrep(law{1}, '-', '_')) = struct('t_saturation', NaN, 'alpha_deg', [NaN NaN], 'max_tension', max(run.tensions(:)));
    else
      numbers.(strrep(law{1}, '-', '_')) = struct('t_saturation', run.t(k), 'alpha_deg', run.alpha(k, :) * 180 / pi, ...
                                                  'max_tension', max(run.tensions(:)));
    end
    if isempty(k)
      fprintf('seed 001 Fig. 8 (Octave / MATLAB), %s: never saturates; largest tension %.2f N, final x error %.3g mm\n', ...
             law{1}, max(run.tensions(:)), 1e3 * abs(run.ee(end, 1) - run.q_d(end, 1)));
    else
      fprintf('seed 001 Fig. 8 (Octave / MATLAB), %s: first saturation at t = %.3f s, alpha = [%.2f, %.2f] deg\n', ...
             law{1}, run.t(k), run.alpha(k, 1) * 180 / pi, run.alpha(k, 2) * 180 / pi);
    end
  end
  if nargin < 1 || ~isempty(outdir)
    f = figure('visible', ternary(nargin < 1, 'on', 'off'));
    names = {'task_ctc', 'CTC'; 'pctc', 'PCTC'};
    for k = 1:2
      run = runs.(names{k, 1});
      subplot(2, 2, k);
      plot(run.t, run.ee(:, 1), run.t, run.q_d(:, 1), '--');
      title(['seed 001 Fig. 8: ' names{k, 2}]);
      ylabel('x [m]');
      subplot(2, 2, k + 2);
      plot(run.t, run.tensions);
      ylabel('tensions [N]');
      xlabel('t [s]');
    end
    if nargin >= 1
      print(f, fullfile(outdir, 'seed001_fig8.png'), png_device());
      close(f);
    end
  end
end

function d = png_device()
  % PNG through the toolkit: Octave's gnuplot toolkit writes it with cairo (no ghostscript).
  d = '-dpng';
  if exist('OCTAVE_VERSION', 'builtin') && strcmp(graphics_toolkit(), 'gnuplot')
    d = '-dpngcairo';
  end
end

function v = ternary(c, a, b)
  if c
    v = a;
  else
    v = b;
  end
end
