function map = stability_map(robot, controller, axes, varargin)
  % map = xjoint.stability_map(robot, controller, axes, "f_min", 10, "threads", 0,
  % "closed_form", true, "structural_zeros", 0): the stability of a motion controller
  % (task-ctc, pctc, admittance) over a grid of reduced angles alpha_R [rad] (seed 001 Figs. 9,
  % 10, 14, 15): axes a cell array of vectors, one per metamodule. At each point the
  % equilibrium with minimum tension f_min [N], then the largest real part of the closed-loop
  % poles (closed-form linearisation for task-ctc and pctc, else central differences), in
  % parallel over the rows (threads 0: every core).
  %
  % map.max_real(i, j, ...) is the point (axes{1}(i), axes{2}(j), ...) (NaN where not
  % feasible); map.feasible (logical), map.det_jc, map.status (0 ok, 1 no equilibrium,
  % 2 singular coordinates, 3 controller cannot hold, 4 numerical failure) of the same shape;
  % map.alpha(i, j, ..., k) the equilibrium's joint k.
  % See also xjoint.Controller.linearize.
  if ~iscell(axes)
    axes = {axes};
  end
  o = xjoint.Robot.options(varargin, struct('f_min', 10, 'threads', 0, 'closed_form', true, 'structural_zeros', 0), ...
                           'stability_map');
  map = xjoint_mex('stability_map', robot.h, controller.h, axes, o.f_min, o.threads, double(o.closed_form), ...
                   o.structural_zeros);
end
