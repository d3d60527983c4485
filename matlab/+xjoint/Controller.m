classdef Controller < handle
  % xjoint.Controller  One of the six control laws, with its state (PID integrals, ...).
  %
  %   c = xjoint.Controller(r, struct("kind", "pctc", "outputs", "xy", "omega", 12))
  %   [c, r] = xjoint.Controller.from_scenario("examples/seed000-fig11-phfmc-wall.toml")
  %
  % The settings are those of a scenario's [controller] table (docs: the scenario format):
  % kind ("task-ctc", "pctc", "phfmc", "admittance", "contact-supervisor", "joint-ctc"),
  % outputs ("x", "xy", "xyg", ...), omega, kp, kd, ki, f_min, f_max, force_outputs,
  % kp_force, ki_force, f_desired, m_d, d_d, k_d, ...; what is left out takes the kind's default.
  % The controller keeps its own copy of the model. Freed when the object is deleted.
  %
  % Methods: step, reset, diagnostics, linearize, poles; property state (get and set).
  % See also xjoint.Robot, xjoint.simulate, xjoint.stability_map.

  properties (SetAccess = private)
    kind         % the law's name
    outputs      % the controlled coordinates ("" for joint-ctc: the joints)
    n_joints     % joints of the measurement
    n_cables     % tensions out
    n_reference  % length of the reference q (the outputs, or the joints)
    n_force      % length of the desired force (phfmc, contact-supervisor)
    n_state      % length of the internal state
    settings     % the settings it was made from (a struct, or the scenario file)
  end
  properties (Dependent = true)
    state        % the internal state (PID integrals, admittance reference), a column
  end
  properties (SetAccess = private, Hidden = true)
    h = uint64(0)
  end

  methods
    function self = Controller(robot, settings, handle)
      % xjoint.Controller(ROBOT, SETTINGS): SETTINGS a struct of the [controller] keys, or
      % the text of the table (TOML).
      if nargin >= 3
        self.h = handle;
      else
        if nargin < 2 || ~isa(robot, 'xjoint.Robot')
          error('xjoint:input', 'Controller: expected (robot, settings) with an xjoint.Robot');
        end
        if isstruct(settings)
          text = xjoint.Controller.toml(settings);
        elseif ischar(settings) || isstring(settings)
          text = char(settings);
        else
          error('xjoint:input', 'settings: expected a struct of the [controller] keys or their TOML text');
        end
        self.h = xjoint_mex('controller_toml', robot.h, text);
      end
      self.settings = settings;
      info = xjoint_mex('controller_info', self.h);
      self.kind = info.kind;
      self.outputs = info.outputs;
      self.n_joints = info.n_joints;
      self.n_cables = info.n_cables;
      self.n_reference = info.n_reference;
      self.n_force = info.n_force;
      self.n_state = info.n_state;
    end

    function delete(self)
      % Frees the native controller.
      if self.h ~= 0
        xjoint_mex('controller_free', self.h);
        self.h = uint64(0);
      end
    end

    function f = step(self, alpha, alpha_dot, q, q_dot, q_ddot, varargin)
      % f = c.step(alpha, alpha_dot, q, q_dot, q_ddot, "f_ext", f, "f_desired", fd, "dt", 1e-3):
      % one control period: from the measured joint angles alpha [rad] and velocities
      % alpha_dot [rad/s], the reference q, q_dot, q_ddot (default 0) and the measured force
      % f_ext [N] on the end effector (optional), the motor tensions f [N] (n_cables x 1); the
      % state is integrated over dt [s]. f_desired: the force reference (default: the settings').
      if nargin < 5 || isempty(q_dot)
        q_dot = zeros(size(q));
      end
      if nargin < 6 || isempty(q_ddot)
        q_ddot = zeros(size(q));
      end
      if isempty(varargin)
        f = xjoint_mex('step', self.h, alpha, alpha_dot, q, q_dot, q_ddot, [], [], 1e-3);
        return
      end
      o = xjoint.Robot.options(varargin, struct('f_ext', [], 'f_desired', [], 'dt', 1e-3), 'step');
      f = xjoint_mex('step', self.h, alpha, alpha_dot, q, q_dot, q_ddot, o.f_ext, o.f_desired, o.dt);
    end

    function reset(self)
      % c.reset(): zeroes the integrators (the admittance reference restarts at the next reference).
      xjoint_mex('reset', self.h);
    end

    function s = get.state(self)
      s = xjoint_mex('get_state', self.h);
    end

    function set.state(self, s)
      xjoint_mex('set_state', self.h, s);
    end

    function d = diagnostics(self)
      % d = c.diagnostics(): what the last step computed: lambda [N], min_cable (from 1; 0:
      % none), in_contact, saturated (per cable), gamma, w.
      d = xjoint_mex('diagnostics', self.h);
    end

    function A = linearize(self, robot, eq, varargin)
      % A = c.linearize(robot, eq, "reference", q, "f_ext", f, "eps", 1e-6, "closed_form", false):
      % the state matrix of the continuous-time closed loop (free motion) on the plant robot
      % around eq (an equilibrium struct of Robot.equilibrium, or joint angles) at rest with
      % zero controller state (the admittance's reference at the end effector, at rest), as
      % xjoint.linearize: states alpha, alpha_dot, then the controller state. The
      % reference defaults to the end-effector coordinates of eq (its joint angles for
      % joint-ctc), f_ext to the force eq was solved with. "closed_form", true (task-ctc and
      % pctc at an equilibrium struct, no force): seed 001 Eqs. 20-25, 33-36 in closed form.
      o = xjoint.Robot.options(varargin, struct('reference', [], 'f_ext', [], 'eps', 1e-6, 'closed_form', false), 'linearize');
      if isstruct(eq)
        alpha0 = eq.alpha;
        if isempty(o.f_ext) && isfield(eq, 'f_ext')
          o.f_ext = eq.f_ext;
        end
      else
        alpha0 = eq;
      end
      if o.closed_form
        if ~isstruct(eq)
          error('xjoint:input', 'closed_form: needs an equilibrium struct (with its tensions)');
        end
        A = xjoint_mex('linearize_closed_form', self.h, robot.h, alpha0, eq.tensions);
        return
      end
      q = o.reference;
      rows = arrayfun(@(ch) find('xyg' == ch), self.outputs);
      ee = robot.end_effector(alpha0);
      if isempty(q)
        if isempty(self.outputs)
          q = alpha0(:);
        else
          q = ee(rows);
          if strcmp(self.kind, 'admittance') && ~isempty(o.f_ext)
            % the admittance at rest: K_d (q_r - q_d) = f_q with q_r = q (seed 000 Eq. 32)
            if ~isstruct(self.settings) || ~isfield(self.settings, 'k_d')
              error('xjoint:input', 'linearize: an admittance under f_ext needs its k_d in the settings struct, or a "reference"');
            end
            fq = zeros(3, 1);
            fq(1:numel(o.f_ext)) = o.f_ext(:);
            kd = double(self.settings.k_d(:)) .* ones(numel(rows), 1);
            shift = zeros(numel(rows), 1);
            shift(kd > 0) = fq(rows(kd > 0)) ./ kd(kd > 0);
            q = q - shift;
          end
        end
      end
      state0 = zeros(self.n_state, 1);
      if strcmp(self.kind, 'admittance')
        % the admittance reference at rest, q_r = q, and its rates 0 (as xjoint.linearize)
        state0(1:numel(rows)) = ee(rows);
      end
      z = zeros(size(q));
      A = xjoint_mex('linearize', self.h, robot.h, alpha0, state0, q, z, z, [], o.f_ext, o.eps);
    end

    function p = poles(self, robot, eq, varargin)
      % p = c.poles(robot, eq, ...): the closed-loop poles, eig of c.linearize(robot, eq, ...).
      p = eig(self.linearize(robot, eq, varargin{:}));
    end
  end

  methods (Static)
    function [c, r] = from_scenario(path)
      % [c, r] = xjoint.Controller.from_scenario(PATH): the controller of a scenario file's
      % [controller] table (on its own model) and the robot of its [robot] table, as
      % `xjoint simulate` builds them. The other tables are the caller's.
      [hc, hr] = xjoint_mex('controller_file', char(path));
      r = xjoint.Robot(char(path), hr);
      c = xjoint.Controller([], char(path), hc);
    end

    function text = toml(s)
      % text = xjoint.Controller.toml(S): the TOML text of a struct of settings (numbers,
      % vectors, texts, logicals).
      keys = fieldnames(s);
      lines = cell(numel(keys), 1);
      for k = 1:numel(keys)
        v = s.(keys{k});
        if ischar(v) || isstring(v)
          q = char(34);   % a TOML basic string: backslashes and quotes escaped
          val = [q strrep(strrep(char(v), '\', '\\'), q, ['\' q]) q];
        elseif islogical(v) && isscalar(v)
          val = ternary(v, 'true', 'false');
        elseif isnumeric(v) && isreal(v) && ~isempty(v)
          if any(~isfinite(v(:)))
            error('xjoint:input', 'settings.%s: must be finite', keys{k});
          end
          parts = arrayfun(@float_text, double(v(:)'), 'UniformOutput', false);
          if isscalar(v)
            val = parts{1};
          else
            val = ['[' strjoin(parts, ', ') ']'];
          end
        else
          error('xjoint:input', 'settings.%s: expected a number, a vector, a text or a logical', keys{k});
        end
        lines{k} = sprintf('%s = %s', keys{k}, val);
      end
      text = strjoin(lines', char(10));
    end
  end
end

function t = float_text(x)
  % A TOML float that reads back as x exactly (17 significant digits, always with a point).
  t = sprintf('%.17g', x);
  if isempty(strfind(t, '.')) && isempty(strfind(t, 'e'))
    t = [t '.0'];
  end
end

function v = ternary(c, a, b)
  if c
    v = a;
  else
    v = b;
  end
end
