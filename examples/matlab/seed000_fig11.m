function [run, numbers] = seed000_fig11(outdir)
  % [run, numbers] = seed000_fig11(OUTDIR): seed 000 §V-B, Fig. 11 through the MEX gateway: the 4J3C robot
  % with its force sensor, the contact supervisor (PCTC to the wall, PHFMC at 3 N moving along
  % it, PCTC to leave), 1 kHz, a wall at x = -0.22 m, 19-bit joint encoders, 30 Hz Butterworth
  % filters. The robot and the controller come from examples/seed000-fig11-phfmc-wall.toml; its
  % other tables (start, route, wall, plant, sensors) are written here with the same values, so
  % the run is `xjoint simulate`'s, bit for bit (matlab/tests/test_gateway.m checks it).
  % Draws the figure (into OUTDIR/seed000_fig11.png when OUTDIR is given; "" draws nothing)
  % and prints the numbers the report gives for this run (the tracking error of y along the
  % wall, the wall force while in contact) with those of examples/c/fig11_loop.c; NUMBERS holds
  % them (err_y_mean_mm, err_y_max_mm, wall_median, wall_min, wall_max [N], wall_share [%],
  % t_contact [s], contact_s [s], wall_force (mean at the pauses) [N], f_low, f_high [N], x_end, y_end [m]).
  here = fileparts(mfilename('fullpath'));
  [c, r] = xjoint.Controller.from_scenario(fullfile(here, '..', 'seed000-fig11-phfmc-wall.toml'));
  eq = r.equilibrium(struct('x', -0.19, 'y', 0.34), 'f_min', 10);
  ee0 = r.end_effector(eq.alpha);
  route = xjoint.Trajectory(ee0(1:2));
  route.move_to([-0.23; 0.34], 1.0);   % the [trajectory] moves of the scenario file
  route.pause(1.0);
  route.move_to([-0.23; 0.29], 3.0);
  route.pause(1.0);
  route.move_to([-0.23; 0.34], 3.0);
  route.pause(1.0);
  route.move_to([-0.19; 0.34], 1.0);
  sensors = struct('joints', 'encoders', 'joint_resolution', 2 * pi / 2^19, 'velocity_filter_hz', 30, ...
                   'force_noise', 0.05, 'force_filter_hz', 30, 'seed', 11);
  wall = struct('position', -0.22, 'normal_sign', 1, 'stiffness', 1e5, 'damping', 200, 'friction', 0.1);
  run = xjoint.simulate(r, c, route, eq.alpha, struct('duration', 12, 'f_max', 92.3, 'wall', wall, 'sensors', sensors));

  % the numbers: the tracking error of y, the wall force, contact, the tensions, the end
  err_y = abs(run.ee(:, 2) - run.q_d(:, 2));
  touching = run.f_ext(:, 1) ~= 0;
  fx = run.f_ext(touching, 1);
  contact = find(run.in_contact);
  pauses = (run.t >= 5.5 & run.t < 6.0) | (run.t >= 9.5 & run.t < 10.0);
  numbers = struct('err_y_mean_mm', 1e3 * mean(err_y), 'err_y_max_mm', 1e3 * max(err_y), 'wall_median', median(fx), ...
                   'wall_min', min(fx), 'wall_max', max(fx), 'wall_share', 100 * mean(touching), ...
                   't_contact', run.t(contact(1)), 'contact_s', numel(contact) * 1e-3, 'wall_force', mean(run.f_ext(pauses, 1)), ...
                   'f_low', min(run.tensions(:)), 'f_high', max(run.tensions(:)), 'x_end', run.ee(end, 1), 'y_end', run.ee(end, 2));
  fprintf('seed 000 Fig. 11 (Octave / MATLAB): tracking error of y: mean %.2f mm, max %.2f mm; ', ...
          numbers.err_y_mean_mm, numbers.err_y_max_mm);
  fprintf('wall force x: median %.2f N, range [%.2f, %.2f] N over %.0f %% of the run (desired 3 N)\n', ...
          numbers.wall_median, numbers.wall_min, numbers.wall_max, numbers.wall_share);
  fprintf('  contact from t = %.3f s for %.3f s, mean wall force at the pauses %.3f N, tensions in [%.2f, %.2f] N, end at (%.4f, %.4f) m\n', ...
          numbers.t_contact, numbers.contact_s, numbers.wall_force, numbers.f_low, numbers.f_high, numbers.x_end, numbers.y_end);
  if nargin < 1 || ~isempty(outdir)
    f = figure('visible', ternary(nargin < 1, 'on', 'off'));
    subplot(3, 1, 1);
    plot(run.t, run.ee(:, 1:2), run.t, run.q_d, '--');
    ylabel('x, y [m]');
    legend('x', 'y', 'x_d', 'y_d');
    title('seed 000 Fig. 11: PHFMC on a wall (contact supervisor)');
    subplot(3, 1, 2);
    plot(run.t, run.f_ext(:, 1), run.t, run.f_measured(:, 1));
    ylabel('f_x [N]');
    legend('on the wall', 'measured');
    subplot(3, 1, 3);
    plot(run.t, run.tensions);
    ylabel('tensions [N]');
    xlabel('t [s]');
    if nargin >= 1
      print(f, fullfile(outdir, 'seed000_fig11.png'), png_device());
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
