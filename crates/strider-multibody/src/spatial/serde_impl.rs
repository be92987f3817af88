//! Serde support through plain-array representations: motions and forces as
//! `{ linear: [x, y, z], angular: [x, y, z] }`, transforms as
//! `{ rotation: [[row0], [row1], [row2]], translation: [x, y, z] }`, inertias
//! as `{ mass, lever: [x, y, z], rotational: [[row0], [row1], [row2]] }`.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::{Force, Inertia, Motion, SE3};

#[derive(Serialize, Deserialize)]
struct PairRepr {
    linear: [f64; 3],
    angular: [f64; 3],
}

#[derive(Serialize, Deserialize)]
struct Se3Repr {
    rotation: [[f64; 3]; 3],
    translation: [f64; 3],
}

#[derive(Serialize, Deserialize)]
struct InertiaRepr {
    mass: f64,
    lever: [f64; 3],
    rotational: [[f64; 3]; 3],
}

fn rows(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    [
        [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
        [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
        [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
    ]
}

fn from_rows(r: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::new(
        r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2],
    )
}

impl Serialize for Motion {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        PairRepr {
            linear: self.linear.into(),
            angular: self.angular.into(),
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for Motion {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let r = PairRepr::deserialize(d)?;
        Ok(Motion::new(
            Vector3::from(r.linear),
            Vector3::from(r.angular),
        ))
    }
}

impl Serialize for Force {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        PairRepr {
            linear: self.linear.into(),
            angular: self.angular.into(),
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for Force {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let r = PairRepr::deserialize(d)?;
        Ok(Force::new(
            Vector3::from(r.linear),
            Vector3::from(r.angular),
        ))
    }
}

impl Serialize for SE3 {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        Se3Repr {
            rotation: rows(&self.rotation),
            translation: self.translation.into(),
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for SE3 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let r = Se3Repr::deserialize(d)?;
        Ok(SE3::new(
            from_rows(&r.rotation),
            Vector3::from(r.translation),
        ))
    }
}

impl Serialize for Inertia {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        InertiaRepr {
            mass: self.mass,
            lever: self.lever.into(),
            rotational: rows(&self.rotational),
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for Inertia {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let r = InertiaRepr::deserialize(d)?;
        Ok(Inertia {
            mass: r.mass,
            lever: Vector3::from(r.lever),
            rotational: from_rows(&r.rotational),
        })
    }
}
