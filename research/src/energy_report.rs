//! The "where the power goes" table of `walk2d POWER=1` (docs/biped.md, issue 11).
use strider_biped::{Biped, Joint, Side};
use strider_walk::energy::StepEnergy;
use strider_walk::StepMetrics;

/// Prints the mean powers (W = J over the steps' total time) of `ledgers`, the steps' own
/// metrics beside them, each joint by its role in the step (stance or swing leg).
pub fn print(ledgers: &[StepEnergy], steps: &[StepMetrics], biped: &Biped) {
    let n = ledgers.len().min(steps.len());
    if n == 0 {
        println!("power: no steps");
        return;
    }
    let time: f64 = ledgers[..n].iter().map(|l| l.duration).sum();
    let dist: f64 = steps[..n].iter().map(|m| m.step_length).sum();
    let t_steps: f64 = steps[..n].iter().map(|m| m.step_time).sum();
    let speed = steps[..n]
        .iter()
        .map(|m| m.speed * m.step_time)
        .sum::<f64>()
        / t_steps;
    let w = |f: &dyn Fn(&StepEnergy, Side) -> f64| {
        ledgers[..n]
            .iter()
            .zip(steps)
            .map(|(l, m)| f(l, m.stance.unwrap_or(Side::Right)))
            .sum::<f64>()
            / time
    };
    println!(
        "power over {n} steps, {time:.3} s, {dist:.3} m, v {speed:.4} m/s (mean W; J/step = W x {:.4} s)",
        time / n as f64
    );
    println!(
        "{:<18} {:>8} {:>8} {:>8} {:>8} {:>8}",
        "actuator", "|P|", "P+", "P-", "net", "damper"
    );
    for (name, joint) in [
        ("hip", Joint::Hip),
        ("ankle", Joint::Ankle),
        ("splay", Joint::Splay),
    ] {
        for (role, swing) in [("stance", false), ("swing", true)] {
            let pick =
                |l: &StepEnergy, s: Side| l.actuators[joint.of(if swing { s.other() } else { s })];
            println!(
                "{:<18} {:8.3} {:8.3} {:8.3} {:8.3} {:8.3}",
                format!("{role} {name}"),
                w(&|l, s| pick(l, s).abs),
                w(&|l, s| pick(l, s).positive),
                w(&|l, s| pick(l, s).negative),
                w(&|l, s| pick(l, s).net()),
                w(&|l, s| pick(l, s).damper)
            );
        }
    }
    let abs = w(&|l, _| l.actuator_abs());
    let pos = w(&|l, _| l.actuator_positive());
    let net = w(&|l, _| l.actuator_net());
    println!(
        "{:<18} {abs:8.3} {pos:8.3} {:8.3} {net:8.3} {:8.3}",
        "all actuators",
        net - pos,
        w(&|l, _| l.actuators.iter().map(|a| a.damper).sum())
    );
    let hips = w(&|l, _| {
        l.actuators[Joint::Hip.of(Side::Left)].abs + l.actuators[Joint::Hip.of(Side::Right)].abs
    });
    let hips_pos = w(&|l, _| {
        l.actuators[Joint::Hip.of(Side::Left)].positive
            + l.actuators[Joint::Hip.of(Side::Right)].positive
    });
    let hips_net = w(&|l, _| {
        l.actuators[Joint::Hip.of(Side::Left)].net() + l.actuators[Joint::Hip.of(Side::Right)].net()
    });
    println!("passive joints and the rest (mean W, + = into the walker)");
    let lines: [(&str, f64); 10] = [
        ("stance knee lock", w(&|l, s| l.knee_lock[s.index()])),
        ("swing knee lock", w(&|l, s| l.knee_lock[s.other().index()])),
        ("stance end stop", w(&|l, s| l.end_stop[s.index()])),
        ("swing end stop", w(&|l, s| l.end_stop[s.other().index()])),
        ("holds (splay)", w(&|l, _| l.holds)),
        ("aligner", w(&|l, _| l.aligner)),
        ("floor normal", w(&|l, _| l.floor_normal)),
        ("  of it damping", -w(&|l, _| l.floor_damping())),
        ("  spring off", -w(&|l, _| l.switched_off)),
        ("floor friction", w(&|l, _| l.floor_friction)),
    ];
    for (name, p) in lines {
        println!("{name:<18} {p:8.3}");
    }
    let de = w(&|l, _| l.mechanical_change());
    let total = w(&|l, _| l.total_work());
    let worst = ledgers[..n]
        .iter()
        .map(|l| l.residual().abs())
        .fold(0.0, f64::max);
    println!(
        "balance: d(KE+PE) {de:.4} W, sum of works {total:.4} W, residual {:.4} W (worst step {worst:.4} J of {:.3} J |actuator work|)",
        de - total,
        ledgers[..n].iter().map(|l| l.actuator_abs()).sum::<f64>() / n as f64
    );
    let mg = biped.config.total_mass() * biped.config.gravity;
    println!(
        "readings: |P| {abs:.3} W, P+ {pos:.3} W, net {net:.3} W, hips |P| {hips:.3} W, hips P+ {hips_pos:.3} W, hips net {hips_net:.3} W; per metre |P| {:.3} J/m, P+ {:.3} J/m, net {:.3} J/m; SR (m g = {mg:.2} N): |P| {:.4} P+ {:.4} net {:.4} hips |P| {:.4} hips P+ {:.4}",
        abs * time / dist,
        pos * time / dist,
        net * time / dist,
        abs / (mg * speed),
        pos / (mg * speed),
        net / (mg * speed),
        hips / (mg * speed),
        hips_pos / (mg * speed),
    );
}
