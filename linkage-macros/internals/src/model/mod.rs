//! The validated mechanism: every name resolved, every number in SI units, points in
//! construction order, links and their mass elements identified.
//!
//! [`Model::from_ast`] collects every error of a description (each spanned at the offending
//! token) and reports them together.

mod check;

use crate::parse::{Branch, ComAst, Item, ModelAst, Num, SideAst};
use proc_macro2::Span;
use std::collections::HashMap;
use syn::{Attribute, Ident, Visibility};

/// A number of the model in SI units: folded into the code, or a runtime parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    Const(f64),
    /// Index into [`Model::params`].
    Param(usize),
}

/// A runtime parameter: a field of the generated struct, defaulting to the file's value.
#[derive(Clone, Debug)]
pub struct Param {
    pub name: Ident,
    /// Default in SI units.
    pub default: f64,
}

/// Side of the directed line from the dyad's first circle centre to its second.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Left,
    Right,
}

/// How a point is constructed; indices refer to [`Model::points`].
#[derive(Clone, Debug)]
pub enum PointKind {
    Ground {
        x: Value,
        y: Value,
    },
    Crank {
        pivot: usize,
        length: Value,
    },
    Dyad {
        a: usize,
        length_a: Value,
        b: usize,
        length_b: Value,
        side: Side,
    },
    /// At `distance` from `from`, at `angle` from the direction `line.0 -> line.1`, all on
    /// link `link`.
    Rigid {
        link: usize,
        from: usize,
        distance: Value,
        angle: Value,
        line: (usize, usize),
    },
}

/// A named point.
#[derive(Clone, Debug)]
pub struct Point {
    pub name: Ident,
    pub kind: PointKind,
}

/// Where a mass element's centre of mass is, on its segment `from -> to`.
#[derive(Clone, Copy, Debug)]
pub enum Com {
    /// The midpoint of the segment.
    Mid,
    At(usize),
    /// Along and across the segment, from `from`.
    Offset(Value, Value),
}

/// A mass element on a segment of a link.
#[derive(Clone, Debug)]
pub struct MassElement {
    pub segment: (usize, usize),
    pub mass: Value,
    pub com: Com,
    pub inertia: Value,
}

/// A rigid moving link: its frame has the origin at `points[0]` and the x axis towards
/// `points[1]`.
#[derive(Clone, Debug)]
pub struct Link {
    pub name: String,
    pub points: Vec<usize>,
    pub masses: Vec<MassElement>,
    pub driven: bool,
}

/// A validated model.
pub struct Model {
    pub attrs: Vec<Attribute>,
    pub vis: Visibility,
    pub name: Ident,
    pub params: Vec<Param>,
    pub gravity: Value,
    /// In construction order.
    pub points: Vec<Point>,
    pub links: Vec<Link>,
    pub footplate: usize,
    /// The dyad point joined to the crank tip, with the crank tip's circle first.
    pub wrist: Wrist,
    /// The length unit the file is written in and its size in metres, for messages.
    pub length_unit: (&'static str, f64),
}

/// The wrist: a dyad point with one circle about the crank tip and one about a ground point.
#[derive(Clone, Copy, Debug)]
pub struct Wrist {
    pub point: usize,
    /// Crank pivot, crank tip, the other (ground) centre.
    pub pivot: usize,
    pub tip: usize,
    pub other: usize,
    pub crank_length: Value,
    pub coupler_length: Value,
    pub other_length: Value,
}

/// Collects spanned errors so that all of them are reported together.
#[derive(Default)]
pub struct Errors(Vec<syn::Error>);

impl Errors {
    pub fn push(&mut self, span: Span, message: impl std::fmt::Display) {
        self.0.push(syn::Error::new(span, message));
    }

    /// An error underlining every token of `tokens` (e.g. `-350`, `A-C`).
    pub fn push_spanned(&mut self, tokens: impl quote::ToTokens, message: impl std::fmt::Display) {
        self.0.push(syn::Error::new_spanned(tokens, message));
    }

    /// Whether any error has been recorded.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// `Err` with every collected error combined, or `Ok` if there were none.
    pub fn finish(self) -> syn::Result<()> {
        let mut iter = self.0.into_iter();
        match iter.next() {
            None => Ok(()),
            Some(mut first) => {
                first.extend(iter);
                Err(first)
            }
        }
    }
}

/// Conversion factors to SI from the units a file declares.
struct Units {
    length: f64,
    length_name: &'static str,
    angle: f64,
    mass: f64,
    inertia: f64,
}

impl Units {
    fn from_items(items: &[Item], errors: &mut Errors) -> Units {
        let mut units = Units {
            length: 1.0,
            length_name: "m",
            angle: 1.0,
            mass: 1.0,
            inertia: 1.0,
        };
        for item in items {
            let Item::Units(list) = item else { continue };
            for u in list {
                let factor = match (u.quantity.to_string().as_str(), u.unit.to_string().as_str()) {
                    ("length", "m") => Some((&mut units.length, 1.0)),
                    ("length", "cm") => Some((&mut units.length, 1e-2)),
                    ("length", "mm") => Some((&mut units.length, 1e-3)),
                    ("angle", "rad") => Some((&mut units.angle, 1.0)),
                    ("angle", "deg") => Some((&mut units.angle, std::f64::consts::PI / 180.0)),
                    ("mass", "kg") => Some((&mut units.mass, 1.0)),
                    ("mass", "g") => Some((&mut units.mass, 1e-3)),
                    ("inertia", "kgm2") => Some((&mut units.inertia, 1.0)),
                    ("inertia", "kgmm2") => Some((&mut units.inertia, 1e-6)),
                    ("inertia", "gcm2") => Some((&mut units.inertia, 1e-7)),
                    ("length" | "angle" | "mass" | "inertia", _) => {
                        errors.push(
                            u.unit.span(),
                            format!(
                                "unknown unit `{}` for {}: expected {}",
                                u.unit,
                                u.quantity,
                                match u.quantity.to_string().as_str() {
                                    "length" => "m, cm or mm",
                                    "angle" => "rad or deg",
                                    "mass" => "kg or g",
                                    _ => "kgm2, kgmm2 or gcm2",
                                }
                            ),
                        );
                        None
                    }
                    _ => {
                        errors.push(
                            u.quantity.span(),
                            format!(
                                "unknown quantity `{}`: expected length, angle, mass or inertia",
                                u.quantity
                            ),
                        );
                        None
                    }
                };
                if let Some((slot, f)) = factor {
                    *slot = f;
                }
                if u.quantity == "length" {
                    units.length_name = match u.unit.to_string().as_str() {
                        "cm" => "cm",
                        "mm" => "mm",
                        _ => "m",
                    };
                }
            }
        }
        units
    }
}

/// What a number must be.
#[derive(Clone, Copy, PartialEq)]
enum Range {
    Any,
    Positive,
    NonNegative,
}

/// Converts numbers to SI and registers parameters, checking ranges.
struct Numbers<'a> {
    params: Vec<Param>,
    errors: &'a mut Errors,
}

impl Numbers<'_> {
    fn value(&mut self, num: &Num, factor: f64, what: &str, range: Range) -> Value {
        let ok = match range {
            Range::Any => true,
            Range::Positive => num.value > 0.0,
            Range::NonNegative => num.value >= 0.0,
        };
        let need = match range {
            Range::Positive => "positive",
            Range::NonNegative => "non-negative",
            Range::Any => "finite",
        };
        if !num.value.is_finite() {
            self.errors.push_spanned(
                &num.tokens,
                format!(
                    "{what} must be finite, found `{}` (too large for f64)",
                    num.text
                ),
            );
        } else if !ok {
            self.errors.push_spanned(
                &num.tokens,
                format!("{what} must be {need}, found `{}`", num.text),
            );
        }
        let si = num.value * factor;
        match &num.param {
            None => Value::Const(si),
            Some(name) => {
                if let Some(first) = self.params.iter().find(|p| p.name == *name) {
                    self.errors
                        .push(name.span(), format!("duplicate parameter name `{name}`"));
                    self.errors
                        .push(first.name.span(), format!("`{name}` is first defined here"));
                }
                self.params.push(Param {
                    name: name.clone(),
                    default: si,
                });
                Value::Param(self.params.len() - 1)
            }
        }
    }
}

/// A point statement before its names are resolved.
enum Pending<'a> {
    Ground(&'a Num, &'a Num),
    Crank(&'a Ident, &'a Num),
    Dyad {
        a: &'a Ident,
        length_a: &'a Num,
        b: &'a Ident,
        length_b: &'a Num,
        branch: &'a Option<Branch>,
    },
    Rigid {
        from: &'a Ident,
        distance: &'a Num,
        angle: &'a Num,
        line: (&'a Ident, &'a Ident),
    },
}

impl Pending<'_> {
    fn dependencies(&self) -> Vec<&Ident> {
        match self {
            Pending::Ground(..) => vec![],
            Pending::Crank(pivot, _) => vec![pivot],
            Pending::Dyad { a, b, .. } => vec![a, b],
            Pending::Rigid { from, line, .. } => vec![from, line.0, line.1],
        }
    }
}

impl Model {
    /// Validates a parsed model, reporting every error found.
    pub fn from_ast(ast: &ModelAst) -> syn::Result<Model> {
        let mut errors = Errors::default();
        let units = Units::from_items(&ast.items, &mut errors);

        // Names, in statement order, with their definitions.
        let mut defs: Vec<(&Ident, Pending)> = Vec::new();
        for item in &ast.items {
            let (name, pending) = match item {
                Item::Ground { name, x, y } => (name, Pending::Ground(x, y)),
                Item::Crank {
                    name,
                    pivot,
                    length,
                } => (name, Pending::Crank(pivot, length)),
                Item::Dyad {
                    name,
                    a,
                    length_a,
                    b,
                    length_b,
                    branch,
                } => (
                    name,
                    Pending::Dyad {
                        a,
                        length_a,
                        b,
                        length_b,
                        branch,
                    },
                ),
                Item::Rigid {
                    name,
                    from,
                    distance,
                    angle,
                    line_from,
                    line_to,
                } => (
                    name,
                    Pending::Rigid {
                        from,
                        distance,
                        angle,
                        line: (line_from, line_to),
                    },
                ),
                _ => continue,
            };
            if let Some((first, _)) = defs.iter().find(|(n, _)| *n == name) {
                errors.push(name.span(), format!("duplicate point name `{name}`"));
                errors.push(first.span(), format!("`{name}` is first defined here"));
                continue;
            }
            defs.push((name, pending));
        }
        let index_of: HashMap<String, usize> = defs
            .iter()
            .enumerate()
            .map(|(i, (n, _))| (n.to_string(), i))
            .collect();
        let known = |id: &Ident, errors: &mut Errors| -> Option<usize> {
            let found = index_of.get(&id.to_string()).copied();
            if found.is_none() {
                errors.push(id.span(), format!("unknown point `{id}`"));
            }
            found
        };

        // Construction order: a depth-first topological sort that reports cycles.
        let mut order = Vec::new();
        let mut state = vec![0u8; defs.len()]; // 0 new, 1 on the stack, 2 done, 3 in a cycle
        let mut stack = Vec::new();
        let mut unresolved = false;
        for start in 0..defs.len() {
            visit(
                start,
                &defs,
                &index_of,
                &mut state,
                &mut stack,
                &mut order,
                &mut errors,
            );
        }
        for (_, pending) in &defs {
            for dep in pending.dependencies() {
                unresolved |= known(dep, &mut errors).is_none();
            }
        }
        let position: HashMap<usize, usize> =
            order.iter().enumerate().map(|(pos, &d)| (d, pos)).collect();

        let mut numbers = Numbers {
            params: Vec::new(),
            errors: &mut errors,
        };
        let gravity = ast
            .items
            .iter()
            .find_map(|i| match i {
                Item::Gravity(g) => Some(numbers.value(g, 1.0, "gravity", Range::NonNegative)),
                _ => None,
            })
            .unwrap_or(Value::Const(9.81));

        let mut points: Vec<Point> = Vec::new();
        let mut links: Vec<Link> = Vec::new();
        let mut wrist_candidates = Vec::new();
        let cycle_free = order.len() == defs.len();
        if cycle_free && !unresolved {
            for &d in &order {
                let (name, pending) = &defs[d];
                let idx = |id: &Ident| position[&index_of[&id.to_string()]];
                let me = points.len();
                let kind = match pending {
                    Pending::Ground(x, y) => PointKind::Ground {
                        x: numbers.value(x, units.length, "a coordinate", Range::Any),
                        y: numbers.value(y, units.length, "a coordinate", Range::Any),
                    },
                    Pending::Crank(pivot, length) => {
                        let p = idx(pivot);
                        if !matches!(points[p].kind, PointKind::Ground { .. }) {
                            numbers.errors.push(
                                pivot.span(),
                                format!("the crank must turn about a ground point; `{pivot}` is not one"),
                            );
                        }
                        if let Some(first) = links.iter().find(|l| l.driven) {
                            numbers.errors.push(
                                name.span(),
                                format!(
                                    "a one-degree-of-freedom model has exactly one crank, and `{}` is already it",
                                    points[first.points[1]].name
                                ),
                            );
                        }
                        links.push(Link {
                            name: format!("{pivot}-{name}"),
                            points: vec![p, me],
                            masses: vec![],
                            driven: true,
                        });
                        PointKind::Crank {
                            pivot: p,
                            length: numbers.value(
                                length,
                                units.length,
                                "a crank length",
                                Range::Positive,
                            ),
                        }
                    }
                    Pending::Dyad {
                        a,
                        length_a,
                        b,
                        length_b,
                        branch,
                    } => {
                        let (ia, ib) = (idx(a), idx(b));
                        if ia == ib {
                            numbers.errors.push(
                                b.span(),
                                format!("the two circles of dyad `{name}` share the centre `{b}`"),
                            );
                        }
                        let side = match branch {
                            None => {
                                numbers.errors.push(
                                    name.span(),
                                    format!(
                                        "dyad `{name}` needs an assembly branch: add `, left of {a} -> {b}` or `, right of {a} -> {b}`"
                                    ),
                                );
                                Side::Left
                            }
                            Some(br) => {
                                let side = match br.side {
                                    SideAst::Left => Side::Left,
                                    SideAst::Right => Side::Right,
                                };
                                if ia == ib || (br.from == **a && br.to == **b) {
                                    // (With a shared centre the line is undefined; that error
                                    // is already reported.)
                                    side
                                } else if br.from == **b && br.to == **a {
                                    match side {
                                        Side::Left => Side::Right,
                                        Side::Right => Side::Left,
                                    }
                                } else {
                                    numbers.errors.push(
                                        br.span,
                                        format!(
                                            "the branch of dyad `{name}` must be given about the line between its circle centres, `{a} -> {b}` or `{b} -> {a}`"
                                        ),
                                    );
                                    side
                                }
                            }
                        };
                        let length_a =
                            numbers.value(length_a, units.length, "a link length", Range::Positive);
                        let length_b =
                            numbers.value(length_b, units.length, "a link length", Range::Positive);
                        for centre in [ia, ib] {
                            links.push(Link {
                                name: format!("{}-{name}", points[centre].name),
                                points: vec![centre, me],
                                masses: vec![],
                                driven: false,
                            });
                        }
                        wrist_candidates.push(me);
                        PointKind::Dyad {
                            a: ia,
                            length_a,
                            b: ib,
                            length_b,
                            side,
                        }
                    }
                    Pending::Rigid {
                        from,
                        distance,
                        angle,
                        line,
                    } => {
                        let (f, l0, l1) = (idx(from), idx(line.0), idx(line.1));
                        if l0 == l1 {
                            numbers.errors.push(
                                line.1.span(),
                                "the reference line needs two different points",
                            );
                        }
                        let link = links
                            .iter()
                            .position(|l| [f, l0, l1].iter().all(|p| l.points.contains(p)));
                        let link = match link {
                            Some(link) => {
                                links[link].points.push(me);
                                link
                            }
                            None => {
                                numbers.errors.push(
                                    from.span(),
                                    format!(
                                        "no link carries `{from}`, `{}` and `{}` together, so `{name}` cannot be fixed to one",
                                        line.0, line.1
                                    ),
                                );
                                0
                            }
                        };
                        PointKind::Rigid {
                            link,
                            from: f,
                            distance: numbers.value(
                                distance,
                                units.length,
                                "a distance",
                                Range::NonNegative,
                            ),
                            angle: numbers.value(angle, units.angle, "an angle", Range::Any),
                            line: (l0, l1),
                        }
                    }
                };
                points.push(Point {
                    name: (*name).clone(),
                    kind,
                });
            }
        }
        let resolved = cycle_free && !unresolved;
        let find = |id: &Ident, errors: &mut Errors| -> Option<usize> {
            let found = points.iter().position(|p| p.name == *id);
            if found.is_none() && resolved {
                errors.push(id.span(), format!("unknown point `{id}`"));
            }
            found
        };

        // Bodies. Messages name links as the file would (`A-B`), not by body names given so far.
        let default_names: Vec<String> = links.iter().map(|l| l.name.clone()).collect();
        let mut body_links: HashMap<String, (usize, Span)> = HashMap::new();
        for item in &ast.items {
            let Item::Body {
                name,
                from,
                to,
                mass,
                com,
                inertia,
            } = item
            else {
                continue;
            };
            let mass = numbers.value(mass, units.mass, "a mass", Range::Positive);
            let inertia = numbers.value(inertia, units.inertia, "an inertia", Range::NonNegative);
            let com_value = match com {
                ComAst::Mid(_) | ComAst::At(_) => None,
                ComAst::Offset(along, across) => Some((
                    numbers.value(along, units.length, "a centre-of-mass offset", Range::Any),
                    numbers.value(across, units.length, "a centre-of-mass offset", Range::Any),
                )),
            };
            let (Some(f), Some(t)) = (find(from, numbers.errors), find(to, numbers.errors)) else {
                continue;
            };
            if f == t {
                numbers
                    .errors
                    .push(to.span(), "a body segment needs two different points");
                continue;
            }
            let Some(link) = links
                .iter()
                .position(|l| l.points.contains(&f) && l.points.contains(&t))
            else {
                numbers.errors.push_spanned(
                    quote::quote!(#from #to),
                    format!("no link carries both `{from}` and `{to}`: a body must sit on one rigid link"),
                );
                continue;
            };
            let com = match (com, com_value) {
                (ComAst::Mid(_), _) => Com::Mid,
                (ComAst::At(p), _) => match find(p, numbers.errors) {
                    Some(p) if links[link].points.contains(&p) => Com::At(p),
                    Some(_) => {
                        numbers.errors.push(
                            p.span(),
                            format!("the centre of mass `{p}` is not on the link of `{from}-{to}`"),
                        );
                        continue;
                    }
                    None => continue,
                },
                (ComAst::Offset(..), Some((along, across))) => Com::Offset(along, across),
                (ComAst::Offset(..), None) => unreachable!("offsets always carry values"),
            };
            let name_s = name.to_string();
            match body_links.get(&name_s) {
                Some(&(other, _)) if other != link => {
                    numbers.errors.push(
                        name.span(),
                        format!(
                            "body `{name}` is on two links, `{}` and `{}`: a body must sit on one rigid link",
                            default_names[other], default_names[link]
                        ),
                    );
                    continue;
                }
                _ => {}
            }
            if let Some((other, _)) = body_links
                .iter()
                .find(|(n, (l, _))| *l == link && **n != name_s)
            {
                numbers.errors.push(
                    name.span(),
                    format!("the link of `{from}-{to}` is already called `{other}`"),
                );
                continue;
            }
            body_links.insert(name_s.clone(), (link, name.span()));
            links[link].name = name_s;
            links[link].masses.push(MassElement {
                segment: (f, t),
                mass,
                com,
                inertia,
            });
        }
        let params = numbers.params;

        // Footplate.
        let footplates: Vec<&Ident> = ast
            .items
            .iter()
            .filter_map(|i| match i {
                Item::Footplate(p) => Some(p),
                _ => None,
            })
            .collect();
        let footplate = match footplates.as_slice() {
            [p] => find(p, &mut errors),
            [] => {
                errors.push(
                    ast.name.span(),
                    format!(
                        "model `{}` names no footplate point: add `footplate P;`",
                        ast.name
                    ),
                );
                None
            }
            [first, second, ..] => {
                errors.push(
                    second.span(),
                    format!("a model has one footplate point, and `{first}` is already it"),
                );
                None
            }
        };

        let has_crank = links.iter().any(|l| l.driven);
        if resolved && !has_crank {
            errors.push(
                ast.name.span(),
                format!("model `{}` has no crank", ast.name),
            );
        }
        // The wrist is looked for only in an otherwise sound model: a broken dyad or a missing
        // crank would make its absence a follow-on error.
        let wrist = if resolved && has_crank && errors.is_empty() {
            let w = find_wrist(&points, &wrist_candidates);
            if w.is_none() {
                errors.push(
                    ast.name.span(),
                    format!("model `{}` has no wrist: a dyad with one circle about the crank tip and one about a ground point", ast.name),
                );
            }
            w
        } else {
            None
        };
        errors.finish()?;
        let model = Model {
            attrs: ast.attrs.clone(),
            vis: ast.vis.clone(),
            name: ast.name.clone(),
            params,
            gravity,
            points,
            links,
            footplate: footplate.expect("checked above"),
            wrist: wrist.expect("checked above"),
            length_unit: (units.length_name, units.length),
        };
        check::assembly(&model)?;
        Ok(model)
    }

    /// A length in the file's unit, with the parameter name if it is one (`438 mm`,
    /// `438 mm (parameter l2)`).
    pub fn describe_length(&self, v: Value) -> String {
        let (unit, metres) = self.length_unit;
        let shown = format!(
            "{} {unit}",
            round_for_display(self.default_value(v) / metres)
        );
        match v {
            Value::Const(_) => shown,
            Value::Param(p) => format!("{shown} (parameter `{}`)", self.params[p].name),
        }
    }

    /// The value of `v` with every parameter at its default.
    pub fn default_value(&self, v: Value) -> f64 {
        match v {
            Value::Const(c) => c,
            Value::Param(p) => self.params[p].default,
        }
    }
}

/// A number rounded to 9 significant digits, so that unit conversions print as written.
pub fn round_for_display(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(8 - x.abs().log10().floor() as i32);
    (x * scale).round() / scale
}

fn find_wrist(points: &[Point], candidates: &[usize]) -> Option<Wrist> {
    let is_ground = |i: usize| matches!(points[i].kind, PointKind::Ground { .. });
    candidates.iter().find_map(|&w| {
        let PointKind::Dyad {
            a,
            length_a,
            b,
            length_b,
            ..
        } = points[w].kind
        else {
            return None;
        };
        let crank_of = |tip: usize| match points[tip].kind {
            PointKind::Crank { pivot, length } => Some((pivot, length)),
            _ => None,
        };
        let make = |tip: usize, lt: Value, other: usize, lo: Value| {
            let (pivot, crank_length) = crank_of(tip)?;
            is_ground(other).then_some(Wrist {
                point: w,
                pivot,
                tip,
                other,
                crank_length,
                coupler_length: lt,
                other_length: lo,
            })
        };
        make(a, length_a, b, length_b).or_else(|| make(b, length_b, a, length_a))
    })
}

/// Depth-first topological sort of the point definitions; a reference that closes a cycle is
/// reported at the referring token with the whole cycle.
fn visit(
    d: usize,
    defs: &[(&Ident, Pending)],
    index_of: &HashMap<String, usize>,
    state: &mut [u8],
    stack: &mut Vec<usize>,
    order: &mut Vec<usize>,
    errors: &mut Errors,
) {
    if state[d] != 0 {
        return;
    }
    state[d] = 1;
    stack.push(d);
    for dep in defs[d].1.dependencies() {
        let Some(&i) = index_of.get(&dep.to_string()) else {
            continue;
        };
        if state[i] == 1 {
            let from = stack.iter().position(|&s| s == i).expect("on the stack");
            let names: Vec<String> = stack[from..]
                .iter()
                .map(|&s| defs[s].0.to_string())
                .collect();
            let message = if names.len() == 1 {
                format!("point `{dep}` depends on itself")
            } else {
                let listed: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
                format!(
                    "points {} depend on each other ({} -> {})",
                    listed.join(" and "),
                    names.join(" -> "),
                    names[0]
                )
            };
            errors.push(dep.span(), message);
            // Mark the cycle done so that it is reported once.
            for &s in &stack[from..] {
                state[s] = 3;
            }
        } else {
            visit(i, defs, index_of, state, stack, order, errors);
        }
    }
    stack.pop();
    if state[d] == 1 {
        state[d] = 2;
        order.push(d);
    }
}
