//! `linkage synthesize`, run as a program: its files, their consistency, its errors.

use crate::run::{linkage, succeeds};
use std::path::{Path, PathBuf};

/// A small budget: the files and their consistency do not depend on how good the design is.
const BUDGET: &str = "1500";

/// A fresh directory under the system temp dir (not created), removed on drop.
struct Scratch(PathBuf);

impl Scratch {
    fn new(tag: &str) -> Scratch {
        let p =
            std::env::temp_dir().join(format!("linkage-synth-cli-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        Scratch(p)
    }
    fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
    fn s(&self) -> &str {
        self.0.to_str().unwrap()
    }
    fn entries(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs `args`, expects a usage error (exit 2) and returns stderr.
fn usage_error(args: &[&str]) -> String {
    let out = linkage(args);
    assert_eq!(out.status.code(), Some(2), "linkage {args:?}: {out:?}");
    assert!(out.stdout.is_empty(), "no output on failure: {out:?}");
    String::from_utf8(out.stderr).unwrap()
}

/// A CSV file: its header and its rows of numbers (text cells as NaN), keyed by column.
struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Csv {
    fn read(path: &Path) -> Csv {
        let text = std::fs::read_to_string(path).unwrap();
        let mut lines = text.lines();
        let header = lines
            .next()
            .unwrap()
            .split(',')
            .map(str::to_string)
            .collect();
        let rows: Vec<Vec<String>> = lines
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect();
        Csv { header, rows }
    }
    fn col(&self, name: &str) -> Vec<f64> {
        let i = self
            .header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.header));
        self.rows
            .iter()
            .map(|r| r[i].parse().unwrap_or(f64::NAN))
            .collect()
    }
    fn metric(&self, name: &str) -> f64 {
        let row = self
            .rows
            .iter()
            .find(|r| r[0] == name)
            .unwrap_or_else(|| panic!("no metric {name}"));
        row[1].parse().unwrap()
    }
}

fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn close(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= 1e-9 * b.abs().max(1e-9),
        "{what}: {a} vs {b}"
    );
}

const FILES: [&str; 9] = [
    "error.svg",
    "model.rs",
    "pareto.csv",
    "pareto.svg",
    "path.csv",
    "path.svg",
    "summary.csv",
    "torque.csv",
    "torque.svg",
];

#[test]
fn a_small_synthesis_writes_every_file_with_consistent_numbers() {
    writes_every_file("four-bar", BUDGET, "StrideFourBar");
}

#[test]
fn a_small_six_bar_synthesis_writes_every_file_with_consistent_numbers() {
    // The six-bar's smallest budget.
    writes_every_file("six-bar", "10000", "StrideSixBar");
}

/// A synthesis of `mechanism` at `budget`: every file, numbers that agree, the entry `entry`.
fn writes_every_file(mechanism: &str, budget: &str, entry: &str) {
    let dir = Scratch::new(mechanism);
    let out = succeeds(&[
        "synthesize",
        "--mechanism",
        mechanism,
        "--budget",
        budget,
        "--seed",
        "3",
        "--name",
        entry,
        "--out",
        dir.s(),
    ]);
    assert_eq!(dir.entries(), FILES, "every file, no temporary left");
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(
        stdout.contains("| path_rms_m") && stdout.contains("gait_trainer_path_rms_m"),
        "{stdout}"
    );
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(
        stderr.lines().any(|l| l.starts_with("synthesize: ")),
        "progress on stderr: {stderr}"
    );

    let path = Csv::read(&dir.path("path.csv"));
    assert_eq!(
        path.header,
        ["t", "x_target", "y_target", "x", "y", "error"]
    );
    assert_eq!(path.rows.len(), 119, "one row per sample of the stride");
    let (xt, yt, x, y, e) = (
        path.col("x_target"),
        path.col("y_target"),
        path.col("x"),
        path.col("y"),
        path.col("error"),
    );
    for k in 0..e.len() {
        close(
            e[k],
            (x[k] - xt[k]).hypot(y[k] - yt[k]),
            "error = |achieved - target|",
        );
    }
    let summary = Csv::read(&dir.path("summary.csv"));
    assert_eq!(summary.header, ["metric", "value", "unit"]);
    close(summary.metric("path_rms_m"), rms(&e), "path_rms_m");
    close(summary.metric("path_max_m"), max_abs(&e), "path_max_m");
    assert!(summary.metric("shape_rms_m") <= summary.metric("path_rms_m") + 1e-12);
    assert!(summary.metric("min_transmission_angle_deg") >= 35.0 - 1e-9);
    for m in [
        "evaluations",
        "evaluations_per_s",
        "wall_s",
        "gait_trainer_path_rms_m",
        "gait_trainer_path_max_m",
        "gait_trainer_shape_rms_m",
        "gait_trainer_torque_rms_nm",
        "gait_trainer_torque_peak_nm",
        "gait_trainer_power_peak_w",
    ] {
        let v = summary.metric(m);
        assert!(v.is_finite() && v > 0.0, "{m} = {v}");
    }
    close(
        summary.metric("evaluations_per_s"),
        summary.metric("evaluations") / summary.metric("wall_s"),
        "evaluations_per_s",
    );
    // The measurement: the GaitTrainer is 82 mm RMS off the stride at full size.
    let gt = summary.metric("gait_trainer_path_rms_m");
    assert!((gt - 0.0824).abs() < 0.002, "{gt}");

    let torque = Csv::read(&dir.path("torque.csv"));
    assert_eq!(
        torque.header,
        ["t", "q", "qd", "qdd", "fx", "fy", "tau", "power"]
    );
    assert_eq!(torque.col("t"), path.col("t"));
    let (tau, qd, power, fy) = (
        torque.col("tau"),
        torque.col("qd"),
        torque.col("power"),
        torque.col("fy"),
    );
    for k in 0..tau.len() {
        close(power[k], tau[k] * qd[k], "power = tau qd");
    }
    close(summary.metric("torque_rms_nm"), rms(&tau), "torque_rms_nm");
    close(
        summary.metric("torque_peak_nm"),
        max_abs(&tau),
        "torque_peak_nm",
    );
    close(
        summary.metric("power_peak_w"),
        max_abs(&power),
        "power_peak_w",
    );
    // The stride's load with the default support: the foot pushes down, 0.45 of ~700 N at most.
    let down = fy.iter().fold(0.0_f64, |m, f| m.max(-f));
    assert!(down > 250.0 && down < 0.46 * 702.0, "{down}");

    let pareto = Csv::read(&dir.path("pareto.csv"));
    assert_eq!(
        &pareto.header[..3],
        ["timed_rms_m", "torque_rms_nm", "reported"]
    );
    assert!(!pareto.rows.is_empty());
    let timed = pareto.col("timed_rms_m");
    assert!(
        timed.windows(2).all(|w| w[0] <= w[1]),
        "sorted by path error"
    );
    assert!(pareto.col("reported").iter().filter(|&&r| r == 1.0).count() <= 1);
    close(
        summary.metric("pareto_points"),
        pareto.rows.len() as f64,
        "pareto_points",
    );

    let model = std::fs::read_to_string(dir.path("model.rs")).unwrap();
    assert!(model.contains(&format!("pub {entry} {{")), "{model}");
    let path_svg = std::fs::read_to_string(dir.path("path.svg")).unwrap();
    assert!(
        path_svg.contains(&format!("{mechanism} at t = 0")),
        "the linkage is drawn"
    );
    for svg in ["path.svg", "error.svg", "torque.svg", "pareto.svg"] {
        let text = std::fs::read_to_string(dir.path(svg)).unwrap();
        assert!(
            text.starts_with("<svg") && text.trim_end().ends_with("</svg>"),
            "{svg}"
        );
    }
    let torque_svg = std::fs::read_to_string(dir.path("torque.svg")).unwrap();
    assert!(torque_svg.contains("stance") && torque_svg.contains("swing"));
    assert!(torque_svg.contains("toe off"));
}

#[test]
fn the_same_seed_gives_the_same_design() {
    let (a, b) = (Scratch::new("seed-a"), Scratch::new("seed-b"));
    for d in [&a, &b] {
        succeeds(&[
            "synthesize",
            "-q",
            "--budget",
            "1000",
            "--seed",
            "11",
            "--name",
            "Same",
            "--out",
            d.s(),
        ]);
    }
    for f in ["model.rs", "path.csv", "torque.csv", "pareto.csv"] {
        assert_eq!(
            std::fs::read(a.path(f)).unwrap(),
            std::fs::read(b.path(f)).unwrap(),
            "{f}"
        );
    }
}

/// A target file: an ellipse traced once in `n` rows over 1 s.
fn ellipse(n: usize) -> String {
    let mut s = String::from("t,x,y\n");
    for k in 0..n {
        let a = std::f64::consts::TAU * k as f64 / n as f64;
        s += &format!(
            "{},{},{}\n",
            k as f64 / n as f64,
            0.3 + 0.2 * a.cos(),
            -0.6 + 0.05 * a.sin()
        );
    }
    s
}

#[test]
fn a_target_file_is_scaled_about_its_centroid_and_loaded_by_phase() {
    let dir = Scratch::new("file");
    std::fs::create_dir_all(&dir.0).unwrap();
    let target = dir.path("ellipse.csv");
    std::fs::write(&target, ellipse(40)).unwrap();
    let out_dir = dir.path("out");
    let (t, o) = (target.to_str().unwrap(), out_dir.to_str().unwrap());
    let out = succeeds(&[
        "--model",
        "crank-rocker",
        "synthesize",
        "--target",
        t,
        "--scale",
        "0.5",
        "--budget",
        "1000",
        "--out",
        o,
    ]);
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(stderr.contains("no measured load"), "{stderr}");
    // The baseline is the --model, named so.
    let summary = Csv::read(&out_dir.join("summary.csv"));
    assert!(summary.metric("crank_rocker_path_rms_m") > 0.0);
    assert!(!summary
        .rows
        .iter()
        .any(|r| r[0].starts_with("gait_trainer_")));
    let path = Csv::read(&out_dir.join("path.csv"));
    assert_eq!(path.rows.len(), 40);
    let (x, y) = (path.col("x_target"), path.col("y_target"));
    for k in 0..40 {
        let a = std::f64::consts::TAU * k as f64 / 40.0;
        assert!(
            (x[k] - (0.3 + 0.1 * a.cos())).abs() < 1e-12,
            "{k}: {}",
            x[k]
        );
        assert!(
            (y[k] - (-0.6 + 0.025 * a.sin())).abs() < 1e-12,
            "{k}: {}",
            y[k]
        );
    }
    // The stride's load, by phase: stance (loaded) first, then swing.
    let fy = Csv::read(&out_dir.join("torque.csv")).col("fy");
    assert!(fy[5] < -100.0 && fy[35].abs() < 30.0, "{fy:?}");

    // No load at all with `load = "none"`.
    let config = dir.path("none.toml");
    std::fs::write(&config, "load = \"none\"\n").unwrap();
    succeeds(&[
        "synthesize",
        "-q",
        "--target",
        t,
        "--config",
        config.to_str().unwrap(),
        "--budget",
        "1000",
        "--out",
        o,
    ]);
    let torque = Csv::read(&out_dir.join("torque.csv"));
    assert!(torque
        .col("fx")
        .iter()
        .chain(&torque.col("fy"))
        .all(|&f| f == 0.0));
    let svg = std::fs::read_to_string(out_dir.join("torque.svg")).unwrap();
    assert!(svg.contains("no load") && !svg.contains("stance"));
}

#[test]
fn bad_options_name_the_flag_and_the_value_and_write_nothing() {
    let dir = Scratch::new("bad");
    let o = dir.s().to_string();
    let run = |extra: &[&str]| {
        let mut args = vec!["synthesize", "--out", o.as_str()];
        args.extend_from_slice(extra);
        let err = usage_error(&args);
        assert!(!dir.0.exists(), "nothing written for {extra:?}");
        err
    };
    for (args, want) in [
        (&["--scale", "0"][..], ["--scale", "`0` is not positive"]),
        (&["--scale", "-1.5"], ["--scale", "`-1.5` is not positive"]),
        (&["--scale", "big"], ["--scale", "`big` is not a number"]),
        (
            &["--scale", "inf"],
            ["--scale", "`inf` is not a finite number"],
        ),
        (
            // The stride twenty times over: 14 m long, beyond any four-bar of 1 m links.
            &["--scale", "20"],
            [
                "the target (--scale 20) is out of reach",
                "a footplate is at most 3 x max_link_m = 3.000 m from its crank pivot",
            ],
        ),
        (
            &["--budget", "999"],
            ["--budget", "`999` must be at least 1000 evaluations"],
        ),
        (
            &["--budget", "1e3"],
            ["--budget", "`1e3` is not a whole number"],
        ),
        (&["--seed", "-3"], ["--seed", "`-3` is not a whole number"]),
        (
            &["--mechanism", "six-bar", "--budget", "9999"],
            [
                "budget = 9999",
                "a six-bar needs at least 10000 evaluations",
            ],
        ),
        (
            &["--mechanism", "five-bar"],
            [
                "invalid value 'five-bar' for '--mechanism",
                "four-bar, six-bar",
            ],
        ),
        (
            &["--budget", "-5"],
            ["--budget", "`-5` is not a whole number"],
        ),
        (
            &["--scale", "-0.0"],
            ["'--scale <S>'", "`-0.0` is not positive"],
        ),
        (
            &["--budget", "1_000"],
            ["'--budget <N>'", "`1_000` is not a whole number"],
        ),
        (
            &["--budget", "100000001"],
            [
                "'--budget <N>'",
                "`100000001` must be at most 100000000 evaluations",
            ],
        ),
        (
            &["--seed", "0x1"],
            ["'--seed <N>'", "`0x1` is not a whole number"],
        ),
    ] {
        let err = run(args);
        for w in want {
            assert!(err.contains(w), "{args:?}: {err}");
        }
    }
    let err = usage_error(&[
        "--model",
        "linear-rocker",
        "synthesize",
        "--out",
        o.as_str(),
    ]);
    assert!(
        err.contains("--model linear-rocker") && err.contains("linear input"),
        "{err}"
    );
    // The model as typed, not as the registry spells it.
    let err = usage_error(&["--model", "LinearRocker", "synthesize", "--out", o.as_str()]);
    assert!(
        err.contains("--model LinearRocker: the baseline turns a crank"),
        "{err}"
    );
    assert!(!dir.0.exists());
    let err = run(&["--target", "/no/such/target.csv"]);
    assert!(
        err.contains("--target /no/such/target.csv: cannot read it"),
        "{err}"
    );

    // Bad target files: the line is named.
    let files = Scratch::new("bad-files");
    std::fs::create_dir_all(&files.0).unwrap();
    // Row k of `ellipse(n)` is line k + 2.
    let with_line = |n: usize, k: usize, line: &str| {
        let mut lines: Vec<String> = ellipse(n).lines().map(str::to_string).collect();
        lines[k + 1] = line.to_string();
        lines.join("\n") + "\n"
    };
    let mut not_increasing = ellipse(30);
    not_increasing.push_str("0.5,0.1,0.1\n");
    for (name, text, want) in [
        (
            "header.csv",
            "time,x,y\n0,1,2\n".to_string(),
            "line 1: the header must be `t,x,y`, found `time,x,y`",
        ),
        (
            "short.csv",
            ellipse(19),
            "19 rows: a target needs at least 20",
        ),
        (
            "fields.csv",
            with_line(30, 3, "0.1,oops,1,2"),
            "line 5: 4 fields, want 3 (t,x,y)",
        ),
        (
            "order.csv",
            not_increasing,
            "line 32: t = 0.5 s does not increase",
        ),
        (
            "order-as-written.csv",
            with_line(30, 4, "1E3,0.1,0.1"),
            "line 7: t = 0.16666666666666666 s does not increase (the line before has t = 1E3 s)",
        ),
        (
            "nan.csv",
            with_line(25, 1, "0.04,NaN,-0.6"),
            "line 3: x = `NaN` is not a finite number",
        ),
    ] {
        let p = files.path(name);
        std::fs::write(&p, text).unwrap();
        let err = run(&["--target", p.to_str().unwrap()]);
        assert!(
            err.contains(&format!("--target {}: ", p.display())),
            "{err}"
        );
        assert!(err.contains(want), "{name}: {err}");
    }

    // Bad settings: the key and the value as written.
    for (text, want) in [
        (
            "min_transmission_deg = 9.5e1\n",
            "min_transmission_deg = 9.5e1: must be at least 0 and below 90 degrees",
        ),
        (
            "budget = 0\n",
            "budget = 0: must be at least 1000 evaluations",
        ),
        (
            "body_weight_support = -0.25\n",
            "body_weight_support = -0.25: must be in [0, 1]",
        ),
        (
            "min_link_m = 0.5\nmax_link_m = 0.40\n",
            "max_link_m = 0.40: max_link_m must exceed min_link_m by at least 1 mm (with min_link_m = 0.5)",
        ),
        (
            "max_link_m = 5e-2\n",
            "max_link_m = 5e-2: max_link_m must exceed min_link_m by at least 1 mm (with min_link_m = 0.05 (default))",
        ),
        (
            "budget = 1_000_000_000\n",
            "budget = 1_000_000_000: must be at most 100000000 evaluations",
        ),
        (
            "footprint_min_m = [0.5, 0.0]\nfootprint_max_m = [0.2, 1.0]\n",
            "footprint_max_m = [0.2, 1.0]: the footprint's max corner must be above and right of its min corner (with footprint_min_m = [0.5, 0.0])",
        ),
        ("colour = \"red\"\n", "unknown field `colour`"),
        ("load = \"heavy\"\n", "heavy"),
        ("seed = 1.5\n", "1.5"),
    ] {
        let p = files.path("bad.toml");
        std::fs::write(&p, text).unwrap();
        let err = run(&["--config", p.to_str().unwrap()]);
        assert!(
            err.contains(&format!("--config {}: ", p.display())),
            "{text}: {err}"
        );
        assert!(err.contains(want), "{text}: {err}");
    }
}

#[test]
fn print_config_reads_back_and_takes_the_flags() {
    let text = String::from_utf8(succeeds(&["synthesize", "--print-config"]).stdout).unwrap();
    for key in [
        "seed",
        "budget",
        "min_transmission_deg",
        "min_link_m",
        "max_link_m",
        "footprint_min_m",
        "footprint_max_m",
        "body_weight_support",
        "kg_per_m",
        "load",
    ] {
        assert!(
            text.lines().any(|l| l.starts_with(&format!("{key} = "))),
            "{key}: {text}"
        );
    }
    assert!(text.contains("min_transmission_deg = 35.0"), "{text}");
    let dir = Scratch::new("print");
    std::fs::create_dir_all(&dir.0).unwrap();
    let p = dir.path("s.toml");
    std::fs::write(&p, &text).unwrap();
    let again = succeeds(&[
        "synthesize",
        "--print-config",
        "--config",
        p.to_str().unwrap(),
    ]);
    assert_eq!(String::from_utf8(again.stdout).unwrap(), text);
    let flags = String::from_utf8(
        succeeds(&[
            "synthesize",
            "--print-config",
            "--seed",
            "9",
            "--budget",
            "7777",
        ])
        .stdout,
    )
    .unwrap();
    assert!(flags.lines().any(|l| l.starts_with("seed = 9 ")), "{flags}");
    assert!(
        flags.lines().any(|l| l.starts_with("budget = 7777 ")),
        "{flags}"
    );
    assert_eq!(dir.entries(), ["s.toml"], "--print-config writes nothing");
}

#[test]
fn existing_files_under_out_are_replaced_and_others_kept() {
    let dir = Scratch::new("replace");
    std::fs::create_dir_all(&dir.0).unwrap();
    std::fs::write(dir.path("path.csv"), "old\n").unwrap();
    std::fs::write(dir.path("keep.txt"), "mine\n").unwrap();
    succeeds(&["synthesize", "-q", "--budget", "1000", "--out", dir.s()]);
    let mut want: Vec<&str> = FILES.to_vec();
    want.push("keep.txt");
    want.sort();
    assert_eq!(dir.entries(), want, "no temporary file left");
    assert!(std::fs::read_to_string(dir.path("path.csv"))
        .unwrap()
        .starts_with("t,x_target,"));
    assert_eq!(
        std::fs::read_to_string(dir.path("keep.txt")).unwrap(),
        "mine\n"
    );

    // An --out that is a file is refused before the search, and left alone.
    let file = dir.path("keep.txt");
    let err = usage_error(&["synthesize", "--out", file.to_str().unwrap()]);
    assert!(err.contains("exists and is not a directory"), "{err}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine\n");
}
