//! The study (docs/gait-trainer.md#the-study) on the real `GaitTrainer`: the experiments'
//! numbers, and the `linkage study` command's files, errors and exit codes.

use crate::run::{linkage, stdout};
use linkage_sim::text::xml_escape;
use linkage_sim::{
    dead_centres, simulate, Constant, LogSample, Model, NoForce, SimConfig, ZeroTorque,
};
use linkage_study::report::{format_sig, read_csv, Table};
use linkage_study::{compute, Computed, Context, Experiment, StudyConfig, PAGE_FILE};
use models::GaitTrainer;
use std::path::{Path, PathBuf};

fn study(experiments: &[Experiment], config: &StudyConfig) -> Computed {
    compute(&GaitTrainer, config, experiments, false).expect("the study runs")
}

fn col(t: &Table, name: &str) -> Vec<f64> {
    t.column(name)
        .unwrap_or_else(|| panic!("no column {name} in {:?}", t.columns))
}

/// A fresh directory under the system temp dir (removed first if left over).
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("linkage-study-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// `linkage --model MODEL study -q --out DIR`, expecting success; its stdout.
fn quiet_study(model: &str, dir: &Path) -> String {
    stdout(&[
        "--model",
        model,
        "study",
        "-q",
        "--out",
        dir.to_str().unwrap(),
    ])
}

fn listing(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

/// Checks that `html` is well formed the way the page is written (XHTML style): after the
/// doctype one `<html>` element, every element closed in order (`<x ... />` closes itself), and
/// no `<`, `>` or `&` in text or attribute values but the escapes `&amp;`, `&lt;`, `&gt;`,
/// `&quot;`.
fn check_well_formed(html: &str) {
    let text = |t: &str, at: usize| {
        assert!(!t.contains('>'), "a bare > at byte {at}: {t}");
        for (i, _) in t.match_indices('&') {
            assert!(
                ["&amp;", "&lt;", "&gt;", "&quot;"]
                    .iter()
                    .any(|e| t[i..].starts_with(e)),
                "a bare & at byte {}: {}",
                at + i,
                &t[i..(i + 12).min(t.len())]
            );
        }
    };
    let mut rest = html
        .strip_prefix("<!DOCTYPE html>")
        .expect("the page starts with its doctype");
    let mut at = html.len() - rest.len();
    let mut open: Vec<&str> = Vec::new();
    let mut roots = 0;
    while let Some(lt) = rest.find('<') {
        let between = &rest[..lt];
        text(between, at);
        if open.is_empty() {
            assert!(between.trim().is_empty(), "text outside <html>: {between}");
        }
        let gt = lt + rest[lt..].find('>').expect("a tag is closed");
        let tag = &rest[lt + 1..gt];
        assert!(!tag.contains('<'), "a < inside the tag at byte {}", at + lt);
        text(tag, at + lt + 1);
        if let Some(name) = tag.strip_prefix('/') {
            assert_eq!(open.pop(), Some(name), "</{name}> at byte {}", at + lt);
        } else if !tag.ends_with('/') {
            let name = tag.split_whitespace().next().expect("a tag has a name");
            roots += usize::from(open.is_empty());
            open.push(name);
        }
        rest = &rest[gt + 1..];
        at += gt + 1;
    }
    assert!(rest.trim().is_empty(), "text after </html>: {rest}");
    assert_eq!(open, Vec::<&str>::new(), "elements left open");
    assert_eq!(roots, 1, "one root element");
}

/// `dir/index.html`, checked: well formed; nothing from elsewhere (no `http://` or `https://`,
/// no script); every other file of `dir` linked and every SVG shown as an image; every link and
/// image naming a file of `dir` or an anchor of the page; each row of `summary.csv` (metric,
/// value to 4 digits, unit) a row of its summary table, and no other rows. Returns the page.
fn check_page(dir: &Path) -> String {
    let page = std::fs::read_to_string(dir.join(PAGE_FILE)).expect("index.html is written");
    check_well_formed(&page);
    for bad in ["http://", "https://", "<script", "<link", "url("] {
        assert!(!page.contains(bad), "the page has {bad}");
    }
    let files: Vec<String> = listing(dir).into_iter().map(|(n, _)| n).collect();
    for f in files.iter().filter(|f| *f != PAGE_FILE) {
        assert!(
            page.contains(&format!("<a href=\"{f}\">")),
            "{f} not linked"
        );
        if f.ends_with(".svg") {
            assert!(page.contains(&format!("<img src=\"{f}\"")), "{f} not shown");
        }
    }
    for attr in ["href=\"", "src=\""] {
        for (i, _) in page.match_indices(attr) {
            let value = &page[i + attr.len()..];
            let value = &value[..value.find('"').unwrap()];
            match value.strip_prefix('#') {
                Some(id) => assert!(page.contains(&format!(" id=\"{id}\"")), "no #{id}"),
                None => assert!(
                    files.iter().any(|f| f == value),
                    "{value} is not in {dir:?}"
                ),
            }
        }
    }
    let summary = read_csv(&dir.join("summary.csv")).unwrap();
    for r in &summary.rows {
        let row = format!(
            "<tr><td>{}</td><td class=\"num\">{}</td><td>{}</td>",
            xml_escape(&r[0].to_field()),
            format_sig(r[1].as_f64(), 4),
            xml_escape(&r[2].to_field())
        );
        assert!(page.contains(&row), "the page lacks {row}");
    }
    assert_eq!(
        page.matches("<tr>").count(),
        summary.rows.len() + 1,
        "header and rows"
    );
    page
}

/// The experiments the page has a section for, in order.
fn page_sections(page: &str) -> Vec<Experiment> {
    Experiment::ALL
        .into_iter()
        .filter(|e| page.contains(&format!("<h2 id=\"{}\">", e.id())))
        .collect()
}

// ---------------------------------------------------------------------------------------------
// E2: the plan reaches the dead centre with finite rate and acceleration
// ---------------------------------------------------------------------------------------------

#[test]
fn e2_reaches_the_folded_dead_centre_with_finite_rate_and_acceleration() {
    let c = study(&[Experiment::E2], &StudyConfig::default());
    let t = c.table("e2_trajectory.csv").unwrap();
    assert_eq!(
        t.columns,
        ["t", "x", "y", "xd", "yd", "xdd", "ydd", "q", "qd", "qdd"]
    );
    assert_eq!(t.len(), 1001, "1 s at 1 ms");
    let (time, q, qd, qdd) = (col(t, "t"), col(t, "q"), col(t, "qd"), col(t, "qdd"));
    assert_eq!(time[0], 0.0);
    assert_eq!(time[1000], 1.0);
    for r in &t.rows {
        assert!(r.iter().all(|c| c.as_f64().is_finite()), "{r:?}");
    }
    // Starts at q = 0 at rest, ends exactly on the folded dead centre.
    assert!(q[0].abs() < 1e-12 && qd[0].abs() < 1e-12);
    let dc = dead_centres(&GaitTrainer).unwrap();
    assert!(
        (q[1000] - dc.folded).abs() < 1e-9,
        "{} vs {}",
        q[1000],
        dc.folded
    );
    let (x, y) = (col(t, "x"), col(t, "y"));
    // There the wrist is at |O2 - O0| = L2 - L1 and at rest.
    assert!((x[1000].hypot(y[1000]) - (0.438 - 0.185)).abs() < 1e-9);
    assert!(col(t, "xd")[1000].abs() < 1e-12 && col(t, "yd")[1000].abs() < 1e-12);
    // The crank passes the dead centre with a finite, non-zero rate and a finite acceleration
    // (4.56 rad/s and -3.6 rad/s^2 seen).
    assert!(qd[1000] > 1.0 && qd[1000] < 20.0, "qd(T) = {}", qd[1000]);
    assert!(qdd[1000].abs() < 100.0, "qdd(T) = {}", qdd[1000]);
    // The rates are the analytic derivatives: central differences of the 1 ms samples agree.
    // Truncation h^2 |q'''| / 6 with |q'''| < 1e3 rad/s^3 is below 2e-4 rad/s; the tolerances
    // are 5e-4 rad/s and 5e-3 rad/s^2 (+ 1e-3 relative).
    let h = 1e-3;
    for k in 1..1000 {
        let fd = (q[k + 1] - q[k - 1]) / (2.0 * h);
        assert!(
            (fd - qd[k]).abs() < 5e-4 + 1e-3 * qd[k].abs(),
            "t = {}: qd {} vs {fd}",
            time[k],
            qd[k]
        );
        let fdd = (qd[k + 1] - qd[k - 1]) / (2.0 * h);
        assert!(
            (fdd - qdd[k]).abs() < 5e-3 + 1e-3 * qdd[k].abs(),
            "t = {}: qdd {} vs {fdd}",
            time[k],
            qdd[k]
        );
    }
    // No spikes: the acceleration changes by less than 1 rad/s^2 per millisecond everywhere,
    // also over the last step into the dead centre.
    for k in 0..1000 {
        assert!((qdd[k + 1] - qdd[k]).abs() < 1.0, "jump at t = {}", time[k]);
    }
    assert_eq!(c.metric("e2_qd_end"), Some(qd[1000]));
}

#[test]
fn a_quintic_e2_stops_short_of_the_dead_centre_at_rest() {
    use linkage_study::config::WristProfile;
    let mut cfg = StudyConfig::default();
    cfg.e2.profile = WristProfile::Quintic;
    cfg.e2.stop_short_deg = 2.0;
    // 0.1 ms samples: near the end the quintic's |qdd| rises to its peak within ~20 ms.
    cfg.e2.sample_rate_hz = 10_000.0;
    let c = study(&[Experiment::E2, Experiment::E3], &cfg);
    let t = c.table("e2_trajectory.csv").unwrap();
    let n = 10_000;
    assert_eq!(t.len(), n + 1);
    let (q, qd, qdd) = (col(t, "q"), col(t, "qd"), col(t, "qdd"));
    let dc = dead_centres(&GaitTrainer).unwrap();
    assert!(q[0].abs() < 1e-12);
    assert!(
        (q[n] - (dc.folded - 2f64.to_radians())).abs() < 1e-9,
        "{} vs {}",
        q[n],
        dc.folded
    );
    assert!((c.metric("e2_end_dc_gap").unwrap() - 2.0).abs() < 1e-9);
    // At rest at both ends: wrist velocity and acceleration zero, and so the crank's.
    for k in [0, n] {
        for name in ["xd", "yd", "xdd", "ydd"] {
            assert!(col(t, name)[k].abs() < 1e-12, "{name}[{k}]");
        }
        assert!(qd[k].abs() < 1e-12 && qdd[k].abs() < 1e-9, "k = {k}");
    }
    // Analytic rates: central differences of the samples agree. Truncation h^2 |q'''| / 6 and
    // h^2 |q''''| / 6 with |q'''| up to ~1e4 rad/s^3 and |q''''| up to ~1e6 rad/s^4 in the
    // last 20 ms: 2e-5 rad/s and 2e-3 rad/s^2; tolerances 1e-4 rad/s, 1e-2 rad/s^2 (+ 1e-3
    // relative; the peak |qdd| is 73 rad/s^2).
    let h = 1e-4;
    let mut peak = 0.0f64;
    for k in 1..n {
        let fd = (q[k + 1] - q[k - 1]) / (2.0 * h);
        assert!(
            (fd - qd[k]).abs() < 1e-4 + 1e-3 * qd[k].abs(),
            "k = {k}: {fd} vs {}",
            qd[k]
        );
        let fdd = (qd[k + 1] - qd[k - 1]) / (2.0 * h);
        assert!(
            (fdd - qdd[k]).abs() < 1e-2 + 1e-3 * qdd[k].abs(),
            "k = {k}: {fdd} vs {}",
            qdd[k]
        );
        peak = peak.max(qdd[k].abs());
    }
    assert_eq!(c.metric("e2_peak_qdd"), Some(peak));
    assert!(c
        .notes()
        .iter()
        .any(|n| n.contains("quintic") && n.contains("2 deg short")));
    // The cubic stopping as short also ends at rest, with a finite qdd(T).
    cfg.e2.profile = WristProfile::Cubic;
    let c = study(&[Experiment::E2], &cfg);
    let t = c.table("e2_trajectory.csv").unwrap();
    assert!(col(t, "qd")[n].abs() < 1e-12 && col(t, "qdd")[n].is_finite());
    // A stop longer than the motion is a failure of the run, not a skip.
    cfg.e2.stop_short_deg = 200.0;
    let e = compute(&GaitTrainer, &cfg, &[Experiment::E2], false).unwrap_err();
    assert!(e.to_string().contains("e2.stop_short_deg = 200"), "{e}");
}

// ---------------------------------------------------------------------------------------------
// E4, E5: tracking, and CTC reproducing the E3 torque
// ---------------------------------------------------------------------------------------------

#[test]
fn high_gain_pd_and_ctc_track_e2_while_low_gain_pd_does_not() {
    let c = study(&[Experiment::E4, Experiment::E5], &StudyConfig::default());
    let m = |n: &str| c.metric(n).unwrap_or_else(|| panic!("no metric {n}"));
    // Stated errors (seen: low 0.064 rad, high 5.4e-4 rad, CTC 2.0e-4 rad, high PD with load
    // 2.2e-3 rad, CTC with the unknown load 0.45 rad).
    assert!(m("e4_high_max_err") < 1e-3, "{}", m("e4_high_max_err"));
    assert!(m("e5_max_err") < 5e-4, "{}", m("e5_max_err"));
    assert!(m("e4_low_max_err") > 0.03, "{}", m("e4_low_max_err"));
    assert!(m("e4_low_max_err") > 50.0 * m("e4_high_max_err"));
    assert!(m("e4_high_load_max_err") < 5e-3);
    // CTC without load knowledge yields to the patient (compliant), PD does not.
    assert!(m("e5_load_max_err") > 0.1 && m("e5_load_max_err") < 1.5);
    assert!(m("e5_load_max_err") > 50.0 * m("e4_high_load_max_err"));
    // The logs: t,q_ref,q,qd,tau at the controller rate over the 1 s plan.
    for f in [
        "e4_pd_low.csv",
        "e4_pd_high.csv",
        "e4_pd_high_load.csv",
        "e5_ctc.csv",
        "e5_ctc_load.csv",
        "e5_ctc_mismatch.csv",
    ] {
        let t = c.table(f).unwrap();
        assert_eq!(t.columns, ["t", "q_ref", "q", "qd", "tau"], "{f}");
        assert_eq!(t.len(), 1001, "{f}");
        let time = col(t, "t");
        assert!((time[1] - 1e-3).abs() < 1e-15 && time[1000] == 1.0);
        let err = col(t, "q_ref")
            .iter()
            .zip(col(t, "q"))
            .map(|(r, q)| (r - q).abs())
            .fold(0.0, f64::max);
        let metric = match f {
            "e4_pd_low.csv" => "e4_low_max_err",
            "e4_pd_high.csv" => "e4_high_max_err",
            "e4_pd_high_load.csv" => "e4_high_load_max_err",
            "e5_ctc.csv" => "e5_max_err",
            "e5_ctc_mismatch.csv" => "e5_mismatch_max_err",
            _ => "e5_load_max_err",
        };
        assert_eq!(err, m(metric), "{f}");
    }
}

#[test]
fn ctc_with_a_perfect_model_and_no_load_applies_the_e3_required_torque() {
    let max_dev = |rate: f64| {
        let mut cfg = StudyConfig::default();
        cfg.sim.rate_hz = rate;
        let c = study(&[Experiment::E3, Experiment::E5], &cfg);
        let e3 = c.table("e3_torque.csv").unwrap();
        let e5 = c.table("e5_ctc.csv").unwrap();
        let (t3, tau3) = (col(e3, "t"), col(e3, "tau_free"));
        let (t5, tau5) = (col(e5, "t"), col(e5, "tau"));
        // E3 is sampled at 1 kHz; the CTC log at the controller rate (a multiple of it).
        let every = (rate / 1000.0).round() as usize;
        let mut worst = 0.0f64;
        for k in 0..t3.len() {
            assert!((t5[k * every] - t3[k]).abs() < 1e-12);
            worst = worst.max((tau5[k * every] - tau3[k]).abs());
        }
        // On the reference at t = 0 the law is the inverse dynamics exactly.
        assert!((tau5[0] - tau3[0]).abs() < 1e-12);
        let peak = tau3.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        (worst, peak)
    };
    // The only difference is the zero-order hold's lag, O(tau' dt): below 1 % of the peak at
    // 1 kHz (0.46 % seen), and first order in the control period.
    let (d1, peak) = max_dev(1000.0);
    assert!(d1 < 0.01 * peak, "1 kHz: {d1} N m of {peak} N m");
    let (d10, _) = max_dev(10_000.0);
    let ratio = d1 / d10;
    assert!(
        ratio > 5.0 && ratio < 20.0,
        "first order in dt: ratio {ratio}"
    );
}

/// E3 and E8 cross-check the generated (Lagrange) torque against the Newton-Euler formulation
/// and report the largest difference in the summary; here it is held to account. Both are exact
/// formulations in f64 (round-off ~1e-13 of the torque, see `tests/tests/formulations.rs`), so
/// 1e-9 of the peak leaves four orders of margin; a modelling error is O(1) of it.
#[test]
fn e3_and_e8_agree_with_newton_euler() {
    let c = study(&[Experiment::E3, Experiment::E8], &StudyConfig::default());
    let m = |n: &str| c.metric(n).unwrap_or_else(|| panic!("no metric {n}"));
    // No state was skipped by the cross-check (a skipped state would not count in the max).
    let notes = c.notes();
    assert!(
        !notes.iter().any(|n| n.contains("Newton-Euler")),
        "{notes:?}"
    );
    let peak3 = m("e3_peak_tau_free").max(m("e3_peak_tau_load"));
    assert!(peak3 > 1.0, "E3 peak {peak3} N m");
    let d3 = m("e3_ne_max_diff");
    assert!(
        d3 < 1e-9 * peak3,
        "E3: {d3} N m off Newton-Euler, peak {peak3} N m"
    );
    // E8 is torque per newton of footplate force (N m/N); its peak is the largest |J|.
    let peak8 = m("e8_peak_tau_per_fx")
        .abs()
        .max(m("e8_peak_tau_per_fy").abs());
    assert!(peak8 > 0.01, "E8 peak {peak8} N m/N");
    let d8 = m("e8_ne_max_diff");
    assert!(
        d8 < 1e-9 * peak8,
        "E8: {d8} N m/N off Newton-Euler, peak {peak8} N m/N"
    );
}

/// E1's Grashof margin and transmission-angle extremes against their closed form from the
/// seed's numbers: the transmission angle at the wrist is extreme where the crank tip lies on the
/// line O0 O4 (|O1 O4| = g -+ L1), cos mu = (L2^2 + L4^2 - d^2) / (2 L2 L4).
#[test]
fn e1_reports_the_grashof_class_and_the_transmission_angle() {
    let c = study(&[Experiment::E1], &StudyConfig::default());
    let m = |n: &str| c.metric(n).unwrap_or_else(|| panic!("no metric {n}"));
    let (l1, l2, l4, g) = (0.185, 0.438, 0.454, 0.5475_f64.hypot(0.330));
    // Ground 639.3 mm is the longest, the crank the shortest: s + l = 824.3 < 892 mm.
    assert!((m("e1_grashof_margin") - (l2 + l4 - l1 - g)).abs() < 1e-12);
    let mu = |d: f64| {
        ((l2 * l2 + l4 * l4 - d * d) / (2.0 * l2 * l4))
            .acos()
            .to_degrees()
    };
    // Sampled at the 1 deg grid: within mu'' (1 deg)^2 / 8 < 0.01 deg of the extremes.
    assert!((m("e1_transmission_min") - mu(g - l1)).abs() < 0.01);
    assert!((m("e1_transmission_max") - mu(g + l1)).abs() < 0.01);
    let toward_o4 = 0.330_f64.atan2(0.5475).to_degrees();
    assert!((m("e1_q_transmission_min") - toward_o4).abs() <= 0.5);
    assert!((m("e1_q_transmission_max") - (toward_o4 + 180.0)).abs() <= 0.5);
}

// ---------------------------------------------------------------------------------------------
// The plant differs from the controllers' model; encoder feedback
// ---------------------------------------------------------------------------------------------

#[test]
fn a_foot_mass_adds_m_j_squared_to_the_plants_d11_only() {
    let mut cfg = StudyConfig::default();
    cfg.plant.foot_mass_kg = 1.5;
    let ctx = Context::new(&GaitTrainer, &cfg, false);
    for q_deg in [0.0, 60.0, 176.6, 250.0, 348.9] {
        let q = f64::to_radians(q_deg);
        let model = ctx.model.terms(q, 0.0).unwrap();
        let plant = ctx.plant().terms(q, 0.0).unwrap();
        // The controllers' model is the unmodified GaitTrainer.
        assert_eq!(model, GaitTrainer.terms(q, 0.0).unwrap());
        let j = model.jacobian;
        let want = 1.5 * (j[0] * j[0] + j[1] * j[1]);
        let got = plant.d11 - model.d11;
        assert!(want > 0.0);
        assert!(
            (got - want).abs() <= 1e-12 * want,
            "q = {q_deg} deg: d11 grows by {got}, m |J|^2 = {want}"
        );
        // The foot's weight: g grows by m g0 J_y.
        let dg = plant.g - model.g;
        assert!((dg - 1.5 * 9.81 * j[1]).abs() <= 1e-9 * (1.0 + dg.abs()));
    }
    // Without a foot mass the plant is the model itself.
    let cfg = StudyConfig::default();
    let ctx = Context::new(&GaitTrainer, &cfg, false);
    assert_eq!(
        ctx.plant().terms(1.0, 2.0).unwrap(),
        GaitTrainer.terms(1.0, 2.0).unwrap()
    );
}

#[test]
fn ctc_tracks_worse_with_an_unknown_foot_but_within_its_disturbance_bound() {
    let c = study(&[Experiment::E2, Experiment::E5], &StudyConfig::default());
    let m = |n: &str| c.metric(n).unwrap_or_else(|| panic!("no metric {n}"));
    let (perfect, mismatch) = (m("e5_max_err"), m("e5_mismatch_max_err"));
    assert_eq!(m("e5_mismatch_foot_mass"), 1.5);
    // Default plant and exact feedback: no settings rows.
    assert_eq!(c.metric("plant_foot_mass"), None);
    assert_eq!(c.metric("encoder_counts_per_rev"), None);

    // Why it is larger: the 1.5 kg foot is 12 % of the 12.6 kg of links, adds 4 % to 40 % to
    // d11 along the plan, and its weight m g0 J_y (up to 0.96 N m) is 4.9 % of the 300 N load
    // that gives CTC 0.45 rad; CTC cancels none of it. Seen: 0.0221 rad against 2.0e-4 rad
    // with the perfect model, so "larger" is asserted with a factor 20.
    assert!(
        mismatch > 20.0 * perfect,
        "unknown foot {mismatch} rad vs perfect model {perfect} rad"
    );
    // Why it is bounded: with the plant d_p qdd + c_p qd + g_p = tau and the law on the model,
    // the error e = q_ref - q obeys e'' + Kv e' + Kp e = w, w = (dd11 qdd + dc11 qd + dg) / d11
    // (dd11, dc11, dg: plant minus model). Kp = 150, Kv = 70 give real poles (-2.2, -67.8),
    // so the impulse response is non-negative with integral 1 / Kp, and from e(0) = e'(0) = 0
    // |e| <= sup |w| / Kp. sup |w| / Kp along the reference is 0.041 rad (mostly the foot's
    // weight); the slow pole (0.46 s) keeps the 1 s run at about half of it. The bound takes
    // 1.2 x that (w is evaluated on the reference, not on the state 0.02 rad away) plus
    // 1e-3 rad for the zero-order hold.
    let mut cfg = StudyConfig::default();
    cfg.plant.foot_mass_kg = 1.5;
    let ctx = Context::new(&GaitTrainer, &cfg, false);
    let e2 = c.table("e2_trajectory.csv").unwrap();
    let (q, qd, qdd) = (col(e2, "q"), col(e2, "qd"), col(e2, "qdd"));
    let mut sup_w = 0.0f64;
    for k in 0..q.len() {
        let a = ctx.model.terms(q[k], qd[k]).unwrap();
        let p = ctx.plant().terms(q[k], qd[k]).unwrap();
        let w = ((p.d11 - a.d11) * qdd[k] + (p.c11 - a.c11) * qd[k] + (p.g - a.g)) / a.d11;
        sup_w = sup_w.max(w.abs());
    }
    let bound = 1.2 * sup_w / cfg.e5.kp + 1e-3;
    assert!(bound > 0.03 && bound < 0.06, "bound {bound} rad");
    assert!(mismatch < bound, "{mismatch} rad vs bound {bound} rad");

    // The same foot as the plant's own (plant.foot_mass_kg) gives the main CTC run the same
    // plant, hence exactly the same error, and the summary names the plant.
    let c2 = study(&[Experiment::E5], &cfg);
    assert_eq!(c2.metric("e5_max_err"), Some(mismatch));
    assert_eq!(c2.metric("plant_foot_mass"), Some(1.5));
    assert_eq!(c2.metric("encoder_counts_per_rev"), Some(0.0));
    assert!(c2.notes().iter().any(|n| n.contains("1.5 kg foot")));
    // 0 disables the mismatch run.
    let mut off = StudyConfig::default();
    off.e5.mismatch_foot_mass_kg = 0.0;
    let c3 = study(&[Experiment::E5], &off);
    assert!(c3.table("e5_ctc_mismatch.csv").is_none());
    assert_eq!(c3.metric("e5_mismatch_max_err"), None);
}

#[test]
fn high_gain_pd_tracks_e2_through_a_4096_count_encoder() {
    let exact = study(&[Experiment::E4], &StudyConfig::default());
    let mut cfg = StudyConfig::default();
    cfg.sim.encoder_counts_per_rev = 4096;
    let c = study(&[Experiment::E4], &cfg);
    let m = |n: &str| c.metric(n).unwrap();
    let err = m("e4_high_max_err");
    // One count is 2 pi / 4096 = 1.53 mrad: the fed-back angle is off by up to half a count,
    // and the backward-difference rate moves in steps of 1.53 rad/s, i.e. Kd x 1.53 = 307 N m
    // torque pulses for one 1 ms period, each moving qd by under 2 rad/s (d11 >= 0.15 kg m^2)
    // and q by under 1 mrad before Kp pulls it back. Seen: 1.9e-3 rad (1.2 counts; exact
    // feedback 5.4e-4 rad). Bound 5e-3 rad (3.3 counts), still 10x below the low-gain PD.
    assert!(err < 5e-3, "PD through the encoder: {err} rad");
    assert!(err < 0.1 * m("e4_low_max_err"));
    // The encoder is really in the loop: worse than exact feedback, and the rate steps show
    // in the torque (seen 592 N m peak against 9.5 N m with exact feedback).
    assert!(err > exact.metric("e4_high_max_err").unwrap());
    assert!(m("e4_high_peak_tau") > 100.0, "{}", m("e4_high_peak_tau"));
    assert_eq!(c.metric("encoder_counts_per_rev"), Some(4096.0));
    assert_eq!(c.metric("plant_foot_mass"), Some(0.0));
}

// ---------------------------------------------------------------------------------------------
// E6: stiffness
// ---------------------------------------------------------------------------------------------

#[test]
fn impedance_footplate_yields_by_f_over_k_along_its_path() {
    // A steady 10 N push along the footplate's path tangent at q = 0 against K = 2e4 N/m must
    // move the footplate by F/K = 0.5 mm. The path curves and its speed ratio |J| changes
    // (d|J|/dq / |J| ~ 1.5 here), so the exact equilibrium differs from F/K by about
    // 2 x 1.5 x dq ~ 1 % at dq = 3.6 mrad; tolerance 2 %.
    let j = GaitTrainer.terms(0.0, 0.0).unwrap().jacobian;
    let mut cfg = StudyConfig::default();
    cfg.e6.q_deg = 0.0;
    cfg.e6.force_n = 10.0;
    cfg.e6.sweep_n = vec![];
    cfg.e6.direction_deg = j[1].atan2(j[0]).to_degrees();
    cfg.e6.impedance_k = Some(20_000.0);
    cfg.e6.impedance_b = Some(600.0);
    let c = study(&[Experiment::E6], &cfg);
    let want = 10.0 / 20_000.0;
    let got = c.metric("e6_impedance_deflection").unwrap();
    assert!(
        (got - want).abs() < 0.02 * want,
        "{got} m vs F/K = {want} m"
    );
    let tangential = c.metric("e6_impedance_tangential").unwrap();
    assert!((tangential - want).abs() < 0.02 * want);
    assert!((c.metric("e6_impedance_expected").unwrap() - want).abs() < 1e-12);
    // And exactly where the impedance law balances the force (settled to 1e-9 m).
    let exact = c.metric("e6_impedance_static").unwrap();
    assert!((got - exact).abs() < 1e-9, "{got} vs {exact}");
}

#[test]
fn pd_is_stiff_and_ctc_compliant_under_a_steady_push() {
    let c = study(&[Experiment::E6], &StudyConfig::default());
    let t = c.table("e6_stiffness.csv").unwrap();
    assert_eq!(t.columns, ["controller", "force_n", "deflection_m"]);
    assert_eq!(t.len(), 15, "3 controllers x 5 forces");
    let pd = c.metric("e6_pd_deflection").unwrap();
    let ctc = c.metric("e6_ctc_deflection").unwrap();
    // 100 N down at q = 0: PD about 0.03 mm, CTC about 20 mm.
    assert!(pd < 1e-4, "PD {pd} m");
    assert!(ctc > 5e-3 && ctc > 100.0 * pd, "CTC {ctc} m vs PD {pd} m");
    // Every run settled where its law balances the force.
    assert!(c.metric("e6_settle_max_diff").unwrap() < 1e-5);
}

// ---------------------------------------------------------------------------------------------
// The simulator on the real model
// ---------------------------------------------------------------------------------------------

#[test]
fn the_simulator_conserves_energy_on_the_gait_trainer() {
    // No torque, no force, no damping: kinetic + potential energy is constant. Released from
    // rest at q = 0 it swings; started at 9 rad/s it turns through both dead centres.
    // RK4 at h = 0.1 ms: local error ~ (w h)^5, far below the tolerance of 1e-8 J.
    let energy = |s: &LogSample| {
        let t = GaitTrainer.terms(s.q, s.qd).unwrap();
        t.kinetic + t.potential
    };
    for qd0 in [0.0, 9.0] {
        let cfg = SimConfig {
            initial: Some((0.0, qd0)),
            joint_damping: 0.0,
            ..SimConfig::default()
        };
        let hold = Constant::new(0.0, 5.0).unwrap();
        let log = simulate(&GaitTrainer, &mut ZeroTorque, &hold, &NoForce, &cfg).unwrap();
        let e0 = energy(&log[0]);
        let drift = log
            .iter()
            .map(|s| (energy(s) - e0).abs())
            .fold(0.0, f64::max);
        assert!(drift < 1e-8, "qd0 = {qd0}: drift {drift} J");
        let fastest = log.iter().map(|s| s.qd.abs()).fold(0.0, f64::max);
        assert!(fastest > 1.0, "it moves");
        if qd0 > 0.0 {
            let turned = log.last().unwrap().q - log[0].q;
            assert!(turned > std::f64::consts::TAU, "full turns: {turned} rad");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The command
// ---------------------------------------------------------------------------------------------

/// Every required file with its exact header.
const FILES: [(&str, &str); 15] = [
    (
        "e1_kinematics.csv",
        "q_deg,O1x,O1y,O2x,O2y,O3x,O3y,phi2,phi4",
    ),
    ("e1_dead_centres.csv", "kind,q_deg,O2x,O2y"),
    ("e2_trajectory.csv", "t,x,y,xd,yd,xdd,ydd,q,qd,qdd"),
    ("e3_torque.csv", "t,tau_free,tau_load"),
    ("e4_pd_low.csv", "t,q_ref,q,qd,tau"),
    ("e4_pd_high.csv", "t,q_ref,q,qd,tau"),
    ("e4_pd_high_load.csv", "t,q_ref,q,qd,tau"),
    ("e5_ctc.csv", "t,q_ref,q,qd,tau"),
    ("e5_ctc_load.csv", "t,q_ref,q,qd,tau"),
    ("e5_ctc_mismatch.csv", "t,q_ref,q,qd,tau"),
    ("e6_stiffness.csv", "controller,force_n,deflection_m"),
    ("e7_cycle.csv", "t,q,qd,qdd,tau_free,tau_load,power_load"),
    ("e8_force_map.csv", "q_deg,tau_per_fx,tau_per_fy"),
    ("summary.csv", "metric,value,unit"),
    (
        "e1_ik.csv",
        "branch,q_deg,wrist_x,wrist_y,footplate_x,footplate_y,wrist_error_m",
    ),
];

const METRICS: [&str; 11] = [
    "e3_peak_tau_free",
    "e3_peak_tau_load",
    "e4_low_max_err",
    "e4_high_max_err",
    "e5_max_err",
    "e5_load_max_err",
    "e6_pd_deflection",
    "e6_ctc_deflection",
    "e7_peak_tau_load",
    "e7_rms_tau_load",
    "e7_peak_power_load",
];

#[test]
fn the_study_command_writes_every_result() {
    let dir = scratch("full");
    let out = linkage(&["study", "--out", dir.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    // The summary table in the terminal, the wall time, progress lines on stderr.
    assert!(
        stdout.contains("e5_load_max_err") && stdout.contains("wall time"),
        "{stdout}"
    );
    assert!(
        stderr.contains("E6 stiffness simulations: 100%"),
        "{stderr}"
    );
    for (file, header) in FILES {
        let text =
            std::fs::read_to_string(dir.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_eq!(text.lines().next(), Some(header), "{file}");
    }
    for svg in [
        "e1_footplate_path.svg",
        "e1_animation.svg",
        "e2_trajectory.svg",
        "e3_torque.svg",
        "e4_pd.svg",
        "e5_ctc.svg",
        "e6_stiffness.svg",
        "e7_cycle.svg",
        "e8_force_map.svg",
    ] {
        let text = std::fs::read_to_string(dir.join(svg)).unwrap_or_else(|e| panic!("{svg}: {e}"));
        assert!(
            text.contains("<svg") && text.trim_end().ends_with("</svg>"),
            "{svg}"
        );
    }
    let md = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    let summary = read_csv(&dir.join("summary.csv")).unwrap();
    let names: Vec<String> = summary.rows.iter().map(|r| r[0].to_field()).collect();
    for m in METRICS {
        assert!(names.iter().any(|n| n == m), "summary.csv lacks {m}");
        assert!(md.contains(m), "summary.md lacks {m}");
    }
    for r in &summary.rows {
        assert!(r[1].as_f64().is_finite(), "{r:?}");
    }
    // Sizes: one turn at 1 deg, one cycle at 1 ms, both dead centres.
    let rows = |f: &str| read_csv(&dir.join(f)).unwrap();
    assert_eq!(rows("e1_kinematics.csv").len(), 361);
    assert_eq!(rows("e8_force_map.csv").len(), 361);
    assert_eq!(rows("e1_dead_centres.csv").len(), 2);
    assert_eq!(rows("e1_ik.csv").len(), 2);
    let cycle = rows("e7_cycle.csv");
    assert_eq!(cycle.len(), 1801);
    assert_eq!(*col(&cycle, "t").last().unwrap(), 1.8);
    // No temporary files left behind.
    let names: Vec<String> = listing(&dir).into_iter().map(|(n, _)| n).collect();
    assert!(names.iter().all(|n| !n.starts_with('.')), "{names:?}");
    // The page shows all of it, each experiment with its purpose.
    let page = check_page(&dir);
    assert_eq!(page_sections(&page), Experiment::ALL);
    assert_eq!(page.matches("<p class=\"purpose\">").count(), 8);
    assert!(page.contains(&format!("<h1>Study of {}</h1>", GaitTrainer.name())));

    // A second run replaces the files in place, and the page shows that run only.
    crate::run::stdout(&["study", "e8", "-q", "--out", dir.to_str().unwrap()]);
    assert_eq!(listing(&dir).len(), names.len());
    let page = std::fs::read_to_string(dir.join(PAGE_FILE)).unwrap();
    assert_eq!(page_sections(&page), [Experiment::E8]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn one_experiment_runs_alone_and_the_config_overrides_defaults() {
    let dir = scratch("alone");
    let cfg = dir.with_extension("toml");
    std::fs::write(&cfg, "[e7]\ncycle_time = 1.2\n[load]\nfy = -500.0\n").unwrap();
    stdout(&[
        "study",
        "E7",
        "-q",
        "--out",
        dir.to_str().unwrap(),
        "--config",
        cfg.to_str().unwrap(),
    ]);
    let names: Vec<String> = listing(&dir).into_iter().map(|(n, _)| n).collect();
    assert!(
        names
            .iter()
            .all(|n| n.starts_with("e7_") || n.starts_with("summary") || n == PAGE_FILE),
        "{names:?}"
    );
    assert!(names.contains(&"e7_cycle.csv".to_string()));
    // The page shows E7 alone, and the settings the run used.
    let page = check_page(&dir);
    assert_eq!(page_sections(&page), [Experiment::E7]);
    let config = StudyConfig::from_file(&cfg)
        .unwrap()
        .to_toml(Some(&GaitTrainer));
    assert!(config.contains("cycle_time = 1.2"), "{config}");
    assert!(page.contains(&xml_escape(&config)), "{page}");
    let cycle = read_csv(&dir.join("e7_cycle.csv")).unwrap();
    assert_eq!(cycle.len(), 1201);
    assert_eq!(*col(&cycle, "t").last().unwrap(), 1.2);
    let qd = col(&cycle, "qd");
    assert!((qd[0] - std::f64::consts::TAU / 1.2).abs() < 1e-12);
    // power_load = tau_load * qd, and the load is the configured one: tau_load - tau_free =
    // -J^T F = 500 Jy.
    let (q, free, load, power) = (
        col(&cycle, "q"),
        col(&cycle, "tau_free"),
        col(&cycle, "tau_load"),
        col(&cycle, "power_load"),
    );
    for k in (0..cycle.len()).step_by(50) {
        assert!((power[k] - load[k] * qd[k]).abs() < 1e-9);
        let jy = GaitTrainer.terms(q[k], 0.0).unwrap().jacobian[1];
        assert!((load[k] - free[k] - 500.0 * jy).abs() < 1e-9);
    }
    // --print-config shows the effective settings, the gains derived from the model (the
    // published ones on the GaitTrainer) commented out, and what they were derived from.
    let text = stdout(&["study", "--print-config", "--config", cfg.to_str().unwrap()]);
    assert!(
        text.contains("cycle_time = 1.2")
            && text.contains("\n# kp_high = 10000.0  ")
            && text.contains("# GaitTrainer over the turn: d11 0.1523 to 0.2701 kg m^2")
            && text.contains("\nfoot_mass_kg = 0.0  # ")
            && text.contains("encoder_counts_per_rev = 0")
            && text.contains("mismatch_foot_mass_kg = 1.5"),
        "{text}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
    std::fs::remove_file(&cfg).unwrap();
}

#[test]
fn a_run_of_some_experiments_makes_a_page_of_those() {
    let dir = scratch("page-e1-e8");
    stdout(&["study", "e8", "e1", "-q", "--out", dir.to_str().unwrap()]);
    let names: Vec<String> = listing(&dir).into_iter().map(|(n, _)| n).collect();
    assert!(
        names
            .iter()
            .all(|n| ["e1_", "e8_", "summary."].iter().any(|p| n.starts_with(p)) || n == PAGE_FILE),
        "{names:?}"
    );
    let page = check_page(&dir);
    assert_eq!(page_sections(&page), [Experiment::E1, Experiment::E8]);
    assert_eq!(page.matches("<p class=\"purpose\">").count(), 2);
    assert!(page.contains("<img src=\"e1_animation.svg\""));
    assert!(!page.contains("class=\"skipped\""), "{page}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_settings_fail_clearly_and_touch_no_file() {
    let base = scratch("bad");
    std::fs::create_dir_all(&base).unwrap();
    let existing = base.join("out");
    std::fs::create_dir_all(&existing).unwrap();
    std::fs::write(existing.join("e1_kinematics.csv"), "a good old result\n").unwrap();
    let before = listing(&existing);
    let fresh = base.join("fresh");
    let file = base.join("not-a-dir");
    std::fs::write(&file, "x").unwrap();

    let toml = |name: &str, text: &str| {
        let p = base.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let neg = toml("neg.toml", "[e4]\nkp_high = -5.0\n");
    let zero = toml("zero.toml", "[sim]\nrate_hz = 0\n");
    let subs = toml("subs.toml", "[sim]\nsubsteps = 0\n");
    let typo = toml("typo.toml", "[e4]\nkp_hgh = 1.0\n");
    let syntax = toml("syntax.toml", "[e4\nkp_high = 1\n");
    let encoder = toml("encoder.toml", "[sim]\nencoder_counts_per_rev = 3\n");
    let foot = toml("foot.toml", "[plant]\nfoot_mass_kg = -1.5\n");
    let quintic = toml("quintic.toml", "[e2]\nprofile = \"quintic\"\n");
    let short = toml(
        "short.toml",
        "[e2]\nprofile = \"quintic\"\nstop_short_deg = 1e-5\n",
    );
    let rate = toml("rate.toml", "[sim]\nrate_hz = 1e9\n");
    let rate_named = format!("--config {rate}: invalid configuration value sim.rate_hz = 1e9: ");
    let missing = base.join("missing.toml").to_str().unwrap().to_string();
    let cases: Vec<(Vec<String>, Vec<&str>)> = vec![
        (vec!["--config".into(), neg], vec!["e4.kp_high", "-5"]),
        (vec!["--config".into(), zero], vec!["sim.rate_hz", "0"]),
        (vec!["--config".into(), subs], vec!["sim.substeps"]),
        (vec!["--config".into(), typo], vec!["kp_hgh"]),
        (vec!["--config".into(), syntax], vec!["syntax.toml"]),
        (
            vec!["--config".into(), encoder],
            vec!["sim.encoder_counts_per_rev", "= 3", "at least 16"],
        ),
        (
            vec!["--config".into(), foot],
            vec!["plant.foot_mass_kg", "-1.5"],
        ),
        (
            vec!["--config".into(), quintic],
            vec![
                "e2.profile = \"quintic\"",
                "crank acceleration is unbounded",
                "profile = \"cubic\"",
                "e2.stop_short_deg > 0",
            ],
        ),
        (
            vec!["--config".into(), short],
            vec!["e2.stop_short_deg", "at least 0.001"],
        ),
        (vec!["--config".into(), missing], vec!["missing.toml"]),
        // Issue 9's example: the value as written, not the rate times the substeps.
        (
            vec!["--config".into(), rate],
            vec![
                rate_named.as_str(),
                "(with sim.substeps = 10 (default), e2.duration = 1.0 (default))",
            ],
        ),
        (
            vec!["--model".into(), "nope".into()],
            vec!["unknown model", "gait-trainer"],
        ),
        (vec!["e9".into()], vec!["unknown experiment", "e1", "e8"]),
        (
            vec!["e1".into(), "x".into()],
            vec!["unknown experiment `x`"],
        ),
    ];
    for (extra, want) in &cases {
        for out_dir in [&existing, &fresh] {
            let mut args = vec!["study".to_string(), "--out".into()];
            args.push(out_dir.to_str().unwrap().into());
            args.extend(extra.iter().cloned());
            let argv: Vec<&str> = args.iter().map(String::as_str).collect();
            let out = linkage(&argv);
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(!out.status.success(), "{argv:?} should fail");
            assert_eq!(out.status.code(), Some(2), "{argv:?}: {err}");
            assert!(out.stdout.is_empty(), "{argv:?}");
            for w in want {
                assert!(err.contains(w), "{argv:?}: `{w}` not in {err}");
            }
            assert_eq!(listing(&existing), before, "{argv:?} touched the output");
            assert!(!fresh.exists(), "{argv:?} created the output directory");
        }
    }
    // An output path that is a file, or below a file.
    for bad in [file.clone(), file.join("sub")] {
        let out = linkage(&["study", "e1", "--out", bad.to_str().unwrap()]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.to_lowercase().contains("not a directory"), "{err}");
    }
    assert_eq!(std::fs::read(&file).unwrap(), b"x");
    std::fs::remove_dir_all(&base).unwrap();
}

#[test]
fn other_models_run_and_skip_what_they_cannot_do() {
    let dir = scratch("drag");
    let stdout = quiet_study("drag-link", &dir);
    assert!(stdout.contains("E2 (planned motion) skipped"), "{stdout}");
    assert!(dir.join("e1_kinematics.csv").exists() && dir.join("e8_force_map.csv").exists());
    assert!(!dir.join("e2_trajectory.csv").exists());
    let md = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    assert!(md.contains("skipped"), "{md}");
    // Asking only for what cannot run is an error, and writes nothing.
    let none = scratch("drag-e2");
    let out = linkage(&[
        "--model",
        "drag-link",
        "study",
        "e2",
        "e3",
        "--out",
        none.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("none of the requested experiments"));
    assert!(!none.exists());
    std::fs::remove_dir_all(&dir).unwrap();

    // The crank-rocker runs everything, with gains derived from its light links (d11 from
    // 0.011 kg m^2) stable at 1 kHz; with the GaitTrainer's high gains set in a file the PD is
    // unstable there, which the study reports (infinite error, a note) instead of failing.
    let dir = scratch("crank-rocker");
    let stdout = quiet_study("crank-rocker", &dir);
    assert!(
        !stdout.contains("unstable") && !stdout.contains(" inf |"),
        "{stdout}"
    );
    assert!(dir.join("e5_ctc.csv").exists());
    let cfg = dir.join("spec-gains.toml");
    std::fs::write(&cfg, "[e4]\nkp_high = 10000\nkd_high = 200\n").unwrap();
    let stdout = crate::run::stdout(&[
        "--model",
        "crank-rocker",
        "study",
        "-q",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(stdout.contains("unstable"), "{stdout}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A model without a wrist (its dyad hangs on a rigid point of the crank) runs what needs no
/// wrist and no four-bar view (E1 in its general form, E6-E8) and skips the rest (E2-E5, the
/// wrist-arc plan), each with its reason.
#[test]
fn model_without_a_wrist_runs_what_it_can() {
    let out = scratch("crank-disc");
    let run = linkage(&[
        "--model",
        "crank-disc",
        "study",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr)
    );
    for e in ["E2", "E3", "E4", "E5"] {
        assert!(
            text.contains(&format!("{e} (")),
            "{e} not reported as skipped: {text}"
        );
    }
    assert!(text.contains("has no wrist"), "{text}");
    for file in [
        "e6_stiffness.csv",
        "e7_cycle.csv",
        "e8_force_map.csv",
        "summary.csv",
    ] {
        assert!(out.join(file).exists(), "{file} missing");
    }
    assert!(!out.join("e2_trajectory.csv").exists());
    let summary = read_csv(&out.join("summary.csv")).unwrap();
    assert!(summary.rows.len() > 5, "{:?}", summary.rows);
    // The page has a section for every experiment; the skipped ones give the reason printed.
    let page = check_page(&out);
    assert_eq!(page_sections(&page), Experiment::ALL);
    let reasons: Vec<&str> = text
        .lines()
        .filter_map(|l| l.strip_prefix("note: ")?.split_once(") skipped: "))
        .map(|(_, reason)| reason)
        .collect();
    assert_eq!(reasons.len(), 4, "{text}");
    for reason in reasons {
        let shown = format!("<p class=\"skipped\">Skipped: {}</p>", xml_escape(reason));
        assert!(page.contains(&shown), "{shown} not in the page");
    }
    let _ = std::fs::remove_dir_all(&out);
}

// ---------------------------------------------------------------------------------------------
// Every model and every synthesized design: the gains derived from the model keep the study finite
// ---------------------------------------------------------------------------------------------

/// The design `linkage synthesize` emits with its defaults (seed 1, budget 200000, the built-in
/// stride), as its `model.rs` gives it: its d11 is 0.075 to 0.69 kg m^2, half the
/// GaitTrainer's smallest.
fn default_synthesized_design() -> linkage_synth::FourBarDesign {
    linkage_synth::FourBarDesign {
        crank_pivot: [-0.212_927_028_853_146_5, -0.602_995_063_075_834_3],
        rocker_pivot: [0.022_984_923_356_385_465, -0.031_416_365_086_103_24],
        crank: 0.198_268_107_715_271_6,
        coupler: 0.254_800_448_860_009_4,
        rocker: 0.602_559_710_105_003_9,
        arm: 0.215_680_448_253_123_7,
        arm_angle: (-104.829_651_550_190_84_f64).to_radians(),
        branch: linkage_sim::Side::Right,
        sense: -1.0,
        phase: 326.940_613_069_189_7_f64.to_radians(),
    }
}

/// The whole study, its closed-loop runs shortened (an unstable loop diverges within tens of
/// milliseconds; E7's one revolution passes every crank angle).
fn short_study(model: &dyn Model, config: &StudyConfig) -> Computed {
    let mut cfg = config.clone();
    cfg.e6.duration = 0.5;
    cfg.e6.sweep_n = vec![];
    cfg.e7.revolutions = 1.0;
    cfg.e7.ramp_time = 0.5;
    compute(model, &cfg, &Experiment::ALL, false)
        .unwrap_or_else(|e| panic!("the study of {}: {e}", model.name()))
}

/// The summary metrics of `c` that are not finite.
fn not_finite(c: &Computed) -> Vec<String> {
    c.metrics()
        .filter(|m| !m.value.is_finite())
        .map(|m| format!("{} = {}", m.name, m.value))
        .collect()
}

#[test]
fn every_model_and_synthesized_design_runs_the_study_with_finite_metrics() {
    let mass = linkage_synth::MassModel::default();
    let mut models = linkage_sim::boxed_models(models::for_each_model);
    models.push(Box::new(default_synthesized_design().parametric(&mass)));
    // And whatever a small search emits.
    let stride = linkage_synth::GaitRecord::builtin()
        .first_complete_stride(linkage_synth::gait::DEFAULT_BODY_WEIGHT_SUPPORT)
        .unwrap();
    let search = linkage_synth::SearchConfig {
        seed: 3,
        budget: 2000,
        ..Default::default()
    };
    let found = linkage_synth::synthesize(
        &linkage_synth::Target::from(&stride),
        &stride.load,
        &mass,
        &search,
        &mut |_| {},
    )
    .unwrap();
    models.push(Box::new(found.best.parametric(&mass)));
    for m in &models {
        let c = short_study(m.as_ref(), &StudyConfig::default());
        let bad = not_finite(&c);
        assert!(bad.is_empty(), "{}: {bad:?}", m.name());
        // The closed loops ran where the model has a crank (E2-E5 need a wrist arc).
        if m.input() == linkage_sim::Input::Revolute {
            assert!(c.metric("e7_track_max_err").is_some(), "{}", m.name());
            // E8's peaks are the largest magnitudes of its table's columns, as described.
            let t = c.table("e8_force_map.csv").unwrap();
            for (metric, column) in [
                ("e8_peak_tau_per_fx", "tau_per_fx"),
                ("e8_peak_tau_per_fy", "tau_per_fy"),
            ] {
                let peak = col(t, column).iter().fold(0.0_f64, |a, v| a.max(v.abs()));
                assert_eq!(c.metric(metric), Some(peak), "{}: {metric}", m.name());
            }
            // E6's legends name the controllers as people do.
            let svg = c
                .result(Experiment::E6)
                .and_then(|r| r.artifacts.iter().find(|a| a.file == "e6_stiffness.svg"))
                .map(|a| match &a.content {
                    linkage_study::Content::Svg(text) => text.clone(),
                    linkage_study::Content::Csv(_) => String::new(),
                })
                .unwrap();
            assert!(
                svg.contains("high-gain PD") && svg.contains("computed torque"),
                "{}",
                m.name()
            );
            assert!(
                !svg.contains("pd_high") && !svg.contains(">ctc<"),
                "{}",
                m.name()
            );
        }
    }
}

#[test]
fn the_spec_gains_fixed_diverge_on_the_synthesized_design_and_derived_ones_do_not() {
    let design = default_synthesized_design().parametric(&linkage_synth::MassModel::default());
    let fixed = StudyConfig {
        e4: linkage_study::config::E4Config {
            kp_low: Some(100.0),
            kd_low: Some(2.0),
            kp_high: Some(10_000.0),
            kd_high: Some(200.0),
        },
        e6: linkage_study::config::E6Config {
            impedance_k: Some(2000.0),
            impedance_b: Some(150.0),
            ..Default::default()
        },
        ..Default::default()
    };
    let bad = not_finite(&short_study(&design, &fixed));
    assert!(
        bad.iter().any(|b| b.starts_with("e7_track_max_err")),
        "the high-gain PD diverges: {bad:?}"
    );
    // Derived: Kd dt / d11 at most the GaitTrainer's 1.31 (the sampled loop's limit is 2).
    let gains = linkage_study::Gains::resolve(&StudyConfig::default(), &design).unwrap();
    let margin = gains.pd_high.kd * 1e-3 / gains.inertia.d11_min;
    assert!((margin - 1.313).abs() < 0.01, "{margin}");
    assert!(not_finite(&short_study(&design, &StudyConfig::default())).is_empty());
}

#[test]
fn the_gait_trainer_gets_the_spec_gains_and_the_reference_constants_are_its_own() {
    use linkage_study::gains::{GAIT_TRAINER_D11_MIN, GAIT_TRAINER_FOOTPLATE_MASS_MIN};
    for m in [
        &GaitTrainer as &dyn Model,
        &models::GaitTrainerParametric::default(),
    ] {
        let g = linkage_study::Gains::resolve(&StudyConfig::default(), m).unwrap();
        assert_eq!((g.pd_low.kp, g.pd_low.kd), (100.0, 2.0));
        assert_eq!((g.pd_high.kp, g.pd_high.kd), (10_000.0, 200.0));
        assert_eq!((g.impedance_k, g.impedance_b), (2000.0, 150.0));
        assert_eq!(g.inertia.d11_min, GAIT_TRAINER_D11_MIN);
        assert_eq!(
            g.inertia.footplate_mass_min,
            GAIT_TRAINER_FOOTPLATE_MASS_MIN
        );
    }
    // A set gain is used as written; the others are still derived.
    let mut cfg = StudyConfig::default();
    cfg.e4.kd_high = Some(50.0);
    let g = linkage_study::Gains::resolve(&cfg, &models::CrankRocker).unwrap();
    assert_eq!(g.pd_high.kd, 50.0);
    // CrankRocker: d11_min 0.01134 kg m^2, r = 0.0745.
    assert_eq!(
        (g.pd_high.kp, g.pd_low.kp, g.pd_low.kd),
        (745.0, 7.45, 0.149)
    );
}
