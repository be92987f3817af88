//! Round trips of the URDF and MJCF exports: the files are parsed back (roxmltree) into
//! plain descriptions, and those are checked against the biped itself.
//!
//! - URDF: a `strider_multibody::Model` is rebuilt from the links and joints alone (the
//!   root link `torso` on a free flyer, as Pinocchio loads it) and its `aba` must equal
//!   `Biped::free_dynamics` at random states to 1e-10 relative.
//! - MJCF: the nested `<body>` tree is walked and every mass, inertia, frame and axis is
//!   compared with `biped.model` to 1e-12, the names with `BODY_NAMES` / `JOINT_NAMES`.
//!
//! Each check is also run on deliberately corrupted descriptions (a flipped axis, swapped
//! axis components, a mirrored offset, swapped inertia entries or names) and must fail
//! there, so a wrong sign or a swapped axis in the exporter cannot pass.

use std::collections::HashMap;

use nalgebra::{DVector, Matrix3, Unit, UnitQuaternion, Vector3, Vector4};
use strider_biped::export::Format;
use strider_biped::{Biped, BipedConfig, Workspace, BODY_NAMES, JOINT_NAMES, NQ, NV};
use strider_multibody::{aba, BodyDesc, Data, Inertia, JointKind, Model, ModelBuilder, SE3};

// ---------------------------------------------------------------------------------------
// Small helpers

fn biped() -> Biped {
    Biped::new(BipedConfig::default()).unwrap()
}

fn floats(s: &str) -> Vec<f64> {
    s.split_whitespace()
        .map(|t| t.parse::<f64>().unwrap_or_else(|e| panic!("{t:?}: {e}")))
        .collect()
}

fn vec3(s: &str) -> Vector3<f64> {
    let f = floats(s);
    assert_eq!(f.len(), 3, "expected 3 numbers in {s:?}");
    Vector3::new(f[0], f[1], f[2])
}

fn attr<'a>(n: roxmltree::Node<'a, '_>, name: &str) -> &'a str {
    n.attribute(name)
        .unwrap_or_else(|| panic!("<{}> has no attribute {name}", n.tag_name().name()))
}

fn child<'a, 'i>(n: roxmltree::Node<'a, 'i>, tag: &str) -> Option<roxmltree::Node<'a, 'i>> {
    n.children()
        .find(|c| c.is_element() && c.tag_name().name() == tag)
}

fn elements<'a, 'i>(
    n: roxmltree::Node<'a, 'i>,
    tag: &'static str,
) -> impl Iterator<Item = roxmltree::Node<'a, 'i>> {
    n.children()
        .filter(move |c| c.is_element() && c.tag_name().name() == tag)
}

/// URDF's roll-pitch-yaw: fixed axes x, then y, then z, i.e. `R = Rz(yaw) Ry(pitch) Rx(roll)`.
/// Written out here rather than taken from nalgebra, so the test does not share the
/// exporter's code path.
fn rpy_matrix(rpy: Vector3<f64>) -> Matrix3<f64> {
    let (sr, cr) = rpy.x.sin_cos();
    let (sp, cp) = rpy.y.sin_cos();
    let (sy, cy) = rpy.z.sin_cos();
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cr, -sr, 0.0, sr, cr);
    let ry = Matrix3::new(cp, 0.0, sp, 0.0, 1.0, 0.0, -sp, 0.0, cp);
    let rz = Matrix3::new(cy, -sy, 0.0, sy, cy, 0.0, 0.0, 0.0, 1.0);
    rz * ry * rx
}

/// Deterministic pseudo-random numbers (splitmix64), uniform in `[-s, s)`.
struct Rng(u64);
impl Rng {
    fn next(&mut self, s: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        let u = (z >> 11) as f64 / (1u64 << 53) as f64;
        s * (2.0 * u - 1.0)
    }
}

/// A generic state: a random unit quaternion, position, joint angles within +-1.2 rad, rates
/// and torques.
fn random_state(r: &mut Rng) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut q = vec![0.0; NQ];
    for x in q.iter_mut().take(3) {
        *x = r.next(1.0);
    }
    let quat = Vector4::new(r.next(1.0), r.next(1.0), r.next(1.0), r.next(1.0)).normalize();
    q[3..7].copy_from_slice(quat.as_slice());
    for x in q.iter_mut().skip(7) {
        *x = r.next(1.2);
    }
    let v: Vec<f64> = (0..NV).map(|_| r.next(2.0)).collect();
    let tau: Vec<f64> = (0..8).map(|_| r.next(5.0)).collect();
    (q, v, tau)
}

fn rel_err(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a - b).amax() / b.amax().max(1e-300)
}

// ---------------------------------------------------------------------------------------
// URDF

#[derive(Clone, Debug)]
struct UrdfLink {
    name: String,
    com: Vector3<f64>,
    com_rpy: Vector3<f64>,
    mass: f64,
    /// ixx ixy ixz iyy iyz izz
    inertia: [f64; 6],
}

#[derive(Clone, Debug)]
struct UrdfJoint {
    name: String,
    kind: String,
    parent: String,
    child: String,
    xyz: Vector3<f64>,
    rpy: Vector3<f64>,
    axis: Vector3<f64>,
    limit: Option<[f64; 2]>,
}

#[derive(Clone, Debug)]
struct Urdf {
    links: Vec<UrdfLink>,
    joints: Vec<UrdfJoint>,
}

fn parse_urdf(text: &str) -> Urdf {
    let doc = roxmltree::Document::parse(text).expect("URDF is well-formed XML");
    let robot = doc.root_element();
    assert_eq!(robot.tag_name().name(), "robot");
    let links = elements(robot, "link")
        .map(|l| {
            let inertial = child(l, "inertial").expect("link has <inertial>");
            let origin = child(inertial, "origin");
            let i = child(inertial, "inertia").expect("<inertia>");
            let g = |k: &str| attr(i, k).parse::<f64>().unwrap();
            UrdfLink {
                name: attr(l, "name").to_string(),
                com: origin.map_or(Vector3::zeros(), |o| {
                    o.attribute("xyz").map_or(Vector3::zeros(), vec3)
                }),
                com_rpy: origin.map_or(Vector3::zeros(), |o| {
                    o.attribute("rpy").map_or(Vector3::zeros(), vec3)
                }),
                mass: attr(child(inertial, "mass").expect("<mass>"), "value")
                    .parse()
                    .unwrap(),
                inertia: [g("ixx"), g("ixy"), g("ixz"), g("iyy"), g("iyz"), g("izz")],
            }
        })
        .collect();
    let joints = elements(robot, "joint")
        .map(|j| {
            let origin = child(j, "origin");
            UrdfJoint {
                name: attr(j, "name").to_string(),
                kind: attr(j, "type").to_string(),
                parent: attr(child(j, "parent").expect("<parent>"), "link").to_string(),
                child: attr(child(j, "child").expect("<child>"), "link").to_string(),
                xyz: origin.map_or(Vector3::zeros(), |o| {
                    o.attribute("xyz").map_or(Vector3::zeros(), vec3)
                }),
                rpy: origin.map_or(Vector3::zeros(), |o| {
                    o.attribute("rpy").map_or(Vector3::zeros(), vec3)
                }),
                // URDF's default axis is x.
                axis: child(j, "axis").map_or(Vector3::x(), |a| vec3(attr(a, "xyz"))),
                limit: child(j, "limit").map(|l| {
                    [
                        attr(l, "lower").parse().unwrap(),
                        attr(l, "upper").parse().unwrap(),
                    ]
                }),
            }
        })
        .collect();
    Urdf { links, joints }
}

/// The model a URDF loader builds: root link `torso` on a free flyer, every other link on
/// its revolute joint, parents before children (siblings in document order). Returns the model and, per generalized joint of
/// the model (body index - 1), its joint's name.
fn model_from_urdf(u: &Urdf, gravity: Vector3<f64>) -> Result<(Model, Vec<String>), String> {
    let link = |name: &str| {
        u.links
            .iter()
            .find(|l| l.name == name)
            .ok_or_else(|| format!("no link {name}"))
    };
    let inertia_of = |l: &UrdfLink| {
        let [xx, xy, xz, yy, yz, zz] = l.inertia;
        let i = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
        let r = rpy_matrix(l.com_rpy);
        Inertia {
            mass: l.mass,
            lever: l.com,
            rotational: r * i * r.transpose(),
        }
    };
    let children: Vec<_> = u.links.iter().map(|l| l.name.clone()).collect();
    let roots: Vec<_> = children
        .iter()
        .filter(|n| !u.joints.iter().any(|j| &j.child == *n))
        .collect();
    if roots.len() != 1 || roots[0] != "torso" {
        return Err(format!("roots {roots:?}, expected [\"torso\"]"));
    }
    let mut b = ModelBuilder::new(gravity);
    let root = b
        .add_body(BodyDesc {
            name: "torso".into(),
            parent: None,
            joint: JointKind::FreeFlyer,
            placement: SE3::identity(),
            inertia: inertia_of(link("torso")?),
        })
        .map_err(|e| e.to_string())?;
    let mut joint_names = Vec::new();
    let mut stack = vec![("torso".to_string(), root)];
    while let Some((name, id)) = stack.pop() {
        let kids: Vec<&UrdfJoint> = u.joints.iter().filter(|j| j.parent == name).collect();
        let mut added = Vec::new();
        for j in kids {
            if j.kind != "revolute" && j.kind != "continuous" {
                return Err(format!("joint {} has type {}", j.name, j.kind));
            }
            let n = j.axis.norm();
            if (n - 1.0).abs() > 1e-12 {
                return Err(format!("joint {} axis {:?} not unit", j.name, j.axis));
            }
            let c = b
                .add_body(BodyDesc {
                    name: j.child.clone(),
                    parent: Some(id),
                    joint: JointKind::Revolute {
                        axis: Unit::new_unchecked(j.axis),
                    },
                    placement: SE3::new(rpy_matrix(j.rpy), j.xyz),
                    inertia: inertia_of(link(&j.child)?),
                })
                .map_err(|e| e.to_string())?;
            joint_names.push(j.name.clone());
            added.push((j.child.clone(), c));
        }
        // Push in reverse so the first child is expanded first.
        stack.extend(added.into_iter().rev());
    }
    // This order is not the biped's (the two hips come first), which the check below
    // handles by mapping coordinates by joint name; every link must be reached.
    let model = b.build().map_err(|e| e.to_string())?;
    if model.nbodies() != u.links.len() {
        return Err(format!(
            "{} links but {} reached from torso",
            u.links.len(),
            model.nbodies()
        ));
    }
    Ok((model, joint_names))
}

/// Largest relative difference between the rebuilt model's `aba` and `free_dynamics` over
/// 10 random states (coordinates mapped by joint name), or an error if it cannot be built.
fn urdf_aba_mismatch(u: &Urdf, biped: &Biped) -> Result<f64, String> {
    let (model, names) = model_from_urdf(u, biped.model.gravity)?;
    // perm[k] = index in JOINT_NAMES of the rebuilt model's k-th joint.
    let perm: Vec<usize> = names
        .iter()
        .map(|n| {
            JOINT_NAMES
                .iter()
                .position(|m| m == n)
                .ok_or_else(|| format!("unknown joint {n}"))
        })
        .collect::<Result<_, _>>()?;
    if perm.len() != 8 {
        return Err(format!("{} joints, expected 8", perm.len()));
    }
    let mut ws = Workspace::new(biped);
    let mut data = Data::new(&model);
    let mut r = Rng(2024);
    let mut worst: f64 = 0.0;
    for _ in 0..10 {
        let (q, v, tau) = random_state(&mut r);
        let expected = biped.free_dynamics(&mut ws, &q, &v, &tau).unwrap().clone();
        let mut qm = DVector::from_column_slice(&q[..7]).resize_vertically(7 + 8, 0.0);
        let mut vm = DVector::from_column_slice(&v[..6]).resize_vertically(6 + 8, 0.0);
        let mut taum = DVector::zeros(14);
        for (k, &j) in perm.iter().enumerate() {
            qm[7 + k] = q[7 + j];
            vm[6 + k] = v[6 + j];
            taum[6 + k] = tau[j];
        }
        let got = aba(&model, &mut data, &qm, &vm, &taum, &[]).map_err(|e| e.to_string())?;
        let mut back = DVector::zeros(14);
        back.rows_mut(0, 6).copy_from(&got.rows(0, 6));
        for (k, &j) in perm.iter().enumerate() {
            back[6 + j] = got[6 + k];
        }
        worst = worst.max(rel_err(&back, &expected));
    }
    Ok(worst)
}

#[test]
fn urdf_names_types_and_limits() {
    let b = biped();
    let u = parse_urdf(&b.export(Format::Urdf));
    let links: Vec<&str> = u.links.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(links, BODY_NAMES);
    let joints: Vec<&str> = u.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(joints, JOINT_NAMES);
    for (k, j) in u.joints.iter().enumerate() {
        // Body k + 1 is driven by joint k, from its tree parent.
        assert_eq!(j.child, BODY_NAMES[k + 1]);
        let p = b.model.parents[k + 1].unwrap();
        assert_eq!(j.parent, BODY_NAMES[p], "{}", j.name);
        // Revolute (one angle), not continuous (a cos/sin pair in Pinocchio).
        assert_eq!(j.kind, "revolute", "{}", j.name);
        let lim = j.limit.expect("revolute joints need <limit>");
        if j.name.ends_with("knee") {
            assert_eq!(lim, b.config.joints.knee_range, "{}", j.name);
        } else {
            assert!(lim[0] < -3.0 && lim[1] > 3.0, "{}: {lim:?}", j.name);
        }
    }
    let total: f64 = u.links.iter().map(|l| l.mass).sum();
    assert!((total - 6.8).abs() < 1e-12, "total mass {total}");
}

#[test]
fn urdf_rebuilt_model_has_the_same_forward_dynamics() {
    let b = biped();
    let u = parse_urdf(&b.export(Format::Urdf));
    let err = urdf_aba_mismatch(&u, &b).unwrap();
    assert!(
        err < 1e-10,
        "aba of the URDF model vs free_dynamics: {err:e}"
    );
}

#[test]
fn urdf_check_catches_corrupted_files() {
    let b = biped();
    let good = parse_urdf(&b.export(Format::Urdf));
    let joint = |u: &mut Urdf, name: &str| -> usize {
        u.joints.iter().position(|j| j.name == name).unwrap()
    };
    let link = |u: &mut Urdf, name: &str| -> usize {
        u.links.iter().position(|l| l.name == name).unwrap()
    };
    type Mutation = Box<dyn Fn(&mut Urdf)>;
    let mutations: Vec<(&str, Mutation)> = vec![
        (
            "left splay axis sign",
            Box::new(move |u| {
                let k = joint(u, "left_splay");
                u.joints[k].axis = -u.joints[k].axis;
            }),
        ),
        (
            "right hip axis y -> x",
            Box::new(move |u| {
                let k = joint(u, "right_hip");
                u.joints[k].axis = Vector3::new(u.joints[k].axis.y, u.joints[k].axis.x, 0.0);
            }),
        ),
        (
            "left ankle axis sign",
            Box::new(move |u| {
                let k = joint(u, "left_ankle");
                u.joints[k].axis = -u.joints[k].axis;
            }),
        ),
        (
            "right hip offset mirrored",
            Box::new(move |u| {
                let k = joint(u, "right_hip");
                u.joints[k].xyz.y = -u.joints[k].xyz.y;
            }),
        ),
        (
            "left knee origin rotated",
            Box::new(move |u| {
                let k = joint(u, "left_knee");
                u.joints[k].rpy.x = 0.1;
            }),
        ),
        (
            "upper leg com sign",
            Box::new(move |u| {
                let k = link(u, "right_upper_leg");
                u.links[k].com.z = -u.links[k].com.z;
            }),
        ),
        (
            "torso ixx <-> iyy",
            Box::new(move |u| {
                let k = link(u, "torso");
                u.links[k].inertia.swap(0, 3);
            }),
        ),
        (
            "foot mass",
            Box::new(move |u| {
                let k = link(u, "left_foot");
                u.links[k].mass *= 1.01;
            }),
        ),
        (
            "knee and ankle names swapped",
            Box::new(move |u| {
                let a = joint(u, "left_knee");
                let c = joint(u, "left_ankle");
                u.joints[a].name = "left_ankle".into();
                u.joints[c].name = "left_knee".into();
            }),
        ),
    ];
    for (what, m) in mutations {
        let mut u = good.clone();
        m(&mut u);
        // An error (the file no longer builds a model) counts as caught too.
        if let Ok(err) = urdf_aba_mismatch(&u, &b) {
            assert!(err > 1e-6, "{what}: not caught (mismatch {err:e})");
        }
    }
}

// ---------------------------------------------------------------------------------------
// MJCF

#[derive(Clone, Debug)]
enum MjJoint {
    Free,
    Hinge {
        name: String,
        axis: Vector3<f64>,
        range: Option<[f64; 2]>,
    },
}

#[derive(Clone, Debug)]
struct MjBody {
    name: String,
    pos: Vector3<f64>,
    /// w x y z
    quat: [f64; 4],
    joint: Option<MjJoint>,
    com: Vector3<f64>,
    mass: f64,
    /// xx yy zz xy xz yz
    fullinertia: [f64; 6],
    children: Vec<MjBody>,
}

fn parse_mj_body(n: roxmltree::Node) -> MjBody {
    let joints: Vec<MjJoint> = n
        .children()
        .filter(|c| c.is_element())
        .filter_map(|c| match c.tag_name().name() {
            "freejoint" => Some(MjJoint::Free),
            "joint" => {
                let kind = c.attribute("type").unwrap_or("hinge");
                assert_eq!(kind, "hinge", "joint {:?}", c.attribute("name"));
                Some(MjJoint::Hinge {
                    name: attr(c, "name").to_string(),
                    // MuJoCo's default axis is z.
                    axis: c.attribute("axis").map_or(Vector3::z(), vec3),
                    range: c.attribute("range").map(|r| {
                        let f = floats(r);
                        [f[0], f[1]]
                    }),
                })
            }
            _ => None,
        })
        .collect();
    assert!(
        joints.len() <= 1,
        "body {} has {} joints",
        attr(n, "name"),
        joints.len()
    );
    let inertial = child(n, "inertial").expect("body has <inertial>");
    let fi = floats(attr(inertial, "fullinertia"));
    assert_eq!(fi.len(), 6);
    let quat = n.attribute("quat").map_or(vec![1.0, 0.0, 0.0, 0.0], floats);
    assert_eq!(quat.len(), 4);
    MjBody {
        name: attr(n, "name").to_string(),
        pos: n.attribute("pos").map_or(Vector3::zeros(), vec3),
        quat: [quat[0], quat[1], quat[2], quat[3]],
        joint: joints.into_iter().next(),
        com: inertial.attribute("pos").map_or(Vector3::zeros(), vec3),
        mass: attr(inertial, "mass").parse().unwrap(),
        fullinertia: [fi[0], fi[1], fi[2], fi[3], fi[4], fi[5]],
        children: elements(n, "body").map(parse_mj_body).collect(),
    }
}

struct Mjcf {
    gravity: Vector3<f64>,
    angle: String,
    root: MjBody,
}

fn parse_mjcf(text: &str) -> Mjcf {
    let doc = roxmltree::Document::parse(text).expect("MJCF is well-formed XML");
    let mj = doc.root_element();
    assert_eq!(mj.tag_name().name(), "mujoco");
    let world = child(mj, "worldbody").expect("<worldbody>");
    let bodies: Vec<_> = elements(world, "body").collect();
    assert_eq!(bodies.len(), 1, "one root body");
    Mjcf {
        gravity: vec3(attr(child(mj, "option").expect("<option>"), "gravity")),
        angle: attr(child(mj, "compiler").expect("<compiler>"), "angle").to_string(),
        root: parse_mj_body(bodies[0]),
    }
}

fn close(what: &str, a: f64, b: f64) -> Result<(), String> {
    if (a - b).abs() <= 1e-12 * b.abs().max(1.0) {
        Ok(())
    } else {
        Err(format!("{what}: {a:e} vs model {b:e}"))
    }
}

fn close3(what: &str, a: &Vector3<f64>, b: &Vector3<f64>) -> Result<(), String> {
    for k in 0..3 {
        close(&format!("{what}[{k}]"), a[k], b[k])?;
    }
    Ok(())
}

/// Compares an MJCF description with `biped.model`; the first mismatch is the error.
fn check_mjcf(mj: &Mjcf, biped: &Biped) -> Result<(), String> {
    let m = &biped.model;
    if mj.angle != "radian" {
        return Err(format!("compiler angle {}", mj.angle));
    }
    close3("gravity", &mj.gravity, &m.gravity)?;
    // Depth-first walk: (body, parent index in the walk order).
    let mut order: Vec<(&MjBody, Option<usize>)> = Vec::new();
    fn walk<'a>(b: &'a MjBody, parent: Option<usize>, out: &mut Vec<(&'a MjBody, Option<usize>)>) {
        let me = out.len();
        out.push((b, parent));
        for c in &b.children {
            walk(c, Some(me), out);
        }
    }
    walk(&mj.root, None, &mut order);
    let names: Vec<&str> = order.iter().map(|(b, _)| b.name.as_str()).collect();
    if names != BODY_NAMES {
        return Err(format!("body names {names:?}"));
    }
    let joint_names: Vec<&str> = order
        .iter()
        .filter_map(|(b, _)| match &b.joint {
            Some(MjJoint::Hinge { name, .. }) => Some(name.as_str()),
            _ => None,
        })
        .collect();
    if joint_names != JOINT_NAMES {
        return Err(format!("joint names {joint_names:?}"));
    }
    let q0 = biped.standing_q(0.0);
    for (i, (b, parent)) in order.iter().enumerate() {
        let n = &b.name;
        if *parent != m.parents[i] {
            return Err(format!(
                "{n}: parent {parent:?} vs model {:?}",
                m.parents[i]
            ));
        }
        let inr = &m.inertias[i];
        close(&format!("{n} mass"), b.mass, inr.mass)?;
        close3(&format!("{n} inertial pos"), &b.com, &inr.lever)?;
        let r = &inr.rotational;
        let want = [
            r[(0, 0)],
            r[(1, 1)],
            r[(2, 2)],
            r[(0, 1)],
            r[(0, 2)],
            r[(1, 2)],
        ];
        for (k, (got, want)) in b.fullinertia.iter().zip(want).enumerate() {
            close(&format!("{n} fullinertia[{k}]"), *got, want)?;
        }
        let pl = &m.placements[i];
        match (&b.joint, &m.joints[i]) {
            (Some(MjJoint::Free), JointKind::FreeFlyer) => {
                // The root stands upright on the floor at its standing height.
                close3(
                    &format!("{n} pos"),
                    &b.pos,
                    &Vector3::new(q0[0], q0[1], q0[2]),
                )?;
            }
            (Some(MjJoint::Hinge { name, axis, range }), JointKind::Revolute { axis: want }) => {
                close3(&format!("{n} pos"), &b.pos, &pl.translation)?;
                close3(&format!("{name} axis"), axis, &want.into_inner())?;
                if name != JOINT_NAMES[i - 1] {
                    return Err(format!("{n} driven by {name}"));
                }
                let want_range = name
                    .ends_with("knee")
                    .then_some(biped.config.joints.knee_range);
                if *range != want_range {
                    return Err(format!("{name} range {range:?} vs {want_range:?}"));
                }
            }
            (j, k) => return Err(format!("{n}: joint {j:?} vs model {k:?}")),
        }
        let [w, x, y, z] = b.quat;
        let nq = (w * w + x * x + y * y + z * z).sqrt();
        close(&format!("{n} |quat|"), nq, 1.0)?;
        let rot = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z))
            .to_rotation_matrix()
            .into_inner();
        let want_rot = if i == 0 {
            Matrix3::identity()
        } else {
            pl.rotation
        };
        for (k, (a, e)) in rot.iter().zip(want_rot.iter()).enumerate() {
            close(&format!("{n} quat -> R[{k}]"), *a, *e)?;
        }
    }
    Ok(())
}

#[test]
fn mjcf_tree_matches_the_model() {
    let b = biped();
    let mj = parse_mjcf(&b.export(Format::Mjcf));
    check_mjcf(&mj, &b).unwrap();
}

#[test]
fn exports_of_a_changed_config_match_its_model() {
    // Non-default numbers everywhere, so a value taken from the defaults would show.
    let mut c = BipedConfig {
        gravity: 1.62,
        hip_width: 0.27,
        splay_offset: 0.07,
        upper_leg_length: 0.43,
        lower_leg_length: 0.47,
        ..BipedConfig::default()
    };
    c.torso.mass = 4.1;
    c.upper_leg.inertia = [12.0e-3, 11.8e-3, 0.4e-3];
    c.joints.knee_range = [0.05, 1.4];
    let b = Biped::new(c).unwrap();
    check_mjcf(&parse_mjcf(&b.export(Format::Mjcf)), &b).unwrap();
    let err = urdf_aba_mismatch(&parse_urdf(&b.export(Format::Urdf)), &b).unwrap();
    assert!(err < 1e-10, "{err:e}");
}

#[test]
fn mjcf_check_catches_corrupted_files() {
    let b = biped();
    let good = parse_mjcf(&b.export(Format::Mjcf));
    check_mjcf(&good, &b).unwrap();
    // Paths into the tree: torso -> [left_hip, right_hip]; hip -> upper -> lower -> foot.
    fn at<'a>(root: &'a mut MjBody, path: &[usize]) -> &'a mut MjBody {
        path.iter().fold(root, |b, &k| &mut b.children[k])
    }
    fn axis_of(b: &mut MjBody) -> &mut Vector3<f64> {
        match &mut b.joint {
            Some(MjJoint::Hinge { axis, .. }) => axis,
            j => panic!("{j:?}"),
        }
    }
    type Mutation = Box<dyn Fn(&mut MjBody)>;
    let mutations: Vec<(&str, Mutation)> = vec![
        (
            "right splay axis sign",
            Box::new(|r| *axis_of(at(r, &[1, 0])) *= -1.0),
        ),
        (
            "left hip axis y -> x",
            Box::new(|r| {
                let a = axis_of(at(r, &[0]));
                *a = Vector3::new(a.y, a.x, a.z);
            }),
        ),
        ("left hip pos sign", Box::new(|r| at(r, &[0]).pos.y *= -1.0)),
        (
            "right knee pos",
            Box::new(|r| at(r, &[1, 0, 0]).pos.z += 1e-9),
        ),
        (
            "left foot quat",
            Box::new(|r| at(r, &[0, 0, 0, 0]).quat = [0.0, 1.0, 0.0, 0.0]),
        ),
        (
            "lower leg com sign",
            Box::new(|r| at(r, &[0, 0, 0]).com.z *= -1.0),
        ),
        ("torso xx <-> yy", Box::new(|r| r.fullinertia.swap(0, 1))),
        ("hip mass", Box::new(|r| at(r, &[1]).mass += 1e-6)),
        ("legs swapped", Box::new(|r| r.children.swap(0, 1))),
        (
            "knee range dropped",
            Box::new(|r| match &mut at(r, &[0, 0, 0]).joint {
                Some(MjJoint::Hinge { range, .. }) => *range = None,
                _ => unreachable!(),
            }),
        ),
        (
            "hip and splay names swapped",
            Box::new(|r| {
                let rename = |b: &mut MjBody, to: &str| {
                    if let Some(MjJoint::Hinge { name, .. }) = &mut b.joint {
                        *name = to.into();
                    }
                };
                rename(at(r, &[0]), "left_splay");
                rename(at(r, &[0, 0]), "left_hip");
            }),
        ),
    ];
    for (what, m) in mutations {
        let mut root = good.root.clone();
        m(&mut root);
        let bad = Mjcf {
            gravity: good.gravity,
            angle: good.angle.clone(),
            root,
        };
        assert!(check_mjcf(&bad, &b).is_err(), "{what}: not caught");
    }
}

#[test]
fn exported_numbers_round_trip_exactly() {
    // Every number in both files parses back to the model's f64 bit for bit (the exporter
    // writes shortest round-trip representations), so the 1e-12 checks have no slack to hide in.
    let b = biped();
    let mj = parse_mjcf(&b.export(Format::Mjcf));
    let mut masses = HashMap::new();
    fn collect(b: &MjBody, out: &mut HashMap<String, f64>) {
        out.insert(b.name.clone(), b.mass);
        for c in &b.children {
            collect(c, out);
        }
    }
    collect(&mj.root, &mut masses);
    let u = parse_urdf(&b.export(Format::Urdf));
    for (i, name) in BODY_NAMES.iter().enumerate() {
        let want = b.model.inertias[i].mass;
        assert_eq!(masses[*name].to_bits(), want.to_bits(), "{name}");
        assert_eq!(u.links[i].mass.to_bits(), want.to_bits(), "{name}");
        assert_eq!(u.links[i].com, b.model.inertias[i].lever, "{name}");
    }
}
