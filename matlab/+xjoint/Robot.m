classdef Robot < handle
  % xjoint.Robot  A planar X-joint robot: its model and the buffers of one evaluation.
  %
  %   r = xjoint.Robot("4j3c-force")        a built-in preset ("2j2c", "3j3c-prototype", "6j4c", ...)
  %   r = xjoint.Robot("robots/my.toml")    a robot description (TOML) read from a file
  %   r = xjoint.Robot.chain(6, 4)          a generated chain of 6 joints and 4 cables
  %
  % Units are SI and radians; vectors are columns; joints and cables are numbered from 1.
  % The native model is freed when the object is deleted (clear r, or out of scope).
  %
  % Methods: evaluate, end_effector, forward_dynamics, rest_pose, equilibrium.
  % See also xjoint.Controller, xjoint.simulate, xjoint.stability_map.

  properties (SetAccess = private)
    name        % the preset name or the file it was read from
    n_joints    % number of X-joints
    n_cables    % number of cables
  end
  properties (SetAccess = private, Hidden = true)
    h = uint64(0)   % the native handle (uint64; 0 once freed)
  end

  methods
    function self = Robot(source, handle)
      % xjoint.Robot(NAME_OR_FILE): a preset by name, or a TOML file (a path ending in
      % .toml, or one that exists).
      if nargin == 0
        error('xjoint:input', 'Robot: give a preset name or a TOML file');
      end
      if nargin >= 2
        self.h = handle;                % internal: a handle made by the gateway
      else
        source = char(source);
        if (numel(source) > 5 && strcmpi(source(end-4:end), '.toml')) || exist(source, 'file') == 2
          self.h = xjoint_mex('robot_file', source);
        else
          self.h = xjoint_mex('robot_preset', source);
        end
      end
      self.name = char(source);
      [n, nc] = xjoint_mex('robot_sizes', self.h);
      self.n_joints = n;
      self.n_cables = nc;
    end

    function delete(self)
      % Frees the native model (called by MATLAB / Octave when the object goes away).
      if self.h ~= 0
        xjoint_mex('robot_free', self.h);
        self.h = uint64(0);
      end
    end

    function e = evaluate(self, alpha, alpha_dot)
      % e = r.evaluate(alpha, alpha_dot): the model at the joint angles alpha [rad] and
      % velocities alpha_dot [rad/s] (default 0): e.ee [x; y; gamma], e.J (3 x n), e.Z (n x n_cables,
      % Z(i, j) = -d l_j / d alpha_i), e.M (n x n), e.d (n x 1), with M alpha_ddot + d = Z f + J' f_q.
      if nargin < 3
        alpha_dot = [];
      end
      e = xjoint_mex('evaluate', self.h, alpha, alpha_dot);
    end

    function ee = end_effector(self, alpha)
      % ee = r.end_effector(alpha): the end-effector pose [x; y; gamma] [m, m, rad] at the
      % joint angles alpha [rad], by the closed-form kinematics (as Robot.end_effector in Python).
      ee = xjoint_mex('end_effector', self.h, alpha);
    end

    function a = forward_dynamics(self, alpha, alpha_dot, tensions, f_ext)
      % a = r.forward_dynamics(alpha, alpha_dot, tensions, f_ext): alpha_ddot [rad/s^2] =
      % M \ (Z f + J' f_q - d); f_ext = [f_x; f_y] or [f_x; f_y; m_z] on the end effector (optional).
      if nargin < 5
        f_ext = [];
      end
      a = xjoint_mex('forward_dynamics', self.h, alpha, alpha_dot, tensions, f_ext);
    end

    function [alpha, residual] = rest_pose(self, start)
      % [alpha, residual] = r.rest_pose(start): the joint angles [rad] at rest (no tension:
      % springs and gravity only), reached from start (default straight).
      if nargin < 2
        start = [];
      end
      [alpha, residual] = xjoint_mex('rest_pose', self.h, start);
    end

    function eq = equilibrium(self, target, varargin)
      % eq = r.equilibrium(target, "f_min", 10, "f_ext", [], "start", []): the static
      % equilibrium with minimum tension (seed 001 Eqs. 2, 39; seed 000 Eq. 29).
      %
      % target: a struct of n_cables - 1 fields among x, y [m], g or gamma [rad], alpha1, alpha2,
      % ... (joint i) [rad], reduced1, ... (the reduced angle of metamodule i) [rad], e.g.
      % struct("x", -0.2, "y", 0.25). One cable is held at f_min [N] (default 10), every
      % other tension is >= f_min; f_ext = [f_x; f_y] (or with m_z) acts at the end effector.
      % Returns eq.alpha, eq.tensions, eq.min_cable (the cable at f_min, from 1), eq.residual
      % [N m], eq.f_ext. No such equilibrium: an xjoint:infeasible or xjoint:numerical error.
      opts = xjoint.Robot.options(varargin, struct('f_min', 10, 'f_ext', [], 'start', []), 'equilibrium');
      if ~isstruct(target) || ~isscalar(target)
        error('xjoint:input', 'target: expected a scalar struct, e.g. struct("x", -0.2, "y", 0.25)');
      end
      names = fieldnames(target);
      kinds = zeros(numel(names), 1);
      indices = zeros(numel(names), 1);
      values = zeros(numel(names), 1);
      for k = 1:numel(names)
        key = names{k};
        v = target.(key);
        if ~isnumeric(v) || ~isscalar(v) || ~isreal(v)
          error('xjoint:input', 'target.%s: expected a real scalar', key);
        end
        values(k) = double(v);
        tok = regexp(key, '^(alpha|reduced)(\d+)$', 'tokens', 'once');
        if strcmp(key, 'x')
          kinds(k) = 0;
        elseif strcmp(key, 'y')
          kinds(k) = 1;
        elseif strcmp(key, 'g') || strcmp(key, 'gamma')
          kinds(k) = 2;
        elseif ~isempty(tok)
          kinds(k) = 3 + strcmp(tok{1}, 'reduced');
          indices(k) = str2double(tok{2});
          if indices(k) < 1
            error('xjoint:input', 'target.%s: joints and metamodules are numbered from 1', key);
          end
        else
          error('xjoint:input', 'target.%s: unknown target; use x, y, g, alpha<i> or reduced<i> (i from 1)', key);
        end
      end
      eq = xjoint_mex('equilibrium', self.h, kinds, indices, values, opts.f_min, opts.f_ext, opts.start);
      eq.f_ext = opts.f_ext;
    end
  end

  methods (Static)
    function r = chain(n_joints, n_cables)
      % r = xjoint.Robot.chain(n_joints, n_cables): a generated chain (the hybrid routing).
      r = xjoint.Robot(sprintf('chain(%d, %d)', n_joints, n_cables), xjoint_mex('robot_chain', n_joints, n_cables));
    end
  end

  methods (Static, Hidden = true)
    function opts = options(args, defaults, what)
      % Name-value pairs over defaults; an unknown name is an xjoint:input error.
      if mod(numel(args), 2) ~= 0
        error('xjoint:input', '%s: options come as name-value pairs', what);
      end
      opts = defaults;
      for k = 1:2:numel(args)
        key = char(args{k});
        if ~isfield(defaults, key)
          error('xjoint:input', '%s: unknown option ''%s''; known: %s', what, key, strjoin(fieldnames(defaults)', ', '));
        end
        opts.(key) = args{k + 1};
      end
    end
  end
end
