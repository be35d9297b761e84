//! From simulator samples to the published messages: bit state, lateral
//! displacement per span between supports, stabilizer reactions, surface
//! state, the drilling KPIs and the sensor readings, all stamped with sim
//! time.

use super::std_msgs::{Header, Time};
use super::{
    BitState, DownholeSample, DrillingKpis, SensorReading, SpanLateral, SpanLateralDisplacement,
    StabilizerReaction, StabilizerReactions, SurfaceState, WallContact, WallContacts,
};
use crate::model::Chain;
use crate::output::Sample;
use crate::params::DriveController;
use crate::rig::sensors::Reading;
use crate::rig::Kpis;

/// Converts samples of one simulator into messages.
#[derive(Debug, Clone, PartialEq)]
pub struct MessageBuilder {
    frame_id: String,
    /// (top depth, bottom depth, bodies) of each span.
    spans: Vec<(f64, f64, Vec<usize>)>,
    body_depths: Vec<f64>,
    bit_height0: f64,
}

/// Sim time (s) as a ROS time, to the nanosecond.
pub fn stamp(time: f64) -> Time {
    Time::from_nanos((time * 1e9).round() as i64)
}

impl MessageBuilder {
    /// Spans run between the supports: the top, each stabilizer, the bit.
    pub fn new(chain: &Chain, frame_id: &str, bit_height0: f64) -> MessageBuilder {
        let mut supports = vec![0.0];
        supports.extend(chain.stabilizers.iter().map(|s| s.depth));
        if supports.last().copied() != Some(chain.length()) {
            supports.push(chain.length());
        }
        let body_depths: Vec<f64> = chain.bodies.iter().map(|b| b.centre_depth).collect();
        let spans = supports
            .windows(2)
            .map(|w| {
                let bodies = body_depths
                    .iter()
                    .enumerate()
                    .filter(|(_, d)| **d >= w[0] && **d < w[1])
                    .map(|(i, _)| i)
                    .collect();
                (w[0], w[1], bodies)
            })
            .collect();
        MessageBuilder {
            frame_id: frame_id.to_string(),
            spans,
            body_depths,
            bit_height0,
        }
    }

    fn header(&self, s: &Sample) -> Header {
        self.header_at(s.time)
    }

    /// The header of every message: sim time `time`, the hole frame.
    pub fn header_at(&self, time: f64) -> Header {
        Header {
            stamp: stamp(time),
            frame_id: self.frame_id.clone(),
        }
    }

    pub fn bit_state(&self, s: &Sample) -> BitState {
        let bit = s.bodies.last().copied().unwrap_or_default();
        BitState {
            header: self.header(s),
            axial_position: s.bit_height,
            axial_velocity: s.bit_velocity,
            depth: self.bit_height0 - s.bit_height,
            hole_depth: s.hole_depth,
            rotation_angle: bit.phi,
            angular_velocity: bit.omega,
            rpm: crate::units::rpm(bit.omega),
            lateral_x: bit.x,
            lateral_y: bit.y,
            radial_displacement: bit.x.hypot(bit.y),
            wob: s.wob,
            tob: s.tob,
            rop: s.rop,
            rop_m_per_h: s.rop * 3600.0,
        }
    }

    pub fn spans(&self, s: &Sample) -> SpanLateralDisplacement {
        let spans = self
            .spans
            .iter()
            .map(|(top, bottom, bodies)| {
                let mut span = SpanLateral {
                    top_depth: *top,
                    bottom_depth: *bottom,
                    ..Default::default()
                };
                for &i in bodies {
                    let b = s.bodies[i];
                    span.body_depth.push(self.body_depths[i]);
                    span.x.push(b.x);
                    span.y.push(b.y);
                    let r = b.x.hypot(b.y);
                    if r >= span.max_radial_displacement {
                        span.max_radial_displacement = r;
                        span.max_radial_depth = self.body_depths[i];
                    }
                }
                span
            })
            .collect();
        SpanLateralDisplacement {
            header: self.header(s),
            spans,
        }
    }

    /// The wall contact along the string, if the model has it.
    pub fn wall(&self, s: &Sample) -> Option<WallContacts> {
        if s.wall.is_empty() {
            return None;
        }
        let (torque, axial) = s.wall_totals();
        Some(WallContacts {
            header: self.header(s),
            contacts: s
                .wall
                .iter()
                .map(|w| WallContact {
                    depth: w.depth,
                    normal_force: w.normal,
                    axial_friction: w.axial_friction,
                    tangential_friction: w.tangential_friction,
                    friction_torque: w.friction_torque,
                    in_contact: w.in_contact,
                })
                .collect(),
            total_friction_torque: torque,
            total_axial_friction: axial,
        })
    }

    pub fn stabilizers(&self, s: &Sample) -> StabilizerReactions {
        StabilizerReactions {
            header: self.header(s),
            stabilizers: s
                .stabilizers
                .iter()
                .map(|st| StabilizerReaction {
                    depth: st.depth,
                    fx: st.fx,
                    fy: st.fy,
                    magnitude: st.fx.hypot(st.fy),
                    in_contact: st.in_contact,
                })
                .collect(),
        }
    }

    /// The KPIs of the window ending at sim time `time`, with the top
    /// drive's controller and ramped setpoint if there is a drive.
    pub fn kpis(&self, time: f64, k: &Kpis, drive: Option<(DriveController, f64)>) -> DrillingKpis {
        let (controller, speed_setpoint) = match drive {
            Some((c, w)) => (c.name().to_string(), w),
            None => ("none".to_string(), 0.0),
        };
        DrillingKpis {
            header: self.header_at(time),
            window: k.window,
            stick_slip_index: k.stick_slip_index,
            bit_rpm_mean: crate::units::rpm(k.omega_mean),
            bit_rpm_min: crate::units::rpm(k.omega_min),
            bit_rpm_max: crate::units::rpm(k.omega_max),
            mse: k.mse,
            bit_bounces: k.bit_bounces,
            whirl_ratio: k.whirl_ratio,
            lateral_rms: k.lateral_rms,
            controller,
            speed_setpoint,
        }
    }

    /// A downhole sample.
    pub fn downhole(&self, s: &crate::rig::downhole::DownholeSample) -> DownholeSample {
        DownholeSample {
            header: self.header_at(s.time),
            depth: s.depth,
            acceleration_x: s.acceleration.x,
            acceleration_y: s.acceleration.y,
            acceleration_z: s.acceleration.z,
            rpm: crate::units::rpm(s.omega),
            bending_moment: s.bending_moment,
            wob: s.compression,
            tob: s.torque,
        }
    }

    /// A surface sensor's reading.
    pub fn sensor(&self, r: &Reading) -> SensorReading {
        SensorReading {
            header: self.header_at(r.time),
            value: r.value,
            variance: r.variance,
            true_value: r.true_value,
        }
    }

    pub fn surface(&self, s: &Sample) -> SurfaceState {
        let top = s.bodies.first().copied().unwrap_or_default();
        SurfaceState {
            header: self.header(s),
            rotation_speed: top.omega,
            rotation_speed_rpm: crate::units::rpm(top.omega),
            applied_torque: s.surface_torque,
            hook_load: s.hook_load,
            string_torque: s.hinge_torque.first().copied().unwrap_or(0.0),
            top_axial_position: s.top_height,
            top_axial_velocity: s.top_velocity,
        }
    }
}
