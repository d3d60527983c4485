function d = distribute_tensions(A, gamma, varargin)
  % d = xjoint.distribute_tensions(A, gamma, "lower", 10, "upper", [], "saturate", false,
  % "method", "auto"): the tensions f with A f = gamma and lower <= f (<= upper) of least
  % norm (seed 000 Eq. 11, seed 001 Eq. 5). A is PZ (or Z for a fully actuated robot),
  % rows x n_cables; lower and upper [N] a scalar or one per cable. "method": "closed-form"
  % (one degree of redundancy: f = A^+ gamma + lambda n_A), "qp" (any redundancy), "auto"
  % (the closed form when it applies). d.tensions, d.lambda (NaN for the QP), d.min_cable
  % (from 1). Bounds that cannot be met: an xjoint:infeasible error.
  o = xjoint.Robot.options(varargin, struct('lower', 10, 'upper', [], 'saturate', false, 'method', 'auto'), ...
                           'distribute_tensions');
  nc = size(A, 2);
  lower = o.lower;
  if isscalar(lower)
    lower = repmat(lower, nc, 1);
  end
  upper = o.upper;
  if isscalar(upper)
    upper = repmat(upper, nc, 1);
  end
  d = xjoint_mex('distribute_tensions', A, gamma, lower, upper, double(o.saturate), char(o.method));
end
