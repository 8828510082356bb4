//! The synthesis on the built-in stride: `cargo run --release -p linkage-synth --example stride
//! [budget] [seed]`.

use linkage_synth::gait::DEFAULT_BODY_WEIGHT_SUPPORT;
use linkage_synth::{synthesize, GaitRecord, MassModel, SearchConfig, Target};

fn main() {
    let mut args = std::env::args().skip(1);
    let budget = args.next().map_or(200_000, |a| a.parse().unwrap());
    let seed = args.next().map_or(1, |a| a.parse().unwrap());
    let stride = GaitRecord::builtin()
        .first_complete_stride(DEFAULT_BODY_WEIGHT_SUPPORT)
        .unwrap();
    let target = Target::from(&stride);
    let config = SearchConfig {
        seed,
        budget,
        ..SearchConfig::default()
    };
    let r = synthesize(
        &target,
        &stride.load,
        &MassModel::default(),
        &config,
        &mut |l| eprintln!("{l}"),
    )
    .unwrap();
    let e = &r.evaluation;
    println!(
        "timed {:.2} mm (max {:.2}), shape {:.2} mm, mu {:.1} deg, torque rms {:.1} peak {:.1} N m, power {:.0} W",
        1e3 * e.timed_rms,
        1e3 * e.timed_max,
        1e3 * e.shape_rms,
        e.min_transmission_deg,
        e.torque_rms,
        e.torque_peak,
        e.power_peak
    );
    println!(
        "{} evaluations in {:.2} s: {:.0} /s; front {}",
        r.evaluations,
        r.wall_s,
        r.evaluations as f64 / r.wall_s,
        r.pareto.len()
    );
    println!("{:?}", r.best);
    let starts: Vec<_> = r.designs.iter().copied().take(24).collect();
    let t0 = std::time::Instant::now();
    let s =
        linkage_synth::minimise_shape(&target, &config, &starts, budget, &mut |l| eprintln!("{l}"))
            .unwrap();
    let e =
        linkage_synth::evaluate(&s.design, &target, &stride.load, &MassModel::default()).unwrap();
    println!(
        "shape fit: shape {:.2} mm (timed {:.2}), mu {:.1}, {} evaluations {:.2} s",
        1e3 * s.shape_rms,
        1e3 * e.timed_rms,
        e.min_transmission_deg,
        s.evaluations,
        t0.elapsed().as_secs_f64()
    );
    println!("{:?}", s.design);
    let r6 = linkage_synth::synthesize_six_bar(
        &target,
        &stride.load,
        &MassModel::default(),
        &config,
        &mut |l| eprintln!("{l}"),
    )
    .unwrap();
    let e = &r6.evaluation;
    println!(
        "six-bar: timed {:.2} mm (max {:.2}), shape {:.2} mm, mu {:.1} deg, torque rms {:.1} peak {:.1} N m, power {:.0} W, {} evals {:.2} s, front {}",
        1e3 * e.timed_rms, 1e3 * e.timed_max, 1e3 * e.shape_rms, e.min_transmission_deg, e.torque_rms, e.torque_peak, e.power_peak, r6.evaluations, r6.wall_s, r6.pareto.len()
    );
    println!("{:?}", r6.best);
    let s2 = linkage_synth::minimise_shape(&target, &config, &[r6.best.path], budget, &mut |l| {
        eprintln!("{l}")
    })
    .unwrap();
    println!(
        "shape fit from the six-bar's path four-bar: {:.2} mm",
        1e3 * s2.shape_rms
    );
}
