//! The drawworks: the drum that pays out or reels in the drill line at a
//! block velocity (ramped at the rated acceleration, limited to the rated
//! speed), the line between drum and hook as a spring-damper that only
//! pulls (its tension is the hook load, evaluated with the string in the
//! implicit step), and the auto-driller that sets the velocity to hold a
//! WOB setpoint under an ROP limit.
//!
//! Auto-driller (the classic driller's brake loop): the surface measures
//! WOB as tare - hook load, and a PI lowers the block at
//! v_down = P e + I int e, e = WOB_set - WOB, clamped to [0, ROP limit].
//! With the series stiffness k_s of the line and the string from hook to
//! bit, and the rock's drillability alpha = d ROP / d WOB (Detournay:
//! Omega / (2 pi zeta eps a) at the design speed), drilling is
//! d WOB / dt = k_s (v_down - ROP(WOB)), and the loop's characteristic
//! polynomial is s^2 + k_s (alpha + P) s + k_s I. The design places its
//! slow pole at omega_a = 1 / tau: a double pole there
//! (P = 2 omega_a / k_s - alpha, I = omega_a^2 / k_s) while the rock is
//! soft enough (k_s alpha < 2 omega_a); on harder-responding rock P = 0 and
//! I = omega_a (k_s alpha - omega_a) / k_s, the second pole at
//! k_s alpha - omega_a, faster. Sampled once per step, as the top drive's
//! loop is; anti-windup and bumpless switching as there.

use crate::model::Chain;
use crate::params::{DrawworksParams, HoistMode};

/// The drawworks, resolved once from the parameters and the string.
#[derive(Debug, Clone, PartialEq)]
pub struct Drawworks {
    pub line_stiffness: f64,
    pub line_damping: f64,
    pub max_velocity: f64,
    pub max_acceleration: f64,
    /// Series stiffness of the line and the string, hook to bit (N/m).
    pub series_stiffness: f64,
    /// The rock's drillability d ROP / d WOB the gains assume ((m/s) / N).
    pub drillability: f64,
    /// Auto-driller gains: (m/s) per N and (m/s) per (N s).
    pub p: f64,
    pub i: f64,
    /// The off-bottom hook load WOB is measured against (N).
    pub tare: f64,
}

/// What the rig asks of the drawworks (latched with the other inputs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoistCommand {
    pub mode: HoistMode,
    /// Block velocity setpoint (m/s, + up), velocity mode.
    pub velocity: f64,
    /// Auto-driller WOB setpoint (N) and ROP limit (m/s).
    pub wob: f64,
    pub rop: f64,
}

/// The drawworks' own state (part of the simulator's state).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoistState {
    /// Height of the line's end at the drum side (m): the line's tension
    /// is k (drum - hook) + c (drum rate - hook rate), at least 0.
    pub drum: f64,
    /// Block velocity over the step (m/s, + up).
    pub velocity: f64,
    /// The auto-driller's integral term (m/s, lowering speed).
    pub integral: f64,
    pub mode: HoistMode,
    /// The auto-driller's surface WOB of the last step (N).
    pub wob: f64,
}

impl HoistState {
    /// At rest with the line's end at `drum`.
    pub fn initial(mode: HoistMode, drum: f64) -> HoistState {
        HoistState {
            drum,
            velocity: 0.0,
            integral: 0.0,
            mode,
            wob: 0.0,
        }
    }
}

impl Drawworks {
    /// The drawworks for `p` on `chain`; `tare` is the hook load WOB is
    /// measured against (the hung weight, or the parameter when set);
    /// `drillability` the rock's d ROP / d WOB at the design speed.
    pub fn new(p: &DrawworksParams, chain: &Chain, tare: f64, drillability: f64) -> Drawworks {
        let compliance: f64 = 1.0 / p.line_stiffness
            + chain
                .hinges
                .iter()
                .filter(|j| j.k_axial > 0.0)
                .map(|j| 1.0 / j.k_axial)
                .sum::<f64>();
        let ks = 1.0 / compliance;
        let w = 1.0 / p.auto_driller_time_constant;
        let a = drillability;
        let (gain_p, gain_i) = if ks * a < 2.0 * w {
            (2.0 * w / ks - a, w * w / ks)
        } else {
            (0.0, w * (ks * a - w) / ks)
        };
        Drawworks {
            line_stiffness: p.line_stiffness,
            line_damping: p.line_damping,
            max_velocity: p.max_block_velocity,
            max_acceleration: p.max_block_acceleration,
            series_stiffness: ks,
            drillability: a,
            p: gain_p,
            i: gain_i,
            tare,
        }
    }

    /// One step: from the command and the hook load `hook_load` at the
    /// step's start, the block velocity held over the step of length `h`.
    pub fn update(&self, st: &mut HoistState, cmd: HoistCommand, hook_load: f64, h: f64) -> f64 {
        let switched = cmd.mode != st.mode;
        st.mode = cmd.mode;
        st.wob = self.tare - hook_load;
        let target = match cmd.mode {
            HoistMode::Velocity => cmd.velocity,
            HoistMode::AutoDriller => {
                let e = cmd.wob - st.wob;
                if switched {
                    // Bumpless: the integral takes over the lowering speed.
                    st.integral = -st.velocity - self.p * e;
                }
                let raw = self.p * e + st.integral + self.i * e * h;
                let lowering = raw.clamp(0.0, cmd.rop);
                // Integrate only while that does not push further into a limit.
                if raw == lowering || (raw > cmd.rop) != (e > 0.0) {
                    st.integral += self.i * e * h;
                }
                -(self.p * e + st.integral).clamp(0.0, cmd.rop)
            }
        };
        let target = target.clamp(-self.max_velocity, self.max_velocity);
        let dv = self.max_acceleration * h;
        st.velocity += (target - st.velocity).clamp(-dv, dv);
        st.velocity
    }
}
