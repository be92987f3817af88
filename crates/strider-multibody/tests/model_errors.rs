//! Bad descriptions and bad arguments give errors naming the value and the range.

use nalgebra::{DVector, Matrix3, Unit, Vector3};
use strider_multibody::{
    aba, crba, forward_kinematics, rnea, sample, BodyDesc, Data, Force, Inertia, JointKind,
    ModelBuilder, ModelError, SE3,
};

fn body(name: &str, parent: Option<usize>, joint: JointKind) -> BodyDesc {
    BodyDesc {
        name: name.into(),
        parent,
        joint,
        placement: SE3::identity(),
        inertia: Inertia::from_box(1.0, 0.1, 0.1, 0.1).unwrap(),
    }
}

fn msg(e: ModelError) -> String {
    e.to_string()
}

#[test]
fn bad_descriptions_are_refused() {
    let mut b = ModelBuilder::new(Vector3::new(0.0, 0.0, -9.81));
    assert_eq!(
        b.add_body(body("root", None, JointKind::FreeFlyer))
            .unwrap(),
        0
    );

    let e = msg(b
        .add_body(body("x", Some(3), JointKind::revolute_x()))
        .unwrap_err());
    assert!(e.contains("parent index 3") && e.contains("0..1"), "{e}");

    let e = msg(b
        .add_body(body("ff", Some(0), JointKind::FreeFlyer))
        .unwrap_err());
    assert!(e.contains("FreeFlyer") && e.contains("root"), "{e}");

    let e = msg(b
        .add_body(body("root", Some(0), JointKind::revolute_x()))
        .unwrap_err());
    assert!(e.contains("'root'"), "{e}");
    assert!(b
        .add_body(body("", Some(0), JointKind::revolute_x()))
        .is_err());

    let zero_axis = JointKind::Revolute {
        axis: Unit::new_unchecked(Vector3::zeros()),
    };
    let e = msg(b.add_body(body("z", Some(0), zero_axis)).unwrap_err());
    assert!(e.contains("norm 0") && e.contains("unit"), "{e}");
    let long_axis = JointKind::Revolute {
        axis: Unit::new_unchecked(Vector3::new(2.0, 0.0, 0.0)),
    };
    assert!(matches!(
        b.add_body(body("l", Some(0), long_axis)),
        Err(ModelError::InvalidAxis { .. })
    ));

    let mut neg = body("neg", Some(0), JointKind::revolute_y());
    neg.inertia.mass = -1.0;
    let e = msg(b.add_body(neg).unwrap_err());
    assert!(e.contains("mass = -1") && e.contains("> 0"), "{e}");

    let mut npd = body("npd", Some(0), JointKind::revolute_y());
    npd.inertia.rotational = Matrix3::from_diagonal(&Vector3::new(1.0, -0.5, 1.0));
    let e = msg(b.add_body(npd).unwrap_err());
    assert!(
        e.contains("positive semi-definite") && e.contains("-0.5"),
        "{e}"
    );

    let mut badpl = body("pl", Some(0), JointKind::revolute_y());
    badpl.placement.rotation *= 1.1;
    let e = msg(b.add_body(badpl).unwrap_err());
    assert!(e.contains("rotation"), "{e}");

    // The refused bodies were not added.
    assert_eq!(b.clone().build().unwrap().nbodies(), 1);

    assert!(matches!(
        ModelBuilder::new(Vector3::zeros()).build(),
        Err(ModelError::EmptyModel)
    ));
    let mut g = ModelBuilder::new(Vector3::new(f64::NAN, 0.0, 0.0));
    g.add_body(body("a", None, JointKind::revolute_x()))
        .unwrap();
    assert!(matches!(g.build(), Err(ModelError::InvalidGravity { .. })));
}

#[test]
fn bad_arguments_are_refused() {
    let model = sample::biped_like();
    let mut data = Data::new(&model);
    let q = strider_multibody::configuration::neutral(&model);
    let v = DVector::zeros(model.nv);
    let e = msg(aba(&model, &mut data, &DVector::zeros(3), &v, &v, &[]).unwrap_err());
    assert!(e.contains("q has length 3") && e.contains("15"), "{e}");
    let e = msg(aba(&model, &mut data, &q, &v, &DVector::zeros(2), &[]).unwrap_err());
    assert!(e.contains("tau") && e.contains("14"), "{e}");
    let e = msg(rnea(&model, &mut data, &q, &v, &v, &[Force::zero(); 2]).unwrap_err());
    assert!(e.contains("f_ext has length 2") && e.contains('9'), "{e}");
    let mut zq = q.clone();
    zq[6] = 0.0;
    let e = msg(crba(&model, &mut data, &zq).unwrap_err());
    assert!(e.contains("torso") && e.contains("quaternion"), "{e}");
    // A non-unit quaternion is normalised, not refused.
    let mut big = q.clone();
    big[6] = 2.0;
    let m1 = crba(&model, &mut data, &big).unwrap().clone();
    let m0 = crba(&model, &mut data, &q).unwrap().clone();
    assert!((m1 - m0).amax() < 1e-15);
    // Data of another model.
    let mut b = ModelBuilder::new(Vector3::zeros());
    b.add_body(body("a", None, JointKind::revolute_x()))
        .unwrap();
    let other = b.build().unwrap();
    let mut od = Data::new(&other);
    assert!(matches!(
        forward_kinematics(&model, &mut od, &q, &v),
        Err(ModelError::DataMismatch { .. })
    ));
}

/// A massless-about-its-axis leaf (point mass on the axis) gives an error, not NaN.
#[test]
fn singular_articulated_inertia_is_reported() {
    let mut b = ModelBuilder::new(Vector3::new(0.0, 0.0, -9.81));
    b.add_body(body("base", None, JointKind::revolute_y()))
        .unwrap();
    let mut leaf = body("leaf", Some(0), JointKind::revolute_z());
    leaf.inertia = Inertia::point_mass(1.0, Vector3::new(0.0, 0.0, 0.3)).unwrap();
    b.add_body(leaf).unwrap();
    let model = b.build().unwrap();
    let mut data = Data::new(&model);
    let z = DVector::zeros(2);
    let e = msg(aba(&model, &mut data, &z, &z, &z, &[]).unwrap_err());
    assert!(e.contains("leaf") && e.contains("singular"), "{e}");
}

/// The description types implement Serialize and Deserialize (compile-time check).
#[test]
fn descriptions_implement_serde() {
    fn is_serde<T: serde::Serialize + for<'de> serde::Deserialize<'de>>() {}
    is_serde::<BodyDesc>();
    is_serde::<JointKind>();
    is_serde::<SE3>();
    is_serde::<Inertia>();
    is_serde::<Force>();
}
