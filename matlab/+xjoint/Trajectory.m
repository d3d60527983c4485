classdef Trajectory < handle
  % xjoint.Trajectory  A reference: point-to-point motions (cycloidal or quintic) and pauses.
  %
  %   t = xjoint.Trajectory([-0.19; 0.34]);     starts (and stays) at this point
  %   t.move_to([-0.23; 0.34], 1.0);            a cycloidal motion of 1 s
  %   t.pause(1.0);
  %   [q, q_dot, q_ddot] = t.eval(0.5);
  %
  % The coordinates are those the controller follows (its outputs, or the joints for
  % joint-ctc). Freed when the object is deleted.
  % See also xjoint.simulate.

  properties (SetAccess = private)
    dim     % number of coordinates
  end
  properties (Dependent = true)
    duration  % total duration [s]
  end
  properties (SetAccess = private, Hidden = true)
    h = uint64(0)
  end

  methods
    function self = Trajectory(start)
      % xjoint.Trajectory(START): a trajectory at START (a vector) until a motion is added.
      self.h = xjoint_mex('trajectory_new', start);
      self.dim = numel(start);
    end

    function delete(self)
      % Frees the native trajectory.
      if self.h ~= 0
        xjoint_mex('trajectory_free', self.h);
        self.h = uint64(0);
      end
    end

    function self = move_to(self, target, duration, profile)
      % t.move_to(TARGET, DURATION, PROFILE): a motion to TARGET in DURATION [s];
      % PROFILE "cycloidal" (default) or "quintic".
      if nargin < 4
        profile = 'cycloidal';
      end
      xjoint_mex('trajectory_move', self.h, target, duration, char(profile));
    end

    function self = pause(self, duration)
      % t.pause(DURATION): holds the last point for DURATION [s].
      xjoint_mex('trajectory_pause', self.h, duration);
    end

    function [q, q_dot, q_ddot] = eval(self, t)
      % [q, q_dot, q_ddot] = t.eval(T): position, velocity and acceleration at time T [s]
      % (held outside [0, duration]).
      [q, q_dot, q_ddot] = xjoint_mex('trajectory_eval', self.h, self.dim, t);
    end

    function d = get.duration(self)
      d = xjoint_mex('trajectory_duration', self.h);
    end
  end
end
