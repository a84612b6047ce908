//! Builds the Rapier model of the biped: one reduced-coordinate multibody rooted at a fixed boom
//! anchor (boom joint → trunk → hip → thigh → knee → shin, per leg), round-foot colliders and a
//! ground half-plane, placed at a given state.

use rapier2d_f64::prelude::*;

use super::kinematics::{link_angles, shin_length, Coordinates, COORDINATE_COUNT};
use super::params::BipedParams;
use crate::error::{Error, Result};
use crate::gait::Leg;

/// Collision group of the feet: they touch the ground only, never each other.
const FEET_GROUP: Group = Group::GROUP_1;
/// Collision group of the ground.
const GROUND_GROUP: Group = Group::GROUP_2;
/// Collision group of the trunk, thigh and shin capsules: like the feet, they touch the ground
/// only (never each other or the feet), so the broad phase pairs them with the ground alone.
const LINKS_GROUP: Group = Group::GROUP_3;

/// Where one generalised coordinate lives in Rapier's multibody.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RapierCoordinate {
    /// Link (index in the multibody) whose joint holds the coordinate.
    pub link_id: usize,
    /// Component of that joint's coordinate vector (0 = x, 1 = y, 2 = angle).
    pub component: usize,
    /// Index in the multibody's generalised velocity vector.
    pub dof: usize,
    /// `+1` or `−1`: our convention relative to Rapier's (knee flexion is a clockwise turn of
    /// the shin, Rapier's angle is counter-clockwise).
    pub sign: f64,
}

/// The Rapier world of one biped and the handles needed to drive and read it.
pub(crate) struct RapierModel {
    /// Bodies, colliders, joints, pipeline and integration parameters.
    pub world: PhysicsWorld,
    /// The trunk (hip) body, which the boom joint holds.
    pub trunk: RigidBodyHandle,
    /// Thigh bodies, `[left, right]`.
    pub thighs: [RigidBodyHandle; 2],
    /// Shin bodies, `[left, right]`.
    pub shins: [RigidBodyHandle; 2],
    /// The multibody holding all links.
    pub multibody: MultibodyIndex,
    /// Where each of `q`'s coordinates lives; `None` for the hip's x and y while hanging.
    pub coordinates: [Option<RapierCoordinate>; COORDINATE_COUNT],
}

/// Pose of a link whose frame origin is at `origin`, hanging at absolute angle `angle`.
fn link_pose(origin: [f64; 2], angle: f64) -> Pose {
    Pose {
        rotation: Rotation::new(angle),
        translation: Vector::new(origin[0], origin[1]),
    }
}

/// A dynamic body with exactly the given mass properties (its colliders have zero density).
fn link_body(pose: Pose, com_below_origin: f64, mass: f64, inertia: f64) -> RigidBodyBuilder {
    RigidBodyBuilder::dynamic()
        .pose(pose)
        .additional_mass_properties(MassProperties::new(
            Vector::new(0.0, -com_below_origin),
            mass,
            inertia,
        ))
        .can_sleep(false)
}

/// Builds the model at state `(q, qd)` (our conventions). In hanging mode the boom joint is
/// locked with the hip at `(q[0], q[1])` and `qd[0..2]` are ignored.
pub(crate) fn build(
    params: &BipedParams,
    hanging: bool,
    q: &Coordinates,
    qd: &Coordinates,
) -> Result<RapierModel> {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, -params.gravity_m_s2);
    configure_integration(&mut world.integration_parameters, params);

    let ground = world.insert_body(RigidBodyBuilder::fixed());
    world.insert_collider(
        ColliderBuilder::new(SharedShape::halfspace(Vector::Y))
            .friction(params.ground_friction)
            .collision_groups(InteractionGroups::new(
                GROUND_GROUP,
                FEET_GROUP.union(LINKS_GROUP),
                InteractionTestMode::And,
            )),
        Some(ground),
    );

    let hip = [q[0], q[1]];
    let boom_anchor = world.insert_body(RigidBodyBuilder::fixed());
    let trunk = world.insert_body(link_body(
        link_pose(hip, 0.0),
        -params.trunk_com_above_hip_m,
        params.trunk_mass_kg,
        params.trunk_inertia_kg_m2,
    ));
    // The boom's vertical mass has weight too (its inertia is the joint's armature, below).
    // Rapier keeps user forces from step to step.
    world.bodies[trunk].add_force(
        Vector::new(0.0, -params.boom_vertical_mass_kg * params.gravity_m_s2),
        true,
    );
    insert_link_collider(&mut world, trunk, [0.0, params.trunk_length_m], params);
    let boom_joint = if hanging {
        GenericJointBuilder::new(JointAxesMask::LOCKED_FIXED_AXES)
            .local_anchor1(Vector::new(hip[0], hip[1]))
            .build()
    } else {
        // Hip x and y free, pitch locked: the joint's own locked axis, because Rapier does not
        // honour a body's `LockedAxes` on multibody links.
        GenericJointBuilder::new(JointAxesMask::ANG_X).build()
    };
    let boom = insert_joint(&mut world, boom_anchor, trunk, boom_joint)?;

    let mut thighs = [trunk; 2];
    let mut shins = [trunk; 2];
    let mut joints = [boom; 4];
    for leg in Leg::BOTH {
        let (thigh_angle, shin_angle) = link_angles(q, leg);
        let knee = [
            hip[0] + params.thigh_length_m * libm::sin(thigh_angle),
            hip[1] - params.thigh_length_m * libm::cos(thigh_angle),
        ];
        let thigh = world.insert_body(link_body(
            link_pose(hip, thigh_angle),
            params.thigh_com_from_hip_m,
            params.thigh_mass_kg,
            params.thigh_inertia_kg_m2,
        ));
        let shin = world.insert_body(link_body(
            link_pose(knee, shin_angle),
            params.shin_com_from_knee_m,
            params.shin_mass_kg,
            params.shin_inertia_kg_m2,
        ));
        insert_link_collider(&mut world, thigh, [0.0, -params.thigh_length_m], params);
        // The shin's capsule stops a foot radius plus its own radius above the foot's centre:
        // a foot on the ground keeps it out of Rapier's contact prediction distance.
        let shin_capsule_end =
            (shin_length(params, leg) - params.foot_radius_m - params.link_radius_m).max(0.0);
        insert_link_collider(&mut world, shin, [0.0, -shin_capsule_end], params);
        world.insert_collider(
            ColliderBuilder::ball(params.foot_radius_m)
                .translation(Vector::new(0.0, -shin_length(params, leg)))
                .density(0.0)
                .friction(params.ground_friction)
                .collision_groups(InteractionGroups::new(
                    FEET_GROUP,
                    GROUND_GROUP,
                    InteractionTestMode::And,
                )),
            Some(shin),
        );
        let hip_joint = RevoluteJointBuilder::new().build();
        let knee_joint = RevoluteJointBuilder::new()
            .local_anchor1(Vector::new(0.0, -params.thigh_length_m))
            .build();
        let index = leg.index();
        joints[2 * index] = insert_joint(&mut world, trunk, thigh, hip_joint)?;
        joints[2 * index + 1] = insert_joint(&mut world, thigh, shin, knee_joint)?;
        thighs[index] = thigh;
        shins[index] = shin;
    }

    let multibody = world
        .multibody_joints
        .rigid_body_link(trunk)
        .map(|link| link.multibody)
        .ok_or_else(|| internal("the trunk is not a multibody link"))?;
    // A freshly inserted root counts as free (3 dofs) until forward kinematics sees that its
    // body is fixed; do that first so that the dof indices located below are final.
    world
        .multibody_joints
        .get_multibody_mut(multibody)
        .ok_or_else(|| internal("the multibody is missing"))?
        .forward_kinematics(&world.bodies, true);
    let coordinates = locate_coordinates(
        &world,
        hanging,
        [boom, joints[0], joints[1], joints[2], joints[3]],
    )?;
    let mut model = RapierModel {
        world,
        trunk,
        thighs,
        shins,
        multibody,
        coordinates,
    };
    configure_dofs(&mut model, params)?;
    place(&mut model, q, qd)?;
    Ok(model)
}

/// Integration settings: the parameter set's time step and solver iterations; contact
/// recycling off, because it keeps a rolling foot's contact points for up to 5 cm of motion.
fn configure_integration(integration: &mut IntegrationParameters, params: &BipedParams) {
    integration.dt = params.timestep_s;
    // Validated as a whole number in 1..=64, so the conversion is exact.
    integration.num_solver_iterations = params.solver_iterations as usize;
    integration.contact_recycling = false;
}

/// A massless capsule of radius `params.link_radius_m` from `body`'s frame origin (the link's
/// joint) to `end` in its frame, colliding with the ground only, with the feet's friction.
fn insert_link_collider(
    world: &mut PhysicsWorld,
    body: RigidBodyHandle,
    end: [f64; 2],
    params: &BipedParams,
) {
    let (start, end) = (Vector::ZERO, Vector::new(end[0], end[1]));
    world.insert_collider(
        ColliderBuilder::capsule_from_endpoints(start, end, params.link_radius_m)
            .density(0.0)
            .friction(params.ground_friction)
            .collision_groups(InteractionGroups::new(
                LINKS_GROUP,
                GROUND_GROUP,
                InteractionTestMode::And,
            )),
        Some(body),
    );
}

fn insert_joint(
    world: &mut PhysicsWorld,
    parent: RigidBodyHandle,
    child: RigidBodyHandle,
    joint: impl Into<GenericJoint>,
) -> Result<MultibodyJointHandle> {
    world
        .insert_multibody_joint(parent, child, joint)
        .ok_or_else(|| internal("Rapier refused a multibody joint"))
}

/// An error for a broken internal invariant of the model (never caused by user input).
fn internal(detail: &str) -> Error {
    Error::SimulationDiverged {
        time_s: 0.0,
        detail: format!("internal model error: {detail}"),
    }
}

/// Finds, for each of `q`'s coordinates, the link, component and dof that hold it.
/// `joints` is `[boom, hip_L, knee_L, hip_R, knee_R]`.
fn locate_coordinates(
    world: &PhysicsWorld,
    hanging: bool,
    joints: [MultibodyJointHandle; 5],
) -> Result<[Option<RapierCoordinate>; COORDINATE_COUNT]> {
    let locate = |handle: MultibodyJointHandle, component: usize, dof_offset: usize, sign: f64| {
        let (body, link_id) = world
            .multibody_joints
            .get(handle)
            .ok_or_else(|| internal("a joint handle is missing"))?;
        let link = body
            .link(link_id)
            .ok_or_else(|| internal("a link id is missing"))?;
        Ok::<_, Error>(RapierCoordinate {
            link_id,
            component,
            dof: link.assembly_id() + dof_offset,
            sign,
        })
    };
    let boom = joints[0];
    Ok([
        if hanging {
            None
        } else {
            Some(locate(boom, 0, 0, 1.0)?)
        },
        if hanging {
            None
        } else {
            Some(locate(boom, 1, 1, 1.0)?)
        },
        Some(locate(joints[1], 2, 0, 1.0)?),
        Some(locate(joints[2], 2, 0, -1.0)?),
        Some(locate(joints[3], 2, 0, 1.0)?),
        Some(locate(joints[4], 2, 0, -1.0)?),
    ])
}

/// Sets joint damping (hips, knees), boom friction and the boom's added masses (armature).
fn configure_dofs(model: &mut RapierModel, params: &BipedParams) -> Result<()> {
    let coordinates = model.coordinates;
    let body = model
        .world
        .multibody_joints
        .get_multibody_mut(model.multibody)
        .ok_or_else(|| internal("the multibody is missing"))?;
    let added_mass = [params.boom_horizontal_mass_kg, params.boom_vertical_mass_kg];
    for (index, coordinate) in coordinates.iter().enumerate() {
        let Some(coordinate) = coordinate else {
            continue;
        };
        if index < 2 {
            body.damping_mut()[coordinate.dof] = params.boom_viscous_friction_n_s_m;
            body.armature_mut()[coordinate.dof] = added_mass[index];
        } else {
            body.damping_mut()[coordinate.dof] = params.joint_damping_n_m_s_rad;
        }
    }
    Ok(())
}

/// Writes `(q, qd)` into the freshly built multibody (whose coordinates are all zero, so the
/// displacement lands exactly on `q`) and moves the bodies there.
fn place(model: &mut RapierModel, q: &Coordinates, qd: &Coordinates) -> Result<()> {
    let body = model
        .world
        .multibody_joints
        .get_multibody_mut(model.multibody)
        .ok_or_else(|| internal("the multibody is missing"))?;
    let mut displacement = vec![0.0; body.ndofs()];
    for (index, coordinate) in model.coordinates.iter().enumerate() {
        if let Some(coordinate) = coordinate {
            displacement[coordinate.dof] = coordinate.sign * q[index];
            body.generalized_velocity_mut()[coordinate.dof] = coordinate.sign * qd[index];
        }
    }
    body.apply_displacements(&displacement);
    body.forward_kinematics(&model.world.bodies, false);
    body.update_rigid_bodies(&mut model.world.bodies, true);
    Ok(())
}
