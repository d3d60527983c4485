//! The contact supervisor of seed 000 §V-B: PCTC in free motion, PHFMC from
//! the contact with the wall (measured normal force above a threshold), back to
//! PCTC when the desired position leaves the wall.

use super::phfmc::Phfmc;
use super::task::TaskController;
use super::{check_reference, Controller, Diagnostics, Measurement, Reference};
use crate::error::{check_vector, Error, Result};
use crate::model::{Data, Robot};

/// PCTC until contact, then PHFMC; back to PCTC when the desired position
/// leaves the wall (seed 000 §V-B).
#[derive(Clone, Debug)]
pub struct ContactSupervisor {
    pctc: TaskController,
    phfmc: Phfmc,
    /// Contact is detected when the measured force along the wall normal exceeds this [N].
    threshold: f64,
    /// Index in `outputs` of the coordinate normal to the wall, and the sign of
    /// the wall normal (+1: the workspace is on the + side of the wall).
    normal: usize,
    normal_sign: f64,
    in_contact: bool,
    /// [PCTC integrals, PHFMC integrals], the state seen through the Controller interface.
    combined: Vec<f64>,
}

impl ContactSupervisor {
    /// Switches between `pctc` and `phfmc`, which must control the same coordinates of the same
    /// robot, PHFMC exactly one by force (the wall normal): contact when the measured force along
    /// the normal, times `normal_sign` (+1 or -1: the side of the wall the workspace is on),
    /// exceeds `threshold` [N] (> 0). Errors otherwise.
    pub fn new(pctc: TaskController, phfmc: Phfmc, threshold: f64, normal_sign: f64) -> Result<Self> {
        if !(normal_sign == 1.0 || normal_sign == -1.0) {
            return Err(Error::input("wall_normal_sign", format!("must be +1 or -1, got {normal_sign}")));
        }
        if !(threshold > 0.0 && threshold.is_finite()) {
            return Err(Error::input("contact_threshold", format!("must be finite and > 0, got {threshold}")));
        }
        if phfmc.force.len() != 1 {
            return Err(Error::input("force_outputs", "the supervisor needs exactly one force-controlled coordinate"));
        }
        if pctc.core.outputs != phfmc.core.outputs || pctc.core.robot != phfmc.core.robot {
            return Err(Error::input("controller", "the supervisor's PCTC and PHFMC must control the same coordinates of the same robot"));
        }
        let normal = phfmc.force[0];
        let combined = vec![0.0; pctc.n_state() + phfmc.n_state()];
        Ok(ContactSupervisor { pctc, phfmc, threshold, normal, normal_sign: normal_sign.signum(), in_contact: false, combined })
    }

    fn refresh_state(&mut self) {
        let a = self.pctc.n_state();
        self.combined[..a].copy_from_slice(self.pctc.state());
        self.combined[a..].copy_from_slice(self.phfmc.state());
    }

    /// True while the PHFMC is active (contact with the wall).
    pub fn in_contact(&self) -> bool {
        self.in_contact
    }

    fn update_mode(&mut self, m: &Measurement, r: &Reference) -> Result<()> {
        check_reference(r, self.phfmc.core.outputs.len())?;
        // the end-effector position from the active law's evaluation, which its step then reuses
        let row = self.phfmc.core.outputs.rows()[self.normal];
        let core = if self.in_contact { &mut self.phfmc.core } else { &mut self.pctc.core };
        core.evaluate(m)?;
        let q = core.data.ee[row];
        let push = m.force(row) * self.normal_sign;
        if !self.in_contact && push > self.threshold {
            self.in_contact = true;
            self.phfmc.reset();
        } else if self.in_contact && (r.q[self.normal] - q) * self.normal_sign > 0.0 {
            // the desired position left the wall: back to motion control
            self.in_contact = false;
            self.pctc.reset();
        }
        Ok(())
    }
}

impl Controller for ContactSupervisor {
    fn n_state(&self) -> usize {
        self.pctc.n_state() + self.phfmc.n_state()
    }
    fn state(&self) -> &[f64] {
        &self.combined
    }
    fn set_state(&mut self, state: &[f64]) -> Result<()> {
        let a = self.pctc.n_state();
        check_vector("controller state", state, self.n_state())?;
        self.pctc.set_state(&state[..a])?;
        self.phfmc.set_state(&state[a..])?;
        self.refresh_state();
        Ok(())
    }
    fn reset(&mut self) {
        self.pctc.reset();
        self.phfmc.reset();
        self.in_contact = false;
        self.refresh_state();
    }
    /// The active law takes it (the other one, if the mode switches, evaluates itself).
    fn adopt_evaluation(&mut self, data: &Data) -> bool {
        if self.in_contact {
            self.phfmc.adopt_evaluation(data)
        } else {
            self.pctc.adopt_evaluation(data)
        }
    }
    fn check_linearizable(&self) -> Result<()> {
        Err(Error::input(
            "controller",
            "the contact supervisor switches between two laws on its hidden contact mode: linearise its PCTC (free motion) or its PHFMC (on a wall)",
        ))
    }
    fn state_derivative(&mut self, m: &Measurement, r: &Reference, out: &mut [f64]) -> Result<()> {
        let a = self.pctc.n_state();
        check_vector("state derivative (output)", out, self.n_state())?;
        let (o1, o2) = out.split_at_mut(a);
        if self.in_contact {
            o1.fill(0.0);
            self.phfmc.state_derivative(m, r, o2)
        } else {
            o2.fill(0.0);
            self.pctc.state_derivative(m, r, o1)
        }
    }
    fn output(&mut self, m: &Measurement, r: &Reference) -> Result<&[f64]> {
        if self.in_contact {
            self.phfmc.output(m, r)
        } else {
            self.pctc.output(m, r)
        }
    }
    fn step(&mut self, m: &Measurement, r: &Reference, dt: f64) -> Result<&[f64]> {
        self.update_mode(m, r)?;
        if self.in_contact {
            self.phfmc.diag.in_contact = true;
            self.phfmc.step(m, r, dt)?;
        } else {
            self.pctc.diag.in_contact = false;
            self.pctc.step(m, r, dt)?;
        }
        self.refresh_state();
        Ok(&self.diagnostics().tensions)
    }
    fn diagnostics(&self) -> &Diagnostics {
        if self.in_contact {
            &self.phfmc.diag
        } else {
            &self.pctc.diag
        }
    }
    fn model(&self) -> &Robot {
        self.pctc.model()
    }
    fn reference_dim(&self) -> usize {
        self.pctc.reference_dim()
    }
}
