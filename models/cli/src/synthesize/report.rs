//! The files of a synthesis: the tables, the plots, the summary and the emitted model, all in
//! memory until the caller writes them; and the baseline model measured on the same target.

use super::settings::Settings;
use super::Problem;
use linkage_sim::four_bar::FourBar;
use linkage_sim::Model;
use linkage_sim::Side;
use linkage_study::report::{plot_svg, Cell, Plot, ReportError, Summary, Table};
use linkage_synth::effort::TorqueRow;
use linkage_synth::search::SearchResult;
use linkage_synth::{Param, Reported};
use std::f64::consts::{PI, TAU};

/// The name of the emitted `linkage!` entry of a design of kind `D` when neither `--name` nor
/// the output folder or the target gives one.
pub fn model_name<D: Reported>() -> &'static str {
    match D::KIND {
        "six-bar" => "SynthesizedSixBar",
        _ => "SynthesizedFourBar",
    }
}

/// Crank angles per turn where a curve over the turn is drawn or searched.
const TURN_STEPS: usize = 3600;

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x * x, n + 1));
    (sum / n as f64).sqrt()
}

fn max_abs(v: impl Iterator<Item = f64>) -> f64 {
    v.fold(0.0, |m, x| m.max(x.abs()))
}

/// Distance from `p` to the segment `a`-`b`.
fn to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let s = if len2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    dist(p, [a[0] + s * dx, a[1] + s * dy])
}

/// RMS over `points` of the distance to the closed polyline `curve`.
pub fn shape_rms(points: &[[f64; 2]], curve: &[[f64; 2]]) -> f64 {
    rms(points.iter().map(|&p| {
        (0..curve.len())
            .map(|k| to_segment(p, curve[k], curve[(k + 1) % curve.len()]))
            .fold(f64::INFINITY, f64::min)
    }))
}

/// The baseline model (the `--model`, default the GaitTrainer) on the target, with the
/// synthesis's formulas: its crank at constant speed `2 pi / T`, the best start angle and
/// sense ([`linkage_synth::constant_speed_fit`]), its footplate path moved so that its
/// centroid is the target's (the best placement for that start angle, no rotation, no
/// scaling).
pub struct Baseline {
    pub name: &'static str,
    /// Its summary metrics' prefix: its command-line name in snake case and `_`
    /// (`gait_trainer_`).
    pub prefix: String,
    /// The model's footplate at each target time, placed.
    pub path: Vec<[f64; 2]>,
    /// The placed footplate curve over one turn.
    pub curve: Vec<[f64; 2]>,
    pub timed_rms: f64,
    pub timed_max: f64,
    pub shape_rms: f64,
    /// Smallest transmission angle over the turn, `min(mu, 180 - mu)`, degrees (NaN when the
    /// model has no four-bar view).
    pub min_transmission_deg: f64,
    pub torque: Vec<TorqueRow>,
    pub torque_rms: f64,
    pub torque_peak: f64,
    pub power_peak: f64,
}

impl Baseline {
    /// Measures `model` on `problem`.
    ///
    /// # Errors
    /// When the model cannot be assembled somewhere on the turn.
    pub fn measure(
        model: &dyn Model,
        problem: &Problem,
    ) -> Result<Baseline, linkage_sim::LinkageError> {
        let target = &problem.target;
        let period = target.period();
        let fit = linkage_synth::constant_speed_fit(model, target, period, false)?;
        let w = fit.sense * TAU / period;
        let qs: Vec<f64> = target.t.iter().map(|&t| fit.q0 + w * t).collect();
        let terms = qs
            .iter()
            .map(|&q| model.terms(q, w))
            .collect::<Result<Vec<_>, _>>()?;
        let n = target.t.len() as f64;
        let centre = |pts: &mut dyn Iterator<Item = [f64; 2]>| {
            pts.fold([0.0, 0.0], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n])
        };
        let ct = centre(&mut target.points.iter().copied());
        let cf = centre(&mut terms.iter().map(|t| t.footplate));
        let shift = [ct[0] - cf[0], ct[1] - cf[1]];
        let place = |p: [f64; 2]| [p[0] + shift[0], p[1] + shift[1]];
        let path: Vec<[f64; 2]> = terms.iter().map(|t| place(t.footplate)).collect();
        let curve = (0..TURN_STEPS)
            .map(|k| {
                Ok(place(
                    model
                        .terms(k as f64 * TAU / TURN_STEPS as f64, 0.0)?
                        .footplate,
                ))
            })
            .collect::<Result<Vec<_>, linkage_sim::LinkageError>>()?;
        let errors = path.iter().zip(&target.points).map(|(&p, &q)| dist(p, q));
        let torque: Vec<TorqueRow> = terms
            .iter()
            .zip(&qs)
            .zip(target.t.iter().zip(&problem.load))
            .map(|((terms, &q), (&t, &force))| {
                let tau = terms.torque(w, 0.0, force);
                TorqueRow {
                    t,
                    q,
                    qd: w,
                    qdd: 0.0,
                    force,
                    tau,
                    power: tau * w,
                }
            })
            .collect();
        let min_transmission_deg = match FourBar::from_model(model) {
            Ok(fb) => {
                let r = fb.transmission_range(
                    model,
                    (0..TURN_STEPS).map(|k| k as f64 * TAU / TURN_STEPS as f64),
                )?;
                r.min.0.min(PI - r.max.0).to_degrees()
            }
            Err(_) => f64::NAN,
        };
        Ok(Baseline {
            name: model.name(),
            prefix: format!("{}_", crate::cli_name(model).replace('-', "_")),
            timed_rms: rms(errors.clone()),
            timed_max: errors.fold(0.0, f64::max),
            shape_rms: shape_rms(&target.points, &curve),
            min_transmission_deg,
            torque_rms: rms(torque.iter().map(|r| r.tau)),
            torque_peak: max_abs(torque.iter().map(|r| r.tau)),
            power_peak: max_abs(torque.iter().map(|r| r.power)),
            path,
            curve,
            torque,
        })
    }
}

/// Every output file (name, bytes) and the summary.
pub struct Files {
    pub files: Vec<(&'static str, Vec<u8>)>,
    pub summary: Summary,
}

fn csv(table: &Table, name: &str) -> Result<Vec<u8>, ReportError> {
    table.to_csv_bytes().map_err(|e| ReportError::Csv {
        path: name.into(),
        message: e.to_string(),
    })
}

/// Plot points.
type Points = Vec<(f64, f64)>;

fn mm(points: impl Iterator<Item = [f64; 2]>) -> Vec<(f64, f64)> {
    points.map(|p| (1e3 * p[0], 1e3 * p[1])).collect()
}

/// `values` over `t` split where `stance` changes: (stance, swing), each with the other's
/// samples as gaps and the first sample after a change in both, so that the lines meet.
fn split(t: &[f64], values: &[f64], stance: &[bool]) -> [Points; 2] {
    let pick = |want: bool| {
        (0..t.len())
            .map(|k| {
                if stance[k] == want || (k > 0 && stance[k - 1] == want) {
                    (t[k], values[k])
                } else {
                    (t[k], f64::NAN)
                }
            })
            .collect()
    };
    [pick(true), pick(false)]
}

/// The times where the stance ends (toe off) and starts (heel strike, after the first row).
fn transitions(t: &[f64], stance: &[bool]) -> Vec<(&'static str, usize)> {
    (1..t.len())
        .filter(|&k| stance[k] != stance[k - 1])
        .map(|k| (if stance[k] { "heel strike" } else { "toe off" }, k))
        .collect()
}

fn series_over_time(
    plot: Plot,
    label: &str,
    t: &[f64],
    values: &[f64],
    stance: Option<&[bool]>,
) -> Plot {
    match stance {
        Some(s) => {
            let [on, off] = split(t, values, s);
            let mut p = plot
                .series(&format!("{label}, stance"), on)
                .series(&format!("{label}, swing"), off);
            for (name, k) in transitions(t, s) {
                p = p.marker(name, t[k], values[k]);
            }
            p
        }
        None => plot.series(
            label,
            t.iter().copied().zip(values.iter().copied()).collect(),
        ),
    }
}

fn side_name(s: Side) -> &'static str {
    match s {
        Side::Left => "left",
        Side::Right => "right",
    }
}

/// The emitted `linkage!` entry, under a comment that says where it comes from.
fn model_rs<D: Reported>(
    problem: &Problem,
    settings: &Settings,
    result: &SearchResult<D>,
    scale: f64,
    entry: &str,
) -> String {
    let ev = &result.evaluation;
    format!(
        "// `linkage synthesize` (seed {}, budget {}) on {}{}:\n\
         // timed path error {:.2} mm RMS, shape error {:.2} mm RMS, crank torque {:.2} N m RMS.\n\
         // Paste it into the `linkage! {{ ... }}` of models/src/lib.rs.\n{}",
        settings.search.seed,
        settings.search.budget,
        problem.source,
        if scale == 1.0 {
            String::new()
        } else {
            format!(" scaled by {scale}")
        },
        1e3 * ev.timed_rms,
        1e3 * ev.shape_rms,
        ev.torque_rms,
        result.best.model_rs(entry, &settings.mass)
    )
}

/// Computes every file of the synthesis; `entry` names the `linkage!` entry of `model.rs`.
///
/// # Errors
/// When a table cannot be encoded or a plot cannot be drawn.
pub fn files<D: Reported>(
    problem: &Problem,
    settings: &Settings,
    result: &SearchResult<D>,
    baseline: &Baseline,
    scale: f64,
    entry: &str,
) -> Result<Files, ReportError> {
    let target = &problem.target;
    let best = &result.best;
    let ev = &result.evaluation;
    let period = target.period();
    let stance = problem.stance.as_deref();

    // path.csv
    let mut path = Table::new(&["t", "x_target", "y_target", "x", "y", "error"]);
    let errors: Vec<f64> = ev
        .path
        .iter()
        .zip(&target.points)
        .map(|(&p, &q)| dist(p, q))
        .collect();
    for (k, &t) in target.t.iter().enumerate() {
        let (q, p) = (target.points[k], ev.path[k]);
        path.push_nums(&[t, q[0], q[1], p[0], p[1], errors[k]]);
    }

    // torque.csv
    let mut torque = Table::new(&["t", "q", "qd", "qdd", "fx", "fy", "tau", "power"]);
    for r in &ev.torque {
        torque.push_nums(&[
            r.t, r.q, r.qd, r.qdd, r.force[0], r.force[1], r.tau, r.power,
        ]);
    }

    // pareto.csv, by path error
    let mut front: Vec<_> = result.pareto.iter().collect();
    front.sort_by(|a, b| a.timed_rms.total_cmp(&b.timed_rms));
    let names: Vec<&str> = ["timed_rms_m", "torque_rms_nm", "reported"]
        .into_iter()
        .chain(best.parameters().iter().map(|p| p.0))
        .collect();
    let mut pareto = Table::new(&names);
    for p in &front {
        let mut row: Vec<Cell> = vec![
            Cell::Num(p.timed_rms),
            Cell::Num(p.torque_rms),
            Cell::Num(f64::from(u8::from(p.design == *best))),
        ];
        row.extend(p.design.parameters().into_iter().map(|(_, v)| match v {
            Param::Num(x) => Cell::Num(x),
            Param::Side(side) => Cell::from(side_name(side)),
        }));
        pareto.push(row);
    }

    // summary.csv
    let mut s = Summary::new(&format!(
        "Synthesis: {} footplate on {}{}",
        D::KIND,
        problem.source,
        if scale == 1.0 {
            String::new()
        } else {
            format!(", scaled {scale}")
        }
    ));
    s.add(
        "path_rms_m",
        ev.timed_rms,
        "m",
        "timed path error, RMS (constant crank speed)",
    );
    s.add("path_max_m", ev.timed_max, "m", "timed path error, largest");
    s.add(
        "shape_rms_m",
        ev.shape_rms,
        "m",
        "target points to the footplate curve, RMS",
    );
    s.add(
        "min_transmission_angle_deg",
        ev.min_transmission_deg,
        "deg",
        "smallest transmission angle over the turn",
    );
    s.add(
        "torque_rms_nm",
        ev.torque_rms,
        "N m",
        "crank torque over the stride, RMS",
    );
    s.add(
        "torque_peak_nm",
        ev.torque_peak,
        "N m",
        "crank torque, largest magnitude",
    );
    s.add(
        "power_peak_w",
        ev.power_peak,
        "W",
        "motor power, largest magnitude",
    );
    s.add_count(
        "evaluations",
        result.evaluations as u64,
        "-",
        "objective evaluations",
    );
    s.add(
        "evaluations_per_s",
        result.evaluations as f64 / result.wall_s,
        "1/s",
        "over the search's wall time",
    );
    s.add("wall_s", result.wall_s, "s", "the search's wall time");
    s.add_count(
        "pareto_points",
        front.len() as u64,
        "-",
        "designs on the front (pareto.csv)",
    );
    s.add(
        "target_period_s",
        period,
        "s",
        "one target cycle = one crank turn",
    );
    s.add_count(
        "target_samples",
        target.t.len() as u64,
        "-",
        "rows of path.csv",
    );
    s.add("target_scale", scale, "-", "about the target's centroid");
    s.add_count(
        "seed",
        settings.search.seed,
        "-",
        "of the search (same seed, same result)",
    );
    let b = baseline;
    let name = |m: &str| format!("{}{m}", b.prefix);
    let what = |d: &str| format!("{}: {d}", b.name);
    s.add(
        &name("path_rms_m"),
        b.timed_rms,
        "m",
        &what("timed path error, RMS (best phase and placement)"),
    );
    s.add(
        &name("path_max_m"),
        b.timed_max,
        "m",
        &what("timed path error, largest"),
    );
    s.add(
        &name("shape_rms_m"),
        b.shape_rms,
        "m",
        &what("target points to its footplate curve, RMS"),
    );
    s.add(
        &name("min_transmission_angle_deg"),
        b.min_transmission_deg,
        "deg",
        &what("smallest transmission angle over the turn"),
    );
    s.add(
        &name("torque_rms_nm"),
        b.torque_rms,
        "N m",
        &what("crank torque, RMS, same load"),
    );
    s.add(
        &name("torque_peak_nm"),
        b.torque_peak,
        "N m",
        &what("crank torque, largest magnitude"),
    );
    s.add(
        &name("power_peak_w"),
        b.power_peak,
        "W",
        &what("motor power, largest magnitude"),
    );

    // Plots.
    let closed = |pts: &[[f64; 2]]| {
        let mut v = mm(pts.iter().copied());
        if let Some(&first) = v.first() {
            v.push(first);
        }
        v
    };
    let foot = best.footplate_fn();
    let curve: Vec<[f64; 2]> = (0..=360)
        .filter_map(|k| foot(k as f64 * TAU / 360.0).ok())
        .collect();
    let mut path_plot = Plot::new(
        &format!(
            "Footplate path: target, synthesized {} (drawn at t = 0), baseline",
            D::KIND
        ),
        "x (mm)",
        "y (mm)",
    )
    .equal_aspect()
    .series("target", closed(&target.points))
    .series("synthesized footplate", mm(curve.into_iter()))
    .series(&format!("{} (placed)", b.name), closed(&b.curve));
    if let Some(drawing) = best.drawing(best.crank_angle(target.t[0], period)) {
        path_plot = path_plot.series(
            &format!("{} at t = 0", D::KIND),
            mm(drawing.lines.into_iter()),
        );
        for (name, p) in drawing.ground {
            path_plot = path_plot.marker(name, 1e3 * p[0], 1e3 * p[1]);
        }
        let f = drawing.footplate;
        path_plot = path_plot.marker("footplate", 1e3 * f[0], 1e3 * f[1]);
    }
    if problem.hip_at_origin {
        path_plot = path_plot.marker("hip", 0.0, 0.0);
    }
    let error_mm: Vec<f64> = errors.iter().map(|e| 1e3 * e).collect();
    let base_error_mm: Vec<f64> = b
        .path
        .iter()
        .zip(&target.points)
        .map(|(&p, &q)| 1e3 * dist(p, q))
        .collect();
    let mut error_plot = Plot::new(
        "Timed path error along the stride (constant crank speed)",
        "t (s)",
        "error (mm)",
    );
    error_plot = series_over_time(error_plot, "synthesized", &target.t, &error_mm, stance);
    error_plot = error_plot.series(
        b.name,
        target.t.iter().copied().zip(base_error_mm).collect(),
    );
    let tt: Vec<f64> = ev.torque.iter().map(|r| r.t).collect();
    let tau: Vec<f64> = ev.torque.iter().map(|r| r.tau).collect();
    let power: Vec<f64> = ev.torque.iter().map(|r| r.power).collect();
    let load_note = if stance.is_some() {
        "stride load"
    } else {
        "no load"
    };
    let torque_plot = series_over_time(
        Plot::new(
            &format!("Crank torque over the stride ({load_note})"),
            "t (s)",
            "tau (N m)",
        ),
        "tau",
        &tt,
        &tau,
        stance,
    )
    .series(
        &format!("{}, same load", b.name),
        b.torque.iter().map(|r| (r.t, r.tau)).collect(),
    );
    let power_plot = series_over_time(
        Plot::new("Motor power over the stride", "t (s)", "power (W)"),
        "power",
        &tt,
        &power,
        stance,
    );
    let mut pareto_plot = Plot::new(
        "Pareto front: timed path error against RMS crank torque",
        "path error, RMS (mm)",
        "crank torque, RMS (N m)",
    )
    .series(
        "front",
        front
            .iter()
            .map(|p| (1e3 * p.timed_rms, p.torque_rms))
            .collect(),
    );
    for p in &front {
        pareto_plot = pareto_plot.marker("", 1e3 * p.timed_rms, p.torque_rms);
    }
    pareto_plot = pareto_plot.marker("reported design", 1e3 * ev.timed_rms, ev.torque_rms);

    let files = vec![
        (
            "model.rs",
            model_rs(problem, settings, result, scale, entry).into_bytes(),
        ),
        ("path.csv", csv(&path, "path.csv")?),
        ("torque.csv", csv(&torque, "torque.csv")?),
        ("pareto.csv", csv(&pareto, "pareto.csv")?),
        ("summary.csv", csv(&s.to_table(), "summary.csv")?),
        ("path.svg", plot_svg(&[path_plot])?.into_bytes()),
        ("error.svg", plot_svg(&[error_plot])?.into_bytes()),
        (
            "torque.svg",
            plot_svg(&[torque_plot, power_plot])?.into_bytes(),
        ),
        ("pareto.svg", plot_svg(&[pareto_plot])?.into_bytes()),
    ];
    Ok(Files { files, summary: s })
}

#[cfg(test)]
mod tests {
    use super::super::{Args, Problem};
    use super::*;
    use linkage_synth::design::FourBarDesign;
    use linkage_synth::search::{ParetoPoint, SearchResult};

    /// The points of the four-bar at crank angle `q`: O0, O1, O2, O4, O3 (the footplate), or
    /// `None` where it does not assemble.
    fn linkage_points(d: &FourBarDesign, q: f64) -> Option<[[f64; 2]; 5]> {
        let o0 = d.crank_pivot;
        let o4 = d.rocker_pivot;
        let o1 = [o0[0] + d.crank * q.cos(), o0[1] + d.crank * q.sin()];
        let (dx, dy) = (o4[0] - o1[0], o4[1] - o1[1]);
        let l = dx.hypot(dy);
        let a = (d.coupler * d.coupler - d.rocker * d.rocker + l * l) / (2.0 * l);
        let h2 = d.coupler * d.coupler - a * a;
        if !(l > 0.0 && h2 >= 0.0) {
            return None;
        }
        let (ux, uy) = (dx / l, dy / l);
        let h = match d.branch {
            Side::Left => h2.sqrt(),
            Side::Right => -h2.sqrt(),
        };
        let o2 = [o1[0] + a * ux - h * uy, o1[1] + a * uy + h * ux];
        let o3 = d.footplate(q).ok()?;
        Some([o0, o1, o2, o4, o3])
    }

    fn stride_problem() -> Problem {
        let args = Args {
            target: None,
            scale: crate::Written::new(1.0, "1"),
            out: "unused".into(),
            seed: None,
            budget: None,
            job: crate::JobArgs {
                quiet: true,
                ..Default::default()
            },
            mechanism: super::super::Mechanism::FourBar,
            name: None,
        };
        Problem::new(&args, &Settings::default(), &mut |_| {}).unwrap()
    }

    /// The GaitTrainer as a design, phased and placed as the baseline is.
    fn placed_gait_trainer(problem: &Problem) -> FourBarDesign {
        let period = problem.target.period();
        let fit =
            linkage_synth::constant_speed_fit(&models::GaitTrainer, &problem.target, period, false)
                .unwrap();
        let mut d = FourBarDesign::gait_trainer();
        d.sense = fit.sense;
        d.phase = fit.q0;
        let path = linkage_synth::evaluate::timed_path(&d, &problem.target).unwrap();
        let n = path.len() as f64;
        let mean = |k: usize, p: &[[f64; 2]]| p.iter().map(|p| p[k]).sum::<f64>() / n;
        let shift = [0, 1].map(|k| mean(k, &problem.target.points) - mean(k, &path));
        d.crank_pivot = [d.crank_pivot[0] + shift[0], d.crank_pivot[1] + shift[1]];
        d.rocker_pivot = [d.rocker_pivot[0] + shift[0], d.rocker_pivot[1] + shift[1]];
        d
    }

    #[test]
    fn the_baseline_is_the_gait_trainer_design_placed_and_the_files_agree() {
        let problem = stride_problem();
        let settings = Settings::default();
        let baseline = Baseline::measure(&models::GaitTrainer, &problem).unwrap();
        // The figure: 82 mm RMS at full size.
        assert!(
            (baseline.timed_rms - 0.0824).abs() < 5e-4,
            "{}",
            baseline.timed_rms
        );
        assert!(baseline.shape_rms < baseline.timed_rms);
        let design = placed_gait_trainer(&problem);
        let ev = linkage_synth::evaluate(&design, &problem.target, &problem.load, &settings.mass)
            .unwrap();
        // The same geometry, evaluated by the library and by the baseline's own code.
        for (a, b) in ev.path.iter().zip(&baseline.path) {
            assert!(dist(*a, *b) < 1e-9, "{a:?} {b:?}");
        }
        assert!((ev.timed_rms - baseline.timed_rms).abs() < 1e-9);
        assert!((ev.min_transmission_deg - baseline.min_transmission_deg).abs() < 0.01);
        assert!((ev.shape_rms - baseline.shape_rms).abs() < 1e-4);
        // The drawn linkage closes its loop and carries the library's footplate.
        for q in [0.0, 1.0, 2.5, 4.0] {
            let [o0, o1, o2, o4, o3] = linkage_points(&design, q).unwrap();
            assert!((dist(o0, o1) - design.crank).abs() < 1e-12);
            assert!((dist(o1, o2) - design.coupler).abs() < 1e-12);
            assert!((dist(o4, o2) - design.rocker).abs() < 1e-12);
            assert!((dist(o2, o3) - design.arm).abs() < 1e-9, "q = {q}");
        }
        // The drawing of the generated pose: the same points.
        for q in [0.0, 1.0, 2.5, 4.0] {
            let [o0, o1, o2, o4, o3] = linkage_points(&design, q).unwrap();
            let drawn = design.drawing(q).unwrap();
            let gap = [f64::NAN; 2];
            for (a, b) in drawn.lines.iter().zip([o0, o1, o2, o4, gap, o1, o3, o2]) {
                assert!(dist(*a, b) < 1e-12 || (a[0].is_nan() && b[0].is_nan()));
            }
            assert_eq!(drawn.ground, [("O0", o0), ("O4", o4)]);
            assert!(dist(drawn.footplate, o3) < 1e-12);
        }
        let result = SearchResult {
            best: design,
            pareto: vec![ParetoPoint {
                design,
                timed_rms: ev.timed_rms,
                torque_rms: ev.torque_rms,
            }],
            designs: vec![design],
            evaluation: ev,
            evaluations: 10,
            wall_s: 0.5,
        };
        let files = files(&problem, &settings, &result, &baseline, 1.0, "Stride").unwrap();
        let names: Vec<&str> = files.files.iter().map(|f| f.0).collect();
        assert_eq!(
            names,
            [
                "model.rs",
                "path.csv",
                "torque.csv",
                "pareto.csv",
                "summary.csv",
                "path.svg",
                "error.svg",
                "torque.svg",
                "pareto.svg"
            ]
        );
        assert_eq!(files.summary.get("evaluations_per_s"), Some(20.0));
        // Counts print as integers, other values with 4 significant digits.
        let text = files.summary.to_terminal();
        let shown = |m: &str| {
            let row = text.lines().find(|l| l.starts_with(&format!("| {m} ")));
            row.unwrap().split('|').nth(2).unwrap().trim().to_string()
        };
        assert_eq!(
            ["evaluations", "pareto_points", "target_samples", "seed"].map(shown),
            ["10", "1", "119", "1"]
        );
        assert_eq!(shown("evaluations_per_s"), "20.00");
        assert_eq!(shown("target_scale"), "1.000");
        let model = String::from_utf8(files.files[0].1.clone()).unwrap();
        assert!(model.contains("\npub Stride {\n"), "{model}");
        assert_eq!(
            files.summary.get("path_rms_m"),
            Some(result.evaluation.timed_rms)
        );
        let pareto = String::from_utf8(files.files[3].1.clone()).unwrap();
        let row: Vec<&str> = pareto.lines().nth(1).unwrap().split(',').collect();
        assert_eq!(row[2], "1", "the reported design is marked");
        assert_eq!(row[12], "right");
    }

    #[test]
    fn shape_distance_to_a_square() {
        let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert_eq!(shape_rms(&[[0.5, 0.0]], &square), 0.0);
        assert!(
            (shape_rms(&[[0.5, 0.25], [2.0, 1.0]], &square) - (1.0625_f64 / 2.0).sqrt()).abs()
                < 1e-15
        );
    }

    #[test]
    fn split_keeps_the_lines_joined() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let v = [1.0, 2.0, 3.0, 4.0];
        let [on, off] = split(&t, &v, &[true, true, false, false]);
        assert_eq!(on[..3], [(0.0, 1.0), (1.0, 2.0), (2.0, 3.0)]);
        assert!(on[3].1.is_nan() && off[0].1.is_nan() && off[1].1.is_nan());
        assert_eq!(off[2..], [(2.0, 3.0), (3.0, 4.0)]);
        assert_eq!(
            transitions(&t, &[true, true, false, false]),
            [("toe off", 2)]
        );
    }
}
