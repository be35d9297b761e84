//! Cross-section and segment properties: areas, moments, the shear
//! coefficient of thesis eq 57 and the hinge stiffnesses of thesis Table 2
//! (k_a = EA/l, k_t = kappa A G/l, k_b = EI/l, k_tor = GJ/l).

use crate::params::{SectionParams, StringParams};

/// Properties of the tube's cross-section and material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// Outer and inner radius a, b (m).
    pub outer_radius: f64,
    pub inner_radius: f64,
    /// Steel area A = pi (a^2 - b^2) (m^2).
    pub area: f64,
    /// Second moment of area I = pi (a^4 - b^4) / 4 (m^4).
    pub second_moment: f64,
    /// Polar moment of area J = 2 I (m^4).
    pub polar_moment: f64,
    /// Young's modulus E and shear modulus G (Pa).
    pub youngs_modulus: f64,
    pub shear_modulus: f64,
    /// Density (kg/m^3).
    pub density: f64,
    /// Timoshenko shear coefficient kappa of a hollow circle (thesis eq 57,
    /// Hutchinson 2000).
    pub shear_coefficient: f64,
    /// Mass per metre (kg/m): rho A, or the adjusted mass with tool joints.
    pub linear_density: f64,
    /// Steel area the mud's pressure acts on (m^2): A, or with tool joints
    /// the adjusted mass over the density (the steel they add displaces
    /// mud too, as the buoyancy factor of pipe tables assumes).
    pub displaced_area: f64,
    /// Radius at which it touches the wall (m): the tool joints', else the
    /// tube's.
    pub contact_radius: f64,
    /// Mass per volume of tube (kg/m^3): the density, or the adjusted mass
    /// over the area (what the wave speeds see).
    pub mass_density: f64,
}

impl Section {
    /// The top section of the string (a one-section string's only one).
    pub fn new(p: &StringParams) -> Section {
        Section::of(p.top())
    }

    /// The properties of one section.
    pub fn of(p: &SectionParams) -> Section {
        let a = p.outer_diameter / 2.0;
        let b = p.inner_diameter / 2.0;
        let area = std::f64::consts::PI * (a * a - b * b);
        let second_moment = std::f64::consts::PI * (a.powi(4) - b.powi(4)) / 4.0;
        let nu = p.poisson_ratio;
        let shear_modulus = p
            .shear_modulus
            .unwrap_or(p.youngs_modulus / (2.0 * (1.0 + nu)));
        let (linear_density, displaced_area, mass_density) = match p.mass_per_length {
            Some(m) => (m, m / p.density, m / area),
            None => (p.density * area, area, p.density),
        };
        Section {
            outer_radius: a,
            inner_radius: b,
            area,
            second_moment,
            polar_moment: 2.0 * second_moment,
            youngs_modulus: p.youngs_modulus,
            shear_modulus,
            density: p.density,
            shear_coefficient: shear_coefficient(a, b, nu),
            linear_density,
            displaced_area,
            contact_radius: p.tool_joint_diameter.map_or(a, |d| d / 2.0),
            mass_density,
        }
    }

    /// Mass per metre (kg/m): rho A, or the adjusted mass.
    pub fn mass_per_length(&self) -> f64 {
        self.linear_density
    }

    /// Axial wave speed sqrt(E / rho) (m/s), rho with the tool joints.
    pub fn axial_wave_speed(&self) -> f64 {
        (self.youngs_modulus / self.mass_density).sqrt()
    }

    /// Torsional wave speed sqrt(G / rho) (m/s), rho with the tool joints.
    pub fn torsional_wave_speed(&self) -> f64 {
        (self.shear_modulus / self.mass_density).sqrt()
    }

    /// Bending stiffness EI (N m^2).
    pub fn bending_stiffness(&self) -> f64 {
        self.youngs_modulus * self.second_moment
    }
}

/// Thesis eq 57: the shear coefficient of a hollow circular section with
/// outer radius `a`, inner radius `b` and Poisson's ratio `nu`.
pub fn shear_coefficient(a: f64, b: f64, nu: f64) -> f64 {
    let (a2, b2) = (a * a, b * b);
    let (a4, b4) = (a2 * a2, b2 * b2);
    let num = 6.0 * (a2 + b2).powi(2) * (1.0 + nu).powi(2);
    let den = 7.0 * a4
        + 34.0 * a2 * b2
        + 7.0 * b4
        + nu * (12.0 * a4 + 48.0 * a2 * b2 + 12.0 * b4)
        + nu * nu * (4.0 * a4 + 16.0 * a2 * b2 + 4.0 * b4);
    num / den
}

/// One rigid segment of the chain and the stiffness of the hinge joining
/// two segments (thesis Table 2: the "compliance" column there holds these
/// stiffnesses).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Length l = L / N (m).
    pub length: f64,
    /// Mass m = rho A l (kg).
    pub mass: f64,
    /// Moment of inertia about a transverse axis through the centre of
    /// gravity, m (3 (a^2 + b^2) + l^2) / 12 (kg m^2).
    pub transverse_inertia: f64,
    /// Moment of inertia about the string axis, m (a^2 + b^2) / 2 (kg m^2).
    pub polar_inertia: f64,
    /// k_a = EA / l (N/m).
    pub axial_stiffness: f64,
    /// k_t = kappa A G / l (N/m).
    pub transverse_stiffness: f64,
    /// k_b = EI / l (N m/rad).
    pub bending_stiffness: f64,
    /// k_tor = GJ / l (N m/rad).
    pub torsional_stiffness: f64,
}

impl Segment {
    pub fn new(section: &Section, length: f64) -> Segment {
        let mass = section.mass_per_length() * length;
        let r2 = section.outer_radius.powi(2) + section.inner_radius.powi(2);
        Segment {
            length,
            mass,
            transverse_inertia: mass * (3.0 * r2 + length * length) / 12.0,
            polar_inertia: mass * r2 / 2.0,
            axial_stiffness: section.youngs_modulus * section.area / length,
            transverse_stiffness: section.shear_coefficient * section.area * section.shear_modulus
                / length,
            bending_stiffness: section.youngs_modulus * section.second_moment / length,
            torsional_stiffness: section.shear_modulus * section.polar_moment / length,
        }
    }
}
