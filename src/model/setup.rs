//! The fixed loads of a run, resolved once from the parameters: gravity,
//! the top's and the bit's load conditions, the bit-rock law, the thesis's
//! resistant torque, the scripted loads with the bodies they act on, the
//! drill line and the scripted incidents.

use super::Chain;
use crate::loads::rock::BitRock;
use crate::loads::scripted::AppliedLoad;
use crate::params::{BitAxial, Params, ScriptedIncident, ThesisTorque, TopAxial, TopTorsional};

/// The fixed load configuration, resolved once from the parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadSetup {
    pub gravity: f64,
    pub top_driven: bool,
    pub top_on_hook: bool,
    pub bit_axial: BitAxial,
    pub bit_load: f64,
    pub bit_rock: Option<BitRock>,
    /// Bit radius (m): its area is what MSE is per.
    pub bit_radius: f64,
    pub thesis_torque: Option<ThesisTorque>,
    pub regularization_speed: f64,
    pub loads: Vec<AppliedLoad>,
    /// The drill line's stiffness (N/m) and damping (N s/m), with a
    /// drawworks: the hook load is then its tension.
    pub drill_line: Option<(f64, f64)>,
    /// The scripted incidents, by time (the runner applies them).
    pub incidents: Vec<ScriptedIncident>,
}

impl LoadSetup {
    pub fn new(p: &Params, chain: &Chain) -> LoadSetup {
        LoadSetup {
            gravity: p.gravity,
            top_driven: p.top.torsional == TopTorsional::Driven,
            top_on_hook: p.top.axial == TopAxial::HookLoad,
            bit_axial: p.bit.axial,
            bit_load: p.bit.axial_load,
            bit_rock: (p.bit.axial == BitAxial::Rock).then(|| BitRock::new(&p.rock, p.bit.radius)),
            bit_radius: p.bit.radius,
            thesis_torque: p.rock.thesis_torque.clone(),
            regularization_speed: p.rock.regularization_speed,
            loads: p
                .loads
                .iter()
                .map(|l| {
                    let body = chain.body_at(l.depth);
                    AppliedLoad {
                        load: l.clone(),
                        body,
                        axial_offset: chain.body_depth(body) - l.depth,
                    }
                })
                .collect(),
            drill_line: p
                .drawworks
                .enabled
                .then_some((p.drawworks.line_stiffness, p.drawworks.line_damping)),
            incidents: p.incidents.clone(),
        }
    }

    /// The same setup without the time-dependent loads (thesis torque,
    /// scripted loads): what a static solve or a linearisation sees.
    pub fn quiet(&self) -> LoadSetup {
        LoadSetup {
            thesis_torque: None,
            loads: Vec::new(),
            incidents: Vec::new(),
            ..self.clone()
        }
    }
}
