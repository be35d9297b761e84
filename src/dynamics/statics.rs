//! Static equilibrium of the chain under gravity, mud and constant end
//! loads (no torques, no VARD, no scripted loads, no rotation, no twist),
//! found by a modified Newton iteration whose matrix is the chain's
//! stiffness K with the geometric stiffness of the current axial forces,
//! plus a small mass term that keeps free rigid-body directions regular.

use nalgebra::Vector3;

use super::anderson::{self, Anderson};
use super::forces::{Configuration, ForceEval, Forces, StepContext};
use super::iteration_matrix::{BitState, Preload, Scales};
use super::rotation::cayley;
use super::solver::StepError;
use super::state::{BodyState, State};
use super::step_matrix::StepMatrix;
use crate::inputs::Inputs;
use crate::model::{LoadSetup, Model};
use crate::params::BitAxial;

/// Largest number of iterations before giving up.
const MAX_ITERATIONS: usize = 400;
/// Corrections Anderson mixing remembers.
const ANDERSON_DEPTH: usize = 5;

/// Solves for the equilibrium closest to `start` under the model's fixed
/// loads and the given hook load (`h` is the step the bit-rock law's
/// contact damping is evaluated with); fails if there is none (a string
/// free to fall, or a buckled one).
pub fn equilibrium(
    model: &Model,
    hook_load: f64,
    h: f64,
    start: &State,
) -> Result<State, StepError> {
    let chain = &model.chain;
    let n = chain.body_count();
    // The mass term is a regularisation: (2 pi * 0.01 Hz)^2 m is far below
    // every hinge stiffness, so it changes only how fast free directions
    // converge, not where the iteration ends.
    let eps = (2.0 * std::f64::consts::PI * 0.01_f64).powi(2);
    let scales = Scales {
        mass: eps,
        damping: 0.0,
        stiffness: 1.0,
    };
    let static_setup = model.setup.quiet();
    let inputs = Inputs::quiet(hook_load);
    let mut state = start.clone();
    let mut forces = Forces::new(chain);
    // The configuration evaluated: at rest (its velocities stay zero), its
    // positions and orientations those of each iteration.
    let mut at = Configuration::new(n);
    let mut pos: Vec<_> = state.bodies.iter().map(|b| b.position).collect();
    let start_ori: Vec<_> = state.bodies.iter().map(|b| b.orientation).collect();
    let mut ori = start_ori.clone();
    let mut rv = vec![Vector3::zeros(); n];
    let mut rw = vec![Vector3::zeros(); n];
    let length_scale = chain.bodies[0].segment.length;
    // In a curved hole the string has to fall to the wall before the wall
    // holds it, and a Newton step from a configuration without contact
    // flies off along directions only contact will stiffen. So the
    // iteration there is pseudo-transient (Kelley and Keyes, SIAM J.
    // Numer. Anal. 35, 1998): S gains a mass term m / dtau^2, which keeps
    // steps to about a dtau^2 so contacts are met on the way, and dtau
    // grows as the corrections shrink (switched evolution relaxation) until
    // the term is negligible and the iteration is the plain one.
    let mut dtau: f64 = if chain.hole.is_some() {
        0.01
    } else {
        f64::INFINITY
    };
    let mut previous = f64::INFINITY;
    let mut last_contacts: Vec<bool> = Vec::new();
    // The unknowns as one flat vector for Anderson mixing: per body the
    // position and the rotation vector from the start orientation (body
    // frame; static tilts are small, so corrections add to it to first
    // order, and the fixed point, zero correction, is the same). The matrix
    // leaves out the follower mud forces on the bodies' lateral surfaces;
    // with a CG offset and long bodies that leaves a soft direction the
    // plain iteration crawls along (seen: 8 bodies, 0.99 per iteration).
    let mut x = vec![0.0; 6 * n];
    let mut f = vec![0.0; 6 * n];
    let weights = (0..6 * n)
        .map(|k| {
            if k % 6 < 3 {
                1.0
            } else {
                length_scale * length_scale
            }
        })
        .collect();
    let mut mixer = Anderson::new(weights, ANDERSON_DEPTH);
    anderson::pack(&mut x, |i| (pos[i], Vector3::zeros()));
    for _ in 0..MAX_ITERATIONS {
        let ctx = StepContext::quiet(h, state.hole_bottom);
        for (i, (p, q)) in pos.iter().zip(&ori).enumerate() {
            at.position.set(i, *p);
            at.orientation.set(i, q);
        }
        let cfg = at.view();
        forces.evaluate(chain, &static_setup, &inputs, &ctx, &cfg);
        // The geometric stiffness of the current axial forces: without it a
        // string held by gravity tension alone (a pendulum) has no stiffness
        // in the matrix and the iteration diverges.
        let preload = preload(model, &static_setup, &inputs, &forces.eval);
        let pseudo = dtau.is_finite();
        let scales = Scales {
            mass: eps + if pseudo { dtau.powi(-2) } else { 0.0 },
            ..scales
        };
        let mut matrix = StepMatrix::new(chain, scales, Some(&preload))?;
        let bit = BitState {
            rotation: forces.eval.rotation[n - 1],
            rotation_above: forces.eval.rotation[n - 2],
            omega: Vector3::zeros(),
            contact_stiffness: forces.eval.bit.contact_stiffness,
            contact_damping: 0.0,
            torque_slope: 0.0,
            torque_per_weight: 0.0,
            weight_slope: 0.0,
        };
        let e = &forces.eval;
        matrix.update(chain, &e.rotation, e.contacts(), bit, Some(&preload))?;
        for i in 0..n {
            rv[i] = -forces.eval.force.get(i);
            rw[i] = -forces.eval.torque.get(i);
        }
        matrix.solve(&mut rv, &mut rw);
        let mut largest = 0.0_f64;
        for i in 0..n {
            // No torque is applied in a static solve, so the string is not
            // twisted: rotation about the axis is held (with the top or the
            // bit free in torsion it is otherwise a neutral direction that the
            // bit's CG offset would let the iteration wander along).
            let r = forces.eval.rotation[i];
            let mut dth = r.transpose() * rw[i];
            dth.z = 0.0;
            rw[i] = dth;
            largest = largest.max(rv[i].amax()).max(dth.amax() * length_scale);
        }
        anderson::pack(&mut f, |i| (rv[i], rw[i]));
        if pseudo {
            // While contacts come and go dtau does not grow; once they stay
            // as they are, the rest is smooth and it grows by half at least
            // each iteration, up to where the term is negligible beside
            // the regularising mass (1e-8 of it). A contact that keeps
            // changing (one at the edge of touching) is damped by the term
            // instead of flipping the matrix back and forth at full steps.
            let contacts: Vec<bool> = forces.eval.contacts().collect();
            let settled = contacts == last_contacts;
            let ratio = previous / largest;
            let growth = if settled {
                ratio.clamp(1.5, 2.0)
            } else {
                ratio.clamp(0.5, 1.0)
            };
            dtau = (dtau * growth).min(1.0e4 / eps.sqrt());
            previous = largest;
            last_contacts = contacts;
            // Pseudo-time steps are no Newton steps: plain ones, no mixing.
            mixer.reset();
            for (x, f) in x.iter_mut().zip(&f) {
                *x += f;
            }
        } else {
            mixer.update(&mut x, &f);
        }
        anderson::unpack(&x, |i, p, th| {
            pos[i] = p;
            ori[i] = start_ori[i] * cayley(th);
        });
        if !largest.is_finite() || largest > 1.0e3 * chain.length() {
            break;
        }
        if largest < 1.0e-13 * chain.length() {
            for i in 0..n {
                let at_rest = BodyState {
                    position: pos[i],
                    velocity: Vector3::zeros(),
                    orientation: ori[i],
                    omega: Vector3::zeros(),
                };
                state.bodies.set(i, &at_rest);
            }
            return Ok(state);
        }
    }
    Err(StepError::NoEquilibrium(format!(
        "the static iteration did not converge in {MAX_ITERATIONS} iterations \
         (a string free to move axially with unbalanced loads, or one loaded beyond buckling)"
    )))
}

/// The axial preload of the joints and the dead end forces of the current
/// iterate. With mud, lateral stability follows the effective force (true
/// compression less pressure times area): the mud's lateral-surface forces
/// cancel the rest, so the matrix uses the effective force.
fn preload(model: &Model, setup: &LoadSetup, inputs: &Inputs, e: &ForceEval) -> Preload {
    let chain = &model.chain;
    Preload {
        hinge: e
            .hinge_compression
            .iter()
            .enumerate()
            .map(|(j, c)| c - chain.pressure_area(chain.hinge_depth(j)))
            .collect(),
        top_anchor: e.top_anchor_compression - chain.pressure_area(0.0),
        bottom_anchor: e.bottom_anchor_compression - chain.pressure_area(chain.length()),
        top_force: if setup.top_on_hook {
            inputs.hook_load
        } else {
            0.0
        },
        bottom_force: e.bit.wob
            + if setup.bit_axial == BitAxial::Load {
                setup.bit_load
            } else {
                0.0
            },
    }
}
