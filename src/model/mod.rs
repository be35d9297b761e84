//! The model: section properties, the chain of rigid bodies and the fixed
//! loads, built once from validated parameters and never changed by a run.

pub mod chain;
pub mod friction;
pub mod hole_axis;
pub mod section;
pub mod setup;

pub use chain::{Body, Chain, Joint, Restraint, Stretch, Support};
pub use friction::FrictionLaw;
pub use hole_axis::{AxisFrame, HoleAxis};
pub use section::{Section, Segment};
pub use setup::LoadSetup;

use crate::params::{ParamError, Params};
use crate::rig::{Drawworks, TopDrive};

/// The immutable model a run integrates: the chain, its fixed loads and
/// the top drive and drawworks, if there are.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub chain: Chain,
    pub setup: LoadSetup,
    pub top_drive: Option<TopDrive>,
    /// With `tare` from the parameters, or 0 until `Simulator::new` has
    /// the initial state to take it from.
    pub drawworks: Option<Drawworks>,
}

impl Model {
    /// The model of `p`; refused (with the key named) where a check needs
    /// the built chain: a top drive's gains that make its loop unstable.
    pub fn new(p: &Params) -> Result<Model, ParamError> {
        let mut chain = Chain::new(p);
        let setup = LoadSetup::new(p, &chain);
        // Designed on the bare string; then the drive's inertia turns with
        // the top body (the quill is stiff next to kilometres of pipe).
        let top_drive = if p.top_drive.enabled {
            Some(TopDrive::new(
                &p.top_drive,
                p.top.max_surface_torque,
                &chain,
                p.simulation.time_step,
            )?)
        } else {
            None
        };
        if let Some(td) = &top_drive {
            chain.bodies[0].segment.polar_inertia += td.inertia;
        }
        let drawworks = p.drawworks.enabled.then(|| {
            let speed = if p.drawworks.auto_driller_design_speed > 0.0 {
                p.drawworks.auto_driller_design_speed
            } else if p.top_drive.enabled {
                p.top_drive.speed_setpoint
            } else {
                p.initial.angular_velocity
            };
            let drillability = setup
                .bit_rock
                .as_ref()
                .map_or(0.0, |r| r.drillability(speed));
            Drawworks::new(&p.drawworks, &chain, p.drawworks.tare, drillability)
        });
        Ok(Model {
            chain,
            setup,
            top_drive,
            drawworks,
        })
    }
}
