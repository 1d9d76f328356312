//! The patched Rapier (vendor/rapier3d-f64): its tree assembly of the
//! multibody's augmented mass matrices against Rapier's original dense
//! assembly, kept as `MassMatrixAssembly::Dense`, on random trees (random
//! joint types, frames, poses, velocities, inertias, a kinematic joint, a
//! fixed or a free root), and the plain mass matrix against the kinetic
//! energy of the bodies.

use rapier3d_f64::prelude::*;

/// A small deterministic generator (splitmix64).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [a, b).
    fn uniform(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn vector(&mut self, r: f64) -> Vector {
        Vector::new(
            self.uniform(-r, r),
            self.uniform(-r, r),
            self.uniform(-r, r),
        )
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// The joint kinds of the random trees: revolute and spherical as in the
/// rig, prismatic, cylindrical, fixed and free.
fn random_joint(rng: &mut Rng, spherical_and_revolute_only: bool) -> GenericJoint {
    let cylindrical =
        JointAxesMask::LIN_Y | JointAxesMask::LIN_Z | JointAxesMask::ANG_Y | JointAxesMask::ANG_Z;
    let kinds = [
        JointAxesMask::LOCKED_SPHERICAL_AXES,
        JointAxesMask::LOCKED_REVOLUTE_AXES,
        JointAxesMask::LOCKED_PRISMATIC_AXES,
        cylindrical,
        JointAxesMask::LOCKED_FIXED_AXES,
        JointAxesMask::empty(),
    ];
    let n = if spherical_and_revolute_only {
        2
    } else {
        kinds.len()
    };
    let locked = kinds[rng.below(n)];
    GenericJointBuilder::new(locked)
        .local_frame1(Pose::new(rng.vector(0.3), rng.vector(3.0)))
        .local_frame2(Pose::new(rng.vector(0.3), rng.vector(3.0)))
        .contacts_enabled(false)
        .build()
}

/// Mass, centre of mass and inertia about it (body frame) of a random body.
type Inertial = (f64, Vector, Matrix);

fn random_body(rng: &mut Rng) -> (RigidBodyBuilder, Inertial) {
    let mass = rng.uniform(0.05, 5.0);
    // A random symmetric positive definite inertia: R diag(d) R^T.
    let rot = Rotation::from_scaled_axis(rng.vector(3.0));
    let d = Vector::new(
        rng.uniform(1e-4, 0.1),
        rng.uniform(1e-4, 0.1),
        rng.uniform(1e-4, 0.1),
    );
    let r = Matrix::from_quat(rot);
    let inertia = r * Matrix::from_diagonal(d) * r.transpose();
    let com = rng.vector(0.2);
    let body = RigidBodyBuilder::dynamic()
        .translation(rng.vector(1.0))
        .additional_mass_properties(MassProperties::with_inertia_matrix(com, mass, inertia));
    (body, (mass, com, inertia))
}

/// A random tree of `links` bodies on a fixed ground or a free root, with
/// random generalized coordinates and velocities, kinematics and velocities
/// up to date.
struct Tree {
    bodies: RigidBodySet,
    joints: MultibodyJointSet,
    handle: MultibodyJointHandle,
    inertials: Vec<(RigidBodyHandle, Inertial)>,
}

fn random_tree(seed: u64, links: usize, chain: bool, free_root: bool) -> Tree {
    let mut rng = Rng(seed);
    let mut bodies = RigidBodySet::new();
    let mut joints = MultibodyJointSet::new();
    let mut inertials = Vec::new();
    let root = if free_root {
        let (b, inertial) = random_body(&mut rng);
        let h = bodies.insert(b);
        inertials.push((h, inertial));
        h
    } else {
        bodies.insert(RigidBodyBuilder::fixed())
    };
    let mut handles = vec![root];
    let mut last = None;
    for i in 0..links {
        let parent = if chain {
            handles[i]
        } else {
            handles[rng.below(handles.len())]
        };
        let (b, inertial) = random_body(&mut rng);
        let child = bodies.insert(b);
        inertials.push((child, inertial));
        let joint = random_joint(&mut rng, chain);
        // The first joint of a chain is a kinematic revolute, as the rig's drive.
        let h = if chain && i == 0 {
            let drive = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                .local_frame1(Pose::new(rng.vector(0.3), rng.vector(3.0)))
                .contacts_enabled(false)
                .build();
            joints.insert_kinematic(parent, child, drive, true)
        } else {
            joints.insert(parent, child, joint, true)
        };
        last = h;
        handles.push(child);
    }
    // Mass properties from the additional ones (there are no colliders).
    let colliders = ColliderSet::new();
    for (_, rb) in bodies.iter_mut() {
        rb.recompute_mass_properties_from_colliders(&colliders);
    }
    let handle = last.expect("a tree of at least one joint");
    let (mb, _) = joints.get_mut(handle).expect("multibody");
    mb.forward_kinematics(&bodies, true);
    let ndofs = mb.ndofs();
    let disp: Vec<f64> = (0..ndofs).map(|_| rng.uniform(-1.0, 1.0)).collect();
    mb.apply_displacements(&disp);
    for k in 0..ndofs {
        mb.generalized_velocity_mut()[k] = rng.uniform(-5.0, 5.0);
        mb.damping_mut()[k] = rng.uniform(0.0, 2.0);
    }
    for l in 0..mb.num_links() {
        let link = mb.link_mut(l).expect("link");
        for a in 0..6 {
            link.joint
                .set_spring(a, rng.uniform(0.0, 100.0), rng.uniform(-0.1, 0.1));
        }
    }
    mb.forward_kinematics(&bodies, false);
    mb.update_rigid_bodies(&mut bodies, true);
    mb.update_velocities(&mut bodies);
    Tree {
        bodies,
        joints,
        handle,
        inertials,
    }
}

/// The largest entry difference of the two assemblies, over
/// sqrt(M_ii M_jj) of the plain augmented mass (its entries' natural scale:
/// |M_ij| <= sqrt(M_ii M_jj) for a positive definite M).
fn assembly_difference(tree: &mut Tree, dt: f64) -> (f64, usize, f64) {
    let (mb, _) = tree.joints.get_mut(tree.handle).expect("multibody");
    mb.update_mass_matrix_with(dt, &tree.bodies, MassMatrixAssembly::Dense);
    let (m_dense, acc_dense) = (mb.augmented_mass().clone(), mb.acc_augmented_mass().clone());
    mb.update_mass_matrix_with(dt, &tree.bodies, MassMatrixAssembly::Tree);
    let (m_tree, acc_tree) = (mb.augmented_mass(), mb.acc_augmented_mass());
    let n = m_dense.nrows();
    assert_eq!((m_tree.nrows(), acc_tree.ncols()), (n, n));
    let mut worst: f64 = 0.0;
    for i in 0..n {
        for j in 0..n {
            let scale = (m_dense[(i, i)] * m_dense[(j, j)]).sqrt();
            if scale == 0.0 {
                // The rows and columns of kinematic dofs, moved last, are cleared.
                assert_eq!((m_tree[(i, j)], acc_tree[(i, j)]), (0.0, 0.0));
                assert_eq!((m_dense[(i, j)], acc_dense[(i, j)]), (0.0, 0.0));
                continue;
            }
            worst = worst.max((m_tree[(i, j)] - m_dense[(i, j)]).abs() / scale);
            worst = worst.max((acc_tree[(i, j)] - acc_dense[(i, j)]).abs() / scale);
        }
    }
    // How much the Coriolis and gyroscopic terms weigh (the two matrices differ).
    let coriolis = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .filter(|&(i, j)| m_dense[(i, i)] * m_dense[(j, j)] > 0.0)
        .map(|(i, j)| {
            (acc_dense[(i, j)] - m_dense[(i, j)]).abs() / (m_dense[(i, i)] * m_dense[(j, j)]).sqrt()
        })
        .fold(0.0, f64::max);
    (worst, n, coriolis)
}

#[test]
fn tree_assembly_equals_the_dense_one_on_random_chains() {
    let mut coriolis: f64 = 0.0;
    for seed in 0..40 {
        let links = 2 + (seed as usize * 7) % 24;
        let mut tree = random_tree(seed, links, true, false);
        let dt = [1e-4, 1e-3, 1e-2][seed as usize % 3];
        let (worst, n, c) = assembly_difference(&mut tree, dt);
        coriolis = coriolis.max(c);
        eprintln!(
            "seed {seed}: {links} links, {n} dofs, dt {dt:e}: relative difference {worst:.2e}"
        );
        assert!(
            worst < 1e-12,
            "seed {seed}: {links} links, {n} dofs: relative difference {worst:e}"
        );
    }
    // The linearized Coriolis and gyroscopic terms were compared too.
    eprintln!("chains: largest Coriolis/gyroscopic entry {coriolis:.3e} (relative)");
    assert!(coriolis > 1e-3, "{coriolis}");
}

#[test]
fn tree_assembly_equals_the_dense_one_on_random_trees() {
    let mut coriolis: f64 = 0.0;
    for seed in 100..140 {
        let links = 1 + (seed as usize * 5) % 20;
        let free_root = seed % 2 == 0;
        let mut tree = random_tree(seed, links, false, free_root);
        let (worst, n, c) = assembly_difference(&mut tree, 2e-3);
        coriolis = coriolis.max(c);
        assert!(
            worst < 1e-12,
            "seed {seed}: {links} links, {n} dofs, free root {free_root}: relative difference {worst:e}"
        );
    }
    assert!(coriolis > 1e-3, "{coriolis}");
}

/// `MassMatrixAssembly::TreeRefined` against `Tree`: the plain matrix, and
/// the free accelerations (solved by refinement on the plain matrix's
/// factorization, the Coriolis and gyroscopic products along the tree,
/// against one solve with the full matrix), relative to their largest
/// magnitude; with the velocities up to 5 rad/s and dt up to 1e-2 some
/// cases do not converge and fall back to the full matrix.
/// The third number is how much the Coriolis and gyroscopic terms weigh in
/// the accelerations: |(A_acc - A) a| / |A a| (a solve without them would be
/// off by about that much).
fn refined_difference(
    tree: &mut Tree,
    dt: f64,
    chain: bool,
    mode: MassMatrixAssembly,
) -> (f64, f64, f64) {
    let (mb, _) = tree.joints.get_mut(tree.handle).expect("multibody");
    mb.update_mass_matrix_with(dt, &tree.bodies, MassMatrixAssembly::Tree);
    let m_tree = mb.augmented_mass().clone();
    let acc_tree = mb.acc_augmented_mass().clone();
    mb.update_acceleration(dt, &tree.bodies);
    let a_tree = mb.free_accelerations().clone();
    // The matrices hold the kinematic dofs last: a chain's first dof (its
    // kinematic drive) moves to the end.
    let mut a_r = a_tree.clone();
    if chain {
        let n = a_r.len();
        for i in 0..n - 1 {
            a_r[i] = a_tree[i + 1];
        }
        a_r[n - 1] = a_tree[0];
    }
    let coriolis = ((&acc_tree - &m_tree) * &a_r).amax() / (&m_tree * &a_r).amax();
    mb.update_mass_matrix_with(dt, &tree.bodies, mode);
    let m_refined = mb.augmented_mass().clone();
    assert_eq!(mb.acc_augmented_mass().nrows(), 0);
    mb.update_acceleration(dt, &tree.bodies);
    let a_refined = mb.free_accelerations().clone();
    // The articulated factorization forms no matrix (its solves are
    // compared in `articulated_solves_equal_the_dense_lu_...`).
    let n = m_refined.nrows();
    let mut worst_m: f64 = 0.0;
    for i in 0..n {
        for j in 0..n {
            let scale = (m_tree[(i, i)] * m_tree[(j, j)]).sqrt();
            if scale > 0.0 {
                worst_m = worst_m.max((m_refined[(i, j)] - m_tree[(i, j)]).abs() / scale);
            }
        }
    }
    let scale = a_tree.amax();
    assert!(scale > 0.0);
    ((a_refined - &a_tree).amax() / scale, worst_m, coriolis)
}

#[test]
fn refined_accelerations_equal_the_full_solve_on_random_chains_and_trees() {
    let mut worst: (f64, f64, f64) = (0.0, 0.0, 0.0);
    for seed in 300..360 {
        let chain = seed % 3 != 0;
        let links = 2 + (seed as usize * 7) % 24;
        let mut tree = random_tree(seed, links, chain, !chain && seed % 2 == 0);
        let dt = [1e-4, 1e-3, 1e-2][seed as usize % 3];
        // Rapier's backward Euler in the velocity-dependent forces, and the
        // midpoint rule (half their derivative in the matrix, both paths).
        let theta = [1.0, 0.5][seed as usize % 2];
        tree.joints
            .get_mut(tree.handle)
            .expect("multibody")
            .0
            .set_coriolis_implicitness(theta);
        for mode in [
            MassMatrixAssembly::TreeRefined,
            MassMatrixAssembly::Articulated,
        ] {
            let (a, m, c) = refined_difference(&mut tree, dt, chain, mode);
            assert!(
                a < 1e-10 && m < 1e-12,
                "seed {seed}, {mode:?}, theta {theta}: {links} links, dt {dt:e}: accelerations {a:e}, matrix {m:e}"
            );
            worst = (worst.0.max(a), worst.1.max(m), worst.2.max(c));
        }
    }
    eprintln!(
        "refined: accelerations {:.2e}, matrix {:.2e}; Coriolis terms weigh up to {:.2e}",
        worst.0, worst.1, worst.2
    );
    assert!(worst.2 > 1e-3, "{}", worst.2);
}

/// The articulated-body factorization (`MassMatrixAssembly::Articulated`,
/// no dense matrix) against the LU of Rapier's original dense matrix
/// (`Dense`) on random chains (a kinematic drive first) and trees (free and
/// fixed roots): the solve of a random right-hand side (its residual with
/// the dense matrix, relative to n max(A_ii) |x|, and its difference from
/// the LU's solution), the product A b (relative to n max(A_ii) |b|), and
/// the quadratic forms v^T A b, b^T A b, v^T A v of the velocities v.
/// The kinematic dofs' entries are zero in both.
fn articulated_difference(tree: &mut Tree, dt: f64, seed: u64) -> (f64, f64, f64) {
    let (mb, _) = tree.joints.get_mut(tree.handle).expect("multibody");
    let n = mb.ndofs();
    let mut rng = Rng(seed ^ 0x5EED);
    let b = nalgebra::DVector::from_fn(n, |_, _| rng.uniform(-1.0, 1.0));
    let kinematic: Vec<usize> = mb
        .links()
        .filter(|l| l.joint.kinematic)
        .flat_map(|l| l.assembly_id()..l.assembly_id() + l.joint.ndofs())
        .collect();
    mb.update_mass_matrix_with(dt, &tree.bodies, MassMatrixAssembly::Articulated);
    assert_eq!(mb.augmented_mass().nrows(), 0);
    let mut x = b.clone();
    assert!(mb.solve_augmented_mass(&mut x));
    let product = mb.augmented_mass_product(&b);
    let v = mb.generalized_velocity().into_owned();
    let energy = mb.augmented_mass_energy_terms(&v, &b);
    mb.update_mass_matrix_with(dt, &tree.bodies, MassMatrixAssembly::Dense);
    let energy_dense = mb.augmented_mass_energy_terms(&v, &b);
    for (e, d) in energy.iter().zip(energy_dense) {
        let scale = energy_dense[2].abs().max(energy_dense[1].abs());
        assert!(
            (e - d).abs() <= 1e-13 * scale,
            "energy terms {energy:?} vs {energy_dense:?}"
        );
    }
    let mut x_lu = b.clone();
    assert!(mb.solve_augmented_mass(&mut x_lu));
    let product_dense = mb.augmented_mass_product(&b);
    let mut residual = mb.augmented_mass_product(&x);
    for &k in &kinematic {
        assert_eq!((x[k], x_lu[k]), (0.0, 0.0));
        assert_eq!((product[k], product_dense[k]), (0.0, 0.0));
        residual[k] = b[k];
    }
    let scale = n as f64 * mb.augmented_mass().diagonal().amax();
    let residual = (residual - &b).amax() / (scale * x.amax());
    let solution = (&x - &x_lu).amax() / x_lu.amax();
    let product = (product - product_dense).amax() / (scale * b.amax());
    (residual, solution, product)
}

#[test]
fn articulated_solves_equal_the_dense_lu_on_random_chains_and_trees() {
    let mut worst: (f64, f64, f64) = (0.0, 0.0, 0.0);
    for seed in 500..580 {
        let chain = seed % 2 == 0;
        let links = 2 + (seed as usize * 7) % 29;
        let mut tree = random_tree(seed, links, chain, !chain && seed % 3 != 0);
        let dt = [0.0, 1e-4, 1e-3, 1e-2][seed as usize % 4];
        let (r, x, p) = articulated_difference(&mut tree, dt, seed);
        assert!(
            r < 1e-14 && x < 1e-9 && p < 1e-14,
            "seed {seed}: {links} links, dt {dt:e}: residual {r:e}, solution {x:e}, product {p:e}"
        );
        worst = (worst.0.max(r), worst.1.max(x), worst.2.max(p));
    }
    eprintln!(
        "articulated: residual {:.2e}, solution {:.2e}, product {:.2e}",
        worst.0, worst.1, worst.2
    );
}

/// Independent of both assemblies: at dt = 0 the augmented mass is the mass
/// matrix M, and v^T M v / 2 is the bodies' kinetic energy.
#[test]
fn mass_matrix_gives_the_kinetic_energy() {
    for seed in 200..220 {
        let mut tree = random_tree(seed, 3 + seed as usize % 10, false, seed % 2 == 1);
        let (mb, _) = tree.joints.get_mut(tree.handle).expect("multibody");
        // Spring and damping terms vanish at dt = 0; no armature; no kinematic joint here.
        mb.update_mass_matrix_with(0.0, &tree.bodies, MassMatrixAssembly::Tree);
        let m = mb.augmented_mass().clone();
        let v = mb.generalized_velocity().into_owned();
        let e_matrix = 0.5 * v.dot(&(&m * &v));
        // The bodies' kinetic energy from the inertials they were made with.
        let mut e_bodies = 0.0;
        for (h, (mass, com, inertia)) in &tree.inertials {
            let rb = &tree.bodies[*h];
            let v = rb.velocity_at_point(rb.position() * *com);
            let r = Matrix::from_quat(rb.position().rotation);
            let w = rb.angvel();
            let i_w = r * *inertia * r.transpose() * w;
            e_bodies += 0.5 * mass * v.length_squared() + 0.5 * w.dot(i_w);
        }
        assert!(
            (e_matrix - e_bodies).abs() <= 1e-12 * e_bodies,
            "seed {seed}: {e_matrix} vs {e_bodies}"
        );
        // The articulated factorization's product, from its per-link terms.
        mb.update_mass_matrix_with(0.0, &tree.bodies, MassMatrixAssembly::Articulated);
        let e_articulated = 0.5 * v.dot(&mb.augmented_mass_product(&v));
        assert!(
            (e_articulated - e_bodies).abs() <= 1e-12 * e_bodies,
            "seed {seed}: {e_articulated} vs {e_bodies}"
        );
    }
}

/// The patched pipeline skips the forward kinematics at the start of a step
/// when nothing it reads changed since the last step ended: random chains
/// stepped 200 times with the skip and without it (`set_reuse_kinematics
/// (false)`, the published pipeline) end bit for bit alike, also when the
/// joint coordinates are changed between two steps without running the
/// forward kinematics (the skip must see it).
#[test]
fn reused_kinematics_step_as_the_published_pipeline() {
    for seed in 400..408 {
        let run = |reuse: bool, nudge: bool| -> Vec<u64> {
            let tree = random_tree(seed, 2 + seed as usize % 7, true, false);
            let mut world = PhysicsWorld::new();
            world.gravity = Vector::new(0.0, 0.0, -9.81);
            world.integration_parameters.dt = 1e-3;
            world.bodies = tree.bodies;
            world.multibody_joints = tree.joints;
            let mut bits = Vec::new();
            for k in 0..200 {
                let (mb, _) = world
                    .multibody_joints
                    .get_mut(tree.handle)
                    .expect("multibody");
                if k == 0 {
                    mb.set_reuse_kinematics(reuse);
                }
                if nudge && k == 100 {
                    let shift = vec![0.01; mb.ndofs()];
                    mb.apply_displacements(&shift);
                }
                world.step();
            }
            let (mb, _) = world.multibody_joints.get(tree.handle).expect("multibody");
            for link in mb.links() {
                bits.extend(link.joint.coords().iter().map(|c| c.to_bits()));
                let p = world.bodies[link.rigid_body_handle()]
                    .position()
                    .translation;
                bits.extend([p.x, p.y, p.z].map(f64::to_bits));
            }
            assert!(bits.iter().all(|b| f64::from_bits(*b).is_finite()));
            bits
        };
        for nudge in [false, true] {
            assert_eq!(
                run(true, nudge),
                run(false, nudge),
                "seed {seed}, nudge {nudge}"
            );
        }
        assert_ne!(
            run(true, false),
            run(true, true),
            "seed {seed}: the nudge moved nothing"
        );
    }
}
