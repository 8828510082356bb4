//! Numbers and names as text, for every file the toolkit writes (CSV, SVG, MJCF).

/// The shortest decimal text that parses back to exactly `v`: plain notation (`0.25`, `-3`,
/// `1200`) for `1e-5 <= |v| < 1e16` and zero, scientific notation (`1.5e-7`, `2e20`) otherwise;
/// `NaN`, `inf`, `-inf` for the non-finite values (Rust's `str::parse::<f64>`, Python, numpy and
/// pandas all read these back).
pub fn format_num(v: f64) -> String {
    let a = v.abs();
    if v.is_finite() && a != 0.0 && !(1e-5..1e16).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// `s` with `&`, `<`, `>` and `"` escaped, for double-quoted attribute values and text.
pub fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}
