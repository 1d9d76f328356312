//! Lumped parameters of the reduced-order models (Table 3.1 of the dissertation)
//! and the two parameter tables it ships (Tables 3.2 and 3.3).

use serde::{Deserialize, Serialize};

/// Lumped parameters shared by every reduced-order model.
///
/// Symbols follow Table 3.1 of the dissertation. SI units throughout.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RomParams {
    /// Mass of the rotor (bottom disc, "Section II") `m` \[kg\].
    pub m: f64,
    /// Unbalanced point mass on the rotor `m_b` \[kg\].
    pub m_b: f64,
    /// Distance of the unbalanced mass from the rotor centre `e` \[m\].
    pub e: f64,
    /// Moment of inertia of the stator (top disc) about the drive axis `I1` \[kg m^2\].
    pub i1: f64,
    /// Moment of inertia of the rotor about its axis `I2` \[kg m^2\].
    pub i2: f64,
    /// Moment of inertia of the rotor about a diameter (tilt) `I3` \[kg m^2\], 5-DOF model only.
    pub i3: f64,
    /// Radial bending stiffness `K_r` \[N/m\].
    pub k_r: f64,
    /// Tangential bending stiffness `K_t` \[N/m\].
    pub k_t: f64,
    /// Torsional stiffness of the rod `K_tor` \[N m/rad\].
    pub k_tor: f64,
    /// Radial contact stiffness of the shell `K_p` \[N/m\].
    pub k_p: f64,
    /// Inner diameter of the outer shell `D` \[m\].
    pub shell_diameter: f64,
    /// Diameter of the rotor `d` \[m\].
    pub rotor_diameter: f64,
    /// Rest position of the rotor centre, the bent rod's free end `rho0` \[m\].
    pub rho0: f64,
    /// Viscous damping of the radial bending coordinate `c_r` \[N s/m\] (0 in the dissertation).
    pub c_r: f64,
    /// Viscous damping of the tangential bending coordinate `c_t` \[N s/m\] (0 in the dissertation).
    pub c_t: f64,
    /// Viscous damping of the torsion `c_tor` \[N m s/rad\] (0 in the dissertation).
    pub c_tor: f64,
    /// What only the tilting-disc models (`rom.tilt6`, `rom.tilt5`) read: the
    /// rod's length and clamp, the disc's thickness, the imbalance's height,
    /// the rod's weight and gravity. Absent from a file: the lab rig's.
    #[serde(default)]
    pub tilt: TiltParams,
}

/// Parameters of the tilting-disc models beyond the lumped ones (`docs/equations.md`,
/// `rom.tilt6`). With [`RomParams::k_r`] (`k_t`) read as the rod's static tip
/// stiffness without gravity, the tip free to tilt, they fix the rod's 2 x 2
/// stiffness matrix per plane (a cantilever of this length, its `EI` from
/// `1/k_r = L^3/(3 EI) + L^2 c_s`); the disc's diametral inertia is
/// [`RomParams::i3`] and its polar one [`RomParams::i2`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TiltParams {
    /// Rod length `L` from the clamp to the disc's centre \[m\].
    pub rod_length: f64,
    /// Rotational compliance of the clamp in bending `c_s` \[rad/(N m)\]
    /// (0: a rigid clamp).
    pub clamp_compliance: f64,
    /// Thickness `h` of the disc: its two rim edges lie `h/2` above and below
    /// its centre along its axis \[m\].
    pub disc_thickness: f64,
    /// Height `h_b` of the unbalanced mass above the disc's mid-plane, along
    /// its axis \[m\].
    pub imbalance_height: f64,
    /// Mass of the rod \[kg\]: only its weight counts (it tensions the rod).
    pub rod_mass: f64,
    /// Gravity `g` along -z \[m/s^2\] (0: no gravity).
    pub gravity: f64,
}

impl TiltParams {
    /// The lab rig's ([`crate::rig::Rig::lab`]): a 0.885 m rod on a rigid
    /// clamp, a 0.708 kg aluminium disc of 0.152 m (thickness from its mass,
    /// 14.45 mm), the imbalance on its upper face (`h/2`), the 6.35 mm
    /// aluminium rod's 75.7 g, standard gravity.
    pub const LAB: TiltParams = TiltParams {
        rod_length: 0.885,
        clamp_compliance: 0.0,
        disc_thickness: 1.445_081_816_316_070_1e-2,
        imbalance_height: 7.225_409_081_580_350_4e-3,
        rod_mass: 7.567_359_508_146_694e-2,
        gravity: 9.81,
    };
}

impl Default for TiltParams {
    fn default() -> Self {
        Self::LAB
    }
}

impl RomParams {
    /// Radial clearance between rotor and shell when centred, `delta = (D - d)/2` (eq. 3.22).
    pub fn clearance(&self) -> f64 {
        0.5 * (self.shell_diameter - self.rotor_diameter)
    }

    /// Rotor radius `R = d/2`.
    pub fn rotor_radius(&self) -> f64 {
        0.5 * self.rotor_diameter
    }

    /// Total lateral mass `m + m_b`.
    pub fn lateral_mass(&self) -> f64 {
        self.m + self.m_b
    }

    /// Rotor inertia about its axis including the unbalanced mass, `I2 + m_b e^2`.
    pub fn rotor_inertia(&self) -> f64 {
        self.i2 + self.m_b * self.e * self.e
    }

    /// Rolling backward-whirl ratio `d/(D-d)` (eq. 2.1).
    pub fn backward_whirl_ratio(&self) -> f64 {
        self.rotor_diameter / (self.shell_diameter - self.rotor_diameter)
    }
}

/// A parameter table shipped with the crate, with the drive torque it lists.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParameterTable {
    /// Name as written in scenario files (`table-3.2`, `table-3.3`).
    pub name: &'static str,
    /// The lumped parameters.
    pub params: RomParams,
    /// The motor torque `tau` the table lists \[N m\].
    pub motor_torque: f64,
    /// What the table does not give and we assumed.
    pub assumptions: &'static str,
}

/// Table 3.2 (Melakhessou et al., 2003).
///
/// The table gives no eccentricity `e` and no tilt inertia `I3`; we assume
/// `e = d/4 = 5 mm` (inside the rotor) and `I3 = I2/2` (thin disc).
pub const TABLE_3_2: ParameterTable = ParameterTable {
    name: "table-3.2",
    params: RomParams {
        m: 7.8e-2,
        m_b: 7.8e-3,
        e: 5.0e-3,
        i1: 9.34e-4,
        i2: 1.36e-6,
        i3: 0.68e-6,
        k_r: 1.019e2,
        k_t: 1.0e2,
        k_tor: 1.371,
        k_p: 2.0e6,
        shell_diameter: 2.4e-2,
        rotor_diameter: 2.0e-2,
        rho0: 1.9e-3,
        c_r: 0.0,
        c_t: 0.0,
        c_tor: 0.0,
        tilt: TiltParams {
            rod_length: 0.5,
            clamp_compliance: 0.0,
            disc_thickness: 2.0e-3,
            imbalance_height: 1.0e-3,
            rod_mass: 0.0,
            gravity: 9.81,
        },
    },
    motor_torque: 4.05e-3,
    assumptions: "e = 5 mm (d/4) and I3 = I2/2 are not in Table 3.2 and are assumed; for the tilting-disc models a 0.5 m massless rod on a rigid clamp, a 2 mm disc with the imbalance on its upper face",
};

/// Table 3.3 (the dissertation's lab rig, used for comparison with the experiments).
///
/// The table gives no eccentricity; `e = 0.0635 m` is the value of the
/// experiment (App. C's Matlab code). `I3 = I2/2` (thin disc) is assumed.
pub const TABLE_3_3: ParameterTable = ParameterTable {
    name: "table-3.3",
    params: RomParams {
        m: 7.08e-1,
        m_b: 7.0e-3,
        e: 6.35e-2,
        i1: 5.9e-3,
        i2: 1.9e-3,
        i3: 0.95e-3,
        k_r: 27.2,
        k_t: 27.2,
        k_tor: 4.69,
        k_p: 2.7e5,
        shell_diameter: 1.91e-1,
        rotor_diameter: 1.52e-1,
        rho0: 1.9e-2,
        c_r: 0.0,
        c_t: 0.0,
        c_tor: 0.0,
        tilt: TiltParams::LAB,
    },
    motor_torque: 2.05e-2,
    assumptions: "e = 0.0635 m is taken from App. C; I3 = I2/2 is assumed; the tilting-disc models take the lab rig's rod, disc and gravity (TiltParams::LAB)",
};

/// All shipped tables.
pub const TABLES: [ParameterTable; 2] = [TABLE_3_2, TABLE_3_3];

/// Looks a shipped table up by its scenario name.
pub fn table(name: &str) -> Option<&'static ParameterTable> {
    TABLES.iter().find(|t| t.name == name)
}
