//! The part of each pressing support's Jacobian that the curved hole's
//! iteration matrix leaves out, and its product with a Newton correction,
//! so that the step's linear solve can carry it (see `solver`).
//!
//! The matrix (`curved_matrix`) gives an engaged support its push's
//! stiffness k and damping c across the body's axis, the same in every
//! direction, and leaves out friction. The contact's true slopes, at the
//! support point p (arm a from the centre of gravity) with outward normal
//! n, the direction t = round the hole across n, and the wall point q
//! (arm b) where friction acts:
//!
//! - the push -n N, N = k (r - gap) + c n.u: stiffness k along n, the
//!   geometric N / r along t (the normal turns as the point moves round),
//!   damping c along n only. Left over against the matrix:
//!   (N/r - k) t t^T in stiffness, -c t t^T in damping.
//! - friction F = -g(v) s at q, s the sliding velocity (v = |s|) and
//!   g = mu(v) N / sqrt(v^2 + v_r^2): -dF/ds = g (I - n n^T) + v g'(v) s^ s^T
//!   in the wall's plane (a viscous slope mu_s N / v_r where it sticks),
//!   and -dF/dN dN = -(F/N) (k n.dp + c n.du) through the push.
//!
//! Each is a function of the evaluated configuration; the product is
//! taken with the step's scales, S's own (damping h/2, stiffness h^2/4).

use nalgebra::Vector3;

use super::iteration_matrix::Scales;

/// One pressing support's slopes (inertial components).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactSlope {
    pub body: usize,
    /// The support point's and the wall point's arms from the body's
    /// centre of gravity (m).
    pub arm: Vector3<f64>,
    pub wall_arm: Vector3<f64>,
    /// The outward normal, and the direction round the hole across it.
    pub normal: Vector3<f64>,
    pub round: Vector3<f64>,
    /// The push's stiffness and damping along the normal (N/m, N s/m) and
    /// its geometric stiffness round the hole, N / r (N/m).
    pub stiffness: f64,
    pub damping: f64,
    pub geometric: f64,
    /// -dF/ds of the friction at the wall point, g (I - n n^T) +
    /// v g' s^ s^T (N s/m): g, v g' and s^.
    pub friction_g: f64,
    pub friction_vdg: f64,
    pub slide_direction: Vector3<f64>,
    /// The friction per newton of push, F / N.
    pub friction_per_push: Vector3<f64>,
}

impl ContactSlope {
    /// Adds this support's left-out slopes times the correction
    /// (`dv`, `dw`: its body's velocity and inertial angular velocity
    /// corrections) to the body's force and torque rows `fv`, `fw`.
    #[inline]
    pub fn add_product(
        &self,
        s: &Scales,
        dv: &Vector3<f64>,
        dw: &Vector3<f64>,
        fv: &mut Vector3<f64>,
        fw: &mut Vector3<f64>,
    ) {
        let dp = dv + dw.cross(&self.arm);
        let dq = dv + dw.cross(&self.wall_arm);
        let round = s.stiffness * (self.geometric - self.stiffness) - s.damping * self.damping;
        let g_p = self.round * (round * self.round.dot(&dp));
        let dn = (s.stiffness * self.stiffness + s.damping * self.damping) * self.normal.dot(&dp);
        let (n, sd) = (&self.normal, &self.slide_direction);
        let slope =
            (dq - n * n.dot(&dq)) * self.friction_g + sd * (self.friction_vdg * sd.dot(&dq));
        let g_q = slope * s.damping - self.friction_per_push * dn;
        *fv += g_p + g_q;
        *fw += self.arm.cross(&g_p) + self.wall_arm.cross(&g_q);
    }
}
