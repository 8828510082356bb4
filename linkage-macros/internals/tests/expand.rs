//! The codegen library used outside a proc macro: expand descriptions and inspect the output.

use linkage_codegen::expand;
use quote::quote;

fn gait_trainer() -> proc_macro2::TokenStream {
    quote! {
        pub GaitTrainer {
            units(length mm, angle deg, mass kg, inertia kgm2);
            ground O0 = (0, 0);
            ground O4 = (547.5, 330);
            crank O1 = about O0, length 185;
            dyad O2 = circle(O1, 438) & circle(O4, 454), right of O1 -> O4;
            rigid O3 = from O2, 176 at -54 from O1 -> O2;
            footplate O3;
            body crank on O0-O1: mass 7.7, com at O0, inertia 0.1318;
            body coupler on O1-O2: mass 1.7, com at mid, inertia 0.0275;
            body coupler on O2-O3: mass 0.8, com at mid, inertia 0.00223;
            body rocker on O4-O2: mass 2.4, com at mid, inertia 0.04172;
        }
    }
}

/// The text of one generated method, from its `fn` line to the next method.
fn method<'a>(src: &'a str, name: &str) -> &'a str {
    // The last occurrence: the first is inside the `SOURCE` string.
    let start = src
        .rfind(&format!("fn {name}<"))
        .unwrap_or_else(|| panic!("no method {name}"));
    let rest = &src[start + 3..];
    let end = rest.find("\n    fn ").map_or(rest.len(), |e| e);
    &src[start..start + 3 + end]
}

#[test]
fn four_bar_dynamics_need_one_sin_cos_pair_and_one_root() {
    let out = expand(gait_trainer()).to_string();
    let file: syn::File = syn::parse_str(&out).expect("the expansion parses as Rust");
    let src = prettyplease::unparse(&file);
    let terms = method(&src, "terms");
    assert_eq!(terms.matches("sin_cos(").count(), 1, "{terms}");
    assert_eq!(terms.matches("::sqrt(").count(), 1, "{terms}");
    assert_eq!(terms.matches("atan2(").count(), 0, "{terms}");
    // Errors instead of NaN: the root is guarded.
    assert!(terms.contains("LinkageError::NoClosure"), "{terms}");
}

#[test]
fn errors_come_with_a_fallback_struct() {
    let out = expand(quote! {
        pub Broken {
            ground A = (0, 0);
            crank B = about A, length -1;
            footplate B;
        }
    })
    .to_string();
    assert!(out.contains("compile_error"), "{out}");
    assert!(
        out.contains("a crank length must be positive, found `-1`"),
        "{out}"
    );
    assert!(out.contains("struct Broken"), "{out}");
}

/// The wrist inverse kinematics says which of its guards failed, each once: the wrist off its
/// arc (the arc guard, `all_near`), on the crank axis (the crank-tip dyad's centres coincide,
/// `all_positive`) or out of the crank's reach (its circles miss, `all_non_negative`).
#[test]
fn the_wrist_ik_names_each_failure() {
    let out = expand(gait_trainer()).to_string();
    let file: syn::File = syn::parse_str(&out).expect("the expansion parses as Rust");
    let src = prettyplease::unparse(&file);
    let ik = method(&src, "wrist_ik");
    for (test, reason) in [
        ("all_near", "OffArc"),
        ("all_positive", "OnCrankAxis"),
        ("all_non_negative", "Unreachable"),
    ] {
        let check = format!("if !(::linkage_runtime::Real::{test}(");
        assert_eq!(ik.matches(&check).count(), 1, "{check} in {ik}");
        let after = &ik[ik.find(&check).expect("counted")..];
        let named = after.split("OutOfReach::").nth(1).expect("a reason");
        assert!(named.starts_with(reason), "{test}: {}", &after[..200]);
        assert_eq!(
            ik.matches(&format!("OutOfReach::{reason}")).count(),
            1,
            "{ik}"
        );
    }
}

/// Each closure guard of the four-bar's `terms` (the dyad's centres apart, its circles
/// crossing) is checked once, right after the `let` of the value it tests.
#[test]
fn each_guard_follows_its_value() {
    let out = expand(gait_trainer()).to_string();
    let file: syn::File = syn::parse_str(&out).expect("the expansion parses as Rust");
    let src = prettyplease::unparse(&file);
    let terms = method(&src, "terms");
    let test = "if !(::linkage_runtime::Real::all_positive(";
    let checks: Vec<usize> = terms.match_indices(test).map(|(i, _)| i).collect();
    assert_eq!(checks.len(), 2, "{terms}");
    for at in checks {
        let tested = terms[at + test.len()..]
            .split(')')
            .next()
            .expect("an argument");
        let before = terms[..at].trim_end();
        let last = before.rfind("let ").expect("a let before the guard");
        let name = before[last + 4..].split(':').next().expect("a typed let");
        assert_eq!(name, tested, "{}", &terms[last..at + 80]);
        assert!(before.ends_with(';'), "{}", &terms[last..at + 80]);
    }
    assert_eq!(
        terms.matches("LinkageError::NoClosure").count(),
        2,
        "{terms}"
    );
}
