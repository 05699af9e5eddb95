//! One step of the formation's reference graph (`Formation::commands`) for 3 and 1,000
//! vehicles, with the repulsion layer on (the `formation` scenario) and off (the chapter's
//! `paper`): it runs once per control step for the whole swarm, so it must stay O(N).
//!
//! `cargo bench -p autopilot --bench formation_step`. Vehicles are measured near their
//! slots in cruise (t = 6 s), with a small scatter so that some neighbours sit inside the
//! repulsion shell.

use autopilot::formation::{
    Avoidance, Formation, FormationGeometry, FormationPlan, LeaderPath, Reference, SinusoidPath,
    StartSchedule, VehicleFix,
};
use divan::{Bencher, black_box};
use nalgebra::Vector3;

fn main() {
    divan::main();
}

fn formation(n: usize, avoidance: Avoidance) -> (Formation, Vec<VehicleFix>) {
    let geometry = FormationGeometry::default();
    let holds = FormationPlan::ground_starts(&geometry, Vector3::zeros(), n);
    let mut plan = FormationPlan::simple(
        geometry,
        LeaderPath::Sinusoid(SinusoidPath::default()),
        StartSchedule::default(),
        holds.clone(),
    );
    plan.avoidance = avoidance;
    let mut f = Formation::new(plan);
    // Measured fixes: the commands a few iterations on, scattered by up to ±0.6 m.
    let mut fixes: Vec<VehicleFix> = holds
        .iter()
        .map(|&position| VehicleFix {
            position,
            velocity: Vector3::zeros(),
        })
        .collect();
    let mut out = Vec::new();
    for _ in 0..3 {
        f.commands(6.0, &fixes, &mut out);
        for (i, (fix, c)) in fixes.iter_mut().zip(&out).enumerate() {
            let k = i as f64;
            fix.position = c.position + Vector3::new((k * 1.3).sin(), (k * 0.7).cos(), 0.0) * 0.6;
            fix.velocity = c.velocity;
        }
    }
    (f, fixes)
}

fn bench_commands(bencher: Bencher, n: usize, avoidance: Avoidance) {
    let (mut f, fixes) = formation(n, avoidance);
    let mut out: Vec<Reference> = Vec::with_capacity(n);
    bencher.bench_local(move || {
        f.commands(6.0, black_box(&fixes), &mut out);
        out.len()
    });
}

/// The whole swarm's commands, repulsion layer on (the `formation` scenario).
#[divan::bench(args = [3, 1000])]
fn commands_with_repulsion(bencher: Bencher, n: usize) {
    bench_commands(bencher, n, Avoidance::default());
}

/// The whole swarm's commands without the repulsion layer (the chapter's `paper`).
#[divan::bench(args = [3, 1000])]
fn commands_without_repulsion(bencher: Bencher, n: usize) {
    bench_commands(bencher, n, Avoidance::off());
}
