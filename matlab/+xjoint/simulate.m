function run = simulate(robot, controller, trajectory, alpha0, options)
  % run = xjoint.simulate(robot, controller, trajectory, alpha0, options): the closed loop
  % of controller on the plant robot following trajectory from alpha0 [rad] at rest, in the
  % core (as xjoint.simulate in Python and `xjoint simulate`).
  %
  % options (a struct, every field optional): duration [s] (1), control_period [s] (1e-3),
  % substeps (10), integrator ("rk4", "semi-implicit-euler"), cables ("rigid", "elastic",
  % "elastic-constant"), motor_friction (false), f_max [N] (0: no actuator limit),
  % wall = struct("position", x, "normal_sign", 1, "stiffness", 1e5, "damping", 100,
  % "friction", 0), user_force [f_x; f_y] [N], force_reference (default: the controller's
  % f_desired), max_saturated_time [s] (0: never stop), sensors = struct("joints", "exact" |
  % "encoders" | "motor-encoders", "joint_resolution", rad, "motor_resolution", rad,
  % "velocity_filter_hz", Hz, "force_noise", N, "force_filter_hz", Hz, "seed", k,
  % "estimator_elastic", false). The sensors estimate with the controller's own model.
  %
  % run: a struct of arrays, one row per control period: t, alpha, alpha_dot (true),
  % alpha_measured, alpha_dot_measured (what the controller was given), ee [x y gamma], q_d,
  % tensions (the motor commands), cable_tensions, theta, elongation, f_ext (the true force on
  % the end effector), f_measured, lambda, min_cable (from 1; 0: none), w, gamma, and the
  % logical saturated, clamped, in_contact; stopped_at [s] (NaN if it ran to the end) and
  % stopped_reason. The controller's state is advanced by the run.
  % See also xjoint.Controller, xjoint.Trajectory.
  if nargin < 5
    options = struct();
  end
  if ~isa(robot, 'xjoint.Robot') || ~isa(controller, 'xjoint.Controller') || ~isa(trajectory, 'xjoint.Trajectory')
    error('xjoint:input', 'simulate: expected (xjoint.Robot, xjoint.Controller, xjoint.Trajectory, alpha0, options)');
  end
  run = xjoint_mex('simulate', robot.h, controller.h, trajectory.h, alpha0, chars(options));
end

function s = chars(s)
  % MATLAB's string scalars ("rk4") as char vectors, the texts the gateway reads, in nested structs too.
  if ~isstruct(s)
    return
  end
  names = fieldnames(s);
  for k = 1:numel(names)
    v = s.(names{k});
    if isstring(v) && isscalar(v)
      s.(names{k}) = char(v);
    elseif isstruct(v) && isscalar(v)
      s.(names{k}) = chars(v);
    end
  end
end
