//! Streaming trajectory output: one CSV row per [`Sample`], written as it comes, so memory
//! stays flat however long the run.

use std::io::Write;

use crate::model::{JOINT_NAMES, NV};
use crate::sim::Sample;

/// Writes samples as CSV rows to any writer (the CLI gives it a buffered file).
///
/// Columns: `t`; the torso pose `base_x, base_y, base_z` (world, m) and quaternion
/// `base_qx, base_qy, base_qz, base_qw`; the joint angles `<joint>` (rad); the torso twist
/// `base_vx, base_vy, base_vz, base_wx, base_wy, base_wz` (torso frame); the joint rates
/// `<joint>_rate` (rad/s); the joint torques `<joint>_torque` (N m); and per foot
/// `<side>_penetration` (m), `<side>_normal_force`, `<side>_friction_x`,
/// `<side>_friction_y` (N, world), `<side>_torsion` (N m).
pub struct TrajectoryWriter<W: Write> {
    out: W,
    rows: u64,
}

impl<W: Write> TrajectoryWriter<W> {
    /// Writes the header line.
    pub fn new(mut out: W) -> std::io::Result<Self> {
        let mut cols: Vec<String> = [
            "t", "base_x", "base_y", "base_z", "base_qx", "base_qy", "base_qz", "base_qw",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        cols.extend(JOINT_NAMES.iter().map(|j| j.to_string()));
        cols.extend(
            [
                "base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz",
            ]
            .iter()
            .map(|s| s.to_string()),
        );
        cols.extend(JOINT_NAMES.iter().map(|j| format!("{j}_rate")));
        cols.extend(JOINT_NAMES.iter().map(|j| format!("{j}_torque")));
        for side in ["left", "right"] {
            for q in [
                "penetration",
                "normal_force",
                "friction_x",
                "friction_y",
                "torsion",
            ] {
                cols.push(format!("{side}_{q}"));
            }
        }
        writeln!(out, "{}", cols.join(","))?;
        Ok(TrajectoryWriter { out, rows: 0 })
    }

    /// Appends one sample.
    pub fn write(&mut self, s: &Sample) -> std::io::Result<()> {
        let mut line = String::with_capacity(900);
        use std::fmt::Write as _;
        let _ = write!(line, "{}", s.t);
        for x in s.q.iter().chain(s.v.iter().take(NV)) {
            let _ = write!(line, ",{x}");
        }
        for x in s.joint_torques {
            let _ = write!(line, ",{x}");
        }
        for f in &s.feet {
            // Empty (not NaN) if the foot was never located.
            let d = f
                .contact
                .map_or(String::new(), |c| c.penetration.to_string());
            let _ = write!(
                line,
                ",{d},{},{},{},{}",
                f.force.normal, f.force.friction.x, f.force.friction.y, f.force.torsion
            );
        }
        writeln!(self.out, "{line}")?;
        self.rows += 1;
        Ok(())
    }

    /// Rows written so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Flushes and returns the writer.
    pub fn finish(mut self) -> std::io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}
