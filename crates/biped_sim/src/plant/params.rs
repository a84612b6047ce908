//! [`BipedParams`]: every physical value of the simulated robot, declared once with its unit,
//! default, range and the reason for its value ([`crate::settings`]), enumerable as entries so
//! that Python can read and override them as a dict.

use crate::error::{Error, Result};
use crate::settings::{settings, Range};

/// Ground friction coefficient of the "metal surface" the paper's robot also walked on (§IV,
/// Fig. 10): steel on rubber-soled feet slips at roughly μ ≈ 0.3, against 0.8 for the default
/// floor. Set `ground_friction` to this value (or use [`BipedParams::on_metal`]).
pub const METAL_GROUND_FRICTION: f64 = 0.3;

settings! {
    /// Physical and numerical parameters of the simulated five-link biped on its boom.
    ///
    /// Table I of the paper gives masses, lengths and inertias; every other value is a
    /// choice, documented on its field. Conventions: SI units, x forward, y up, the ground
    /// is the line y = 0. Construct with [`Default::default`] (the paper's robot), change
    /// fields or call [`BipedParams::set`], then [`BipedParams::validate`] (the plant
    /// validates again on construction).
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct BipedParams {
        /// Trunk mass (Table I).
        trunk_mass_kg: f64 = 2.0, unit "kg", range Range::Above(0.0);
        /// Trunk length (Table I); the trunk is a short block on top of the hip.
        trunk_length_m: f64 = 0.01, unit "m", range Range::Above(0.0);
        /// Trunk moment of inertia about its centre of mass (Table I). Irrelevant while the boom
        /// locks the pitch, kept for completeness.
        trunk_inertia_kg_m2: f64 = 1.0e-4, unit "kg*m^2", range Range::Above(0.0);
        /// Height of the trunk's centre of mass above the hip: the middle of its 0.01 m length (Table
        /// I gives none). With pitch locked it only shifts the potential energy by a constant.
        trunk_com_above_hip_m: f64 = 0.005, unit "m", range Range::AtLeast(0.0);
        /// Thigh mass (Table I).
        thigh_mass_kg: f64 = 0.64, unit "kg", range Range::Above(0.0);
        /// Thigh length, hip to knee (Table I).
        thigh_length_m: f64 = 0.2, unit "m", range Range::Above(0.0);
        /// Thigh moment of inertia about its centre of mass (Table I).
        thigh_inertia_kg_m2: f64 = 6.9e-4, unit "kg*m^2", range Range::Above(0.0);
        /// Distance from the hip to the thigh's centre of mass (Table I gives none). Table I's
        /// inertia is a third of a uniform rod's (m·l²/12 = 2.1e-3), so the mass is concentrated,
        /// and the paper uses the hip as the body position because the robot's centre of mass is
        /// "nearly coincident with the hips": a knee actuator mounted high on the thigh, a quarter
        /// of the way down.
        thigh_com_from_hip_m: f64 = 0.05, unit "m", range Range::AtLeast(0.0);
        /// Shin mass (Table I).
        shin_mass_kg: f64 = 0.15, unit "kg", range Range::Above(0.0);
        /// Shin length, knee to the centre of the round foot (Table I).
        shin_length_m: f64 = 0.2, unit "m", range Range::Above(0.0);
        /// Shin moment of inertia about its centre of mass (Table I).
        shin_inertia_kg_m2: f64 = 1.4e-4, unit "kg*m^2", range Range::Above(0.0);
        /// Distance from the knee to the shin's centre of mass (Table I gives none): mid-length, as
        /// the shin carries no actuator and the foot is a light shell.
        shin_com_from_knee_m: f64 = 0.1, unit "m", range Range::AtLeast(0.0);
        /// Radius of the round foot, a circle centred at the shin's end (the paper's feet are round,
        /// size not given). 3 cm puts the hip of a straight leg at 0.43 m and of the nominal stance
        /// leg (knee flexed 12°, leg within ±15° of vertical) at 0.414-0.428 m: at least 3.4 cm above
        /// the 0.38 m fall height.
        foot_radius_m: f64 = 0.03, unit "m", range Range::Above(0.0);
        /// Coulomb friction coefficient between feet and ground: rubber soles on a floor. Use
        /// `METAL_GROUND_FRICTION` (0.3) for the paper's metal surface.
        ground_friction: f64 = 0.8, unit "1", range Range::AtLeast(0.0);
        /// Gravitational acceleration, pointing to −y.
        gravity_m_s2: f64 = 9.81, unit "m/s^2", range Range::AtLeast(0.0);
        /// Physics and control time step: the paper's Δt = 1 ms.
        timestep_s: f64 = 0.001, unit "s", range Range::Closed(TIMESTEP_RANGE_S.0, TIMESTEP_RANGE_S.1);
        /// Viscous damping of the hip and knee joints. Zero on purpose: Rapier's multibody joints
        /// default to 0.1 N·m·s/rad, and the paper's PD servo (eq. 11) already supplies b = 0.1.
        joint_damping_n_m_s_rad: f64 = 0.0, unit "N*m*s/rad", range Range::AtLeast(0.0);
        /// Hip flexion limit, lower end (extension): the hardware driver's stop (`RobotLimits`,
        /// python/pmrl/hardware/safety.py). Beyond it the soft stop pushes back (see
        /// `joint_stop_stiffness_n_m_rad`); within it the joint is free.
        hip_min_rad: f64 = -1.6, unit "rad", range Range::Below(0.0);
        /// Hip flexion limit, upper end: the hardware driver's stop.
        hip_max_rad: f64 = 1.6, unit "rad", range Range::Above(0.0);
        /// Knee flexion limit, lower end (hyperextension): the hardware driver's stop.
        knee_min_rad: f64 = -0.4, unit "rad", range Range::Below(0.0);
        /// Knee flexion limit, upper end (folded shin): the hardware driver's stop.
        knee_max_rad: f64 = 2.4, unit "rad", range Range::Above(0.0);
        /// Stiffness of the soft joint stops: a joint beyond its limit by δ gets a restoring torque
        /// k·δ (MuJoCo-style soft limit, applied only beyond the limit, so a gait that never
        /// reaches a limit is bit-identical to one without stops). 200 N·m/rad holds the walking
        /// servo's torques (9 N·m/rad × 0.5 rad) within 0.03 rad of the stop. The stop's torque is
        /// explicit (computed from the state before the step), so it must stay stable on the
        /// lightest effective inertia, a free-hanging shin about its knee (I ≈ 4e-4 kg·m²,
        /// measured): ω·Δt = √(k/I)·Δt ≈ 0.7, below the explicit limit of 2.
        joint_stop_stiffness_n_m_rad: f64 = 200.0, unit "N*m/rad", range Range::AtLeast(0.0);
        /// Damping of the soft joint stops, acting only beyond the limit and only to push the joint
        /// back (the stop never pulls). 0.2 N·m·s/rad is about 0.35 of critical damping of the stop
        /// stiffness on that shin (2√(k·I) ≈ 0.57), and b·Δt/I ≈ 0.5 stays well below the explicit
        /// limit of 2 (at 1 N·m·s/rad a shin arriving at 80 rad/s bounced off the stop faster than
        /// it came).
        joint_stop_damping_n_m_s_rad: f64 = 0.2, unit "N*m*s/rad", range Range::AtLeast(0.0);
        /// Collision radius of the trunk, thighs and shins (capsules along each link; the feet
        /// are the round foot circles). They touch only the ground, so a limp robot lies on the
        /// floor instead of sinking through it. The shin's capsule ends this far plus one foot
        /// radius above the foot's centre, so that while a foot is on the ground its shin stays
        /// out of Rapier's 2 cm contact prediction and the walking contacts are those of the feet
        /// alone. 1.5 cm: a slim aluminium link.
        link_radius_m: f64 = 0.015, unit "m", range Range::Above(0.0);
        /// Divergence bound on each joint speed: a step ending faster than this is refused with an
        /// error (a physical robot's joints stay below 30 rad/s; a fall reaches about 20 rad/s).
        /// Only a torque far beyond any servo's, or a broken configuration, gets there.
        max_joint_speed_rad_s: f64 = 200.0, unit "rad/s", range Range::Above(0.0);
        /// Divergence bound on the hip's speed: free fall from the standing height reaches 3 m/s,
        /// a fast walk 1 m/s; 20 m/s can only come from a diverging simulation.
        max_hip_speed_m_s: f64 = 20.0, unit "m/s", range Range::Above(0.0);
        /// Boom: mass added to the horizontal motion of the hip only (the boom arm's inertia about
        /// its vertical axis divided by the radius squared). Zero: the paper's simulation has no boom
        /// dynamics.
        boom_horizontal_mass_kg: f64 = 0.0, unit "kg", range Range::AtLeast(0.0);
        /// Boom: mass added to the vertical motion of the hip, with its weight (an uncounterbalanced
        /// boom arm's share of mass at the hip). Zero in the paper's simulation.
        boom_vertical_mass_kg: f64 = 0.0, unit "kg", range Range::AtLeast(0.0);
        /// Boom: viscous friction of its bearings, as a force −c·v on the hip's horizontal and
        /// vertical motion.
        boom_viscous_friction_n_s_m: f64 = 0.0, unit "N*s/m", range Range::AtLeast(0.0);
        /// Boom: left/right asymmetry, as extra length of the right shin (positive: right leg
        /// longer). A boom makes the robot walk on a circle with its legs at different radii, so the
        /// two halves of the cycle differ (why the paper learns two maps); in the plane this is
        /// modelled as one leg being effectively longer.
        boom_right_shin_extra_length_m: f64 = 0.0, unit "m", range Range::Finite;
        /// Hanging mode: height at which the hip is pinned by default (straight legs clear the
        /// ground by 0.17 m).
        hanging_hip_height_m: f64 = 0.6, unit "m", range Range::Above(0.0);
        /// A foot is in contact when the lowest point of its circle is at most this high above the
        /// ground. Rapier keeps a loaded foot within a fraction of a millimetre of y = 0 (soft
        /// contact), and a foot arriving at ≥ 0.1 m/s crosses 0.1 mm in less than one 1 ms step, so
        /// touchdown is flagged in the step of geometric contact or the one before.
        contact_height_tolerance_m: f64 = 1.0e-4, unit "m", range Range::AtLeast(0.0);
        /// Rapier solver iterations (substeps) per time step. Numerical, not physical, but it
        /// changes trajectories, so it lives here. 1 keeps 1 kHz contact stiff enough for walking
        /// and is the fastest (see benches/).
        solver_iterations: f64 = 1.0, unit "1", range Range::Closed(SOLVER_ITERATIONS_RANGE.0, SOLVER_ITERATIONS_RANGE.1);
    }
}

/// Shortest and longest allowed [`BipedParams::timestep_s`], s: below 0.1 ms a simulated
/// minute would take hours of computing.
const TIMESTEP_RANGE_S: (f64, f64) = (1.0e-4, 0.01);

/// Smallest and largest allowed [`BipedParams::solver_iterations`].
const SOLVER_ITERATIONS_RANGE: (f64, f64) = (1.0, 64.0);

impl BipedParams {
    /// The paper's robot on its metal surface (§IV): the defaults with
    /// `ground_friction = METAL_GROUND_FRICTION`.
    pub fn on_metal() -> Self {
        Self {
            ground_friction: METAL_GROUND_FRICTION,
            ..Self::default()
        }
    }

    /// The right shin's length, m: `shin_length_m + boom_right_shin_extra_length_m`.
    pub fn right_shin_length_m(&self) -> f64 {
        self.shin_length_m + self.boom_right_shin_extra_length_m
    }

    /// Checks every value against its declared range, then the relations between them (centres
    /// of mass on their links, the foot inside the shin, the link inside the foot, a whole
    /// number of solver iterations), reporting the first bad one by name.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the parameter, its value and the accepted range.
    pub fn validate(&self) -> Result<()> {
        self.check_ranges()?;
        self.validate_geometry()?;
        self.validate_joint_limits()?;
        if self.solver_iterations.fract() != 0.0 {
            return Err(Error::invalid(
                "solver_iterations",
                self.solver_iterations,
                "a whole number from 1 to 64",
            ));
        }
        Ok(())
    }

    /// The link radius below the foot radius (each joint's range around the standing posture, 0
    /// rad in it, is its declared range).
    fn validate_joint_limits(&self) -> Result<()> {
        if self.link_radius_m >= self.foot_radius_m {
            return Err(Error::invalid(
                "link_radius_m",
                self.link_radius_m,
                &format!("less than foot_radius_m = {} m", self.foot_radius_m),
            ));
        }
        Ok(())
    }

    /// The soft-stop range `[min, max]` of each joint, rad, in `[hip_L, knee_L, hip_R, knee_R]`
    /// order.
    pub fn joint_limits_rad(&self) -> [[f64; 2]; 4] {
        let hip = [self.hip_min_rad, self.hip_max_rad];
        let knee = [self.knee_min_rad, self.knee_max_rad];
        [hip, knee, hip, knee]
    }

    /// Centres of mass on their links, the foot inside the shortest shin, a tolerance smaller
    /// than the foot.
    fn validate_geometry(&self) -> Result<()> {
        let along_links = [
            (
                "trunk_com_above_hip_m",
                self.trunk_com_above_hip_m,
                self.trunk_length_m,
            ),
            (
                "thigh_com_from_hip_m",
                self.thigh_com_from_hip_m,
                self.thigh_length_m,
            ),
            (
                "shin_com_from_knee_m",
                self.shin_com_from_knee_m,
                self.shin_length_m,
            ),
        ];
        for (name, value, length) in along_links {
            if value > length {
                return Err(Error::invalid(
                    name,
                    value,
                    &format!("a point on its link, at most its length {length} m"),
                ));
            }
        }
        let shortest_shin = self.shin_length_m.min(self.right_shin_length_m());
        if self.foot_radius_m >= shortest_shin {
            return Err(Error::invalid(
                "foot_radius_m",
                self.foot_radius_m,
                &format!("less than the shortest shin length {shortest_shin} m"),
            ));
        }
        if self.right_shin_length_m() < self.shin_com_from_knee_m {
            return Err(Error::invalid(
                "boom_right_shin_extra_length_m",
                self.boom_right_shin_extra_length_m,
                "a right shin still longer than shin_com_from_knee_m",
            ));
        }
        if self.contact_height_tolerance_m >= self.foot_radius_m {
            return Err(Error::invalid(
                "contact_height_tolerance_m",
                self.contact_height_tolerance_m,
                "less than foot_radius_m",
            ));
        }
        Ok(())
    }
}
