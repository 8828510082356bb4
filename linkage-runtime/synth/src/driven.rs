//! What the evaluation needs of a design, whatever its chain: the footplate and the dynamics
//! terms at an input crank angle, and the constant-speed motion of that crank.

use crate::effort::MassModel;
use linkage_sim::{Linkage, LinkageError, Terms};
use std::f64::consts::TAU;

/// A design driven by one crank at constant speed, placed in the target's frame.
pub trait Driven {
    /// The footplate at input crank angle `q` (rad), m, with the generated model built once,
    /// for many crank angles.
    fn footplate_fn(&self) -> impl Fn(f64) -> Result<[f64; 2], LinkageError> + '_;

    /// The footplate at every `q[i]`, in order, to `each`: in SIMD lanes through the generated
    /// `footplate_batch`, with no heap; each result the scalar call's, bit for bit (the
    /// runtime's lanes and scalars share their arithmetic and sine-cosine kernel), each error
    /// its own.
    fn footplate_batch(&self, q: &[f64], each: impl FnMut(Result<[f64; 2], LinkageError>));

    /// The footplate at every `q[i]` into `out[i]` ([`Driven::footplate_batch`]; `out` holds
    /// at least `q.len()`), or the index and error of the first angle at which the linkage
    /// fails.
    fn footplates(&self, q: &[f64], out: &mut [[f64; 2]]) -> Result<(), (usize, LinkageError)> {
        // The callback only stores (small enough to be inlined into the lanes' loop).
        let (mut k, mut failed) = (0, None);
        self.footplate_batch(q, |f| {
            match f {
                Ok(f) => out[k] = f,
                Err(source) if failed.is_none() => failed = Some((k, source)),
                Err(_) => {}
            }
            k += 1;
        });
        failed.map_or(Ok(()), Err)
    }

    /// The footplate at each crank angle of `angles`, in order, to `each(i, footplate)`:
    /// through [`Driven::footplates`] (SIMD lanes), the angles a chunk at a time on the stack,
    /// no heap. The error is the first failing angle's, with that angle (`each` has then seen
    /// the chunks before it).
    fn footplates_at(
        &self,
        angles: impl IntoIterator<Item = f64>,
        mut each: impl FnMut(usize, [f64; 2]),
    ) -> Result<(), (f64, LinkageError)> {
        let mut angles = angles.into_iter();
        let (mut chunk, mut feet) = ([0.0; CHUNK], [[0.0; 2]; CHUNK]);
        let mut start = 0;
        loop {
            let mut len = 0;
            for (q, a) in chunk.iter_mut().zip(&mut angles) {
                (*q, len) = (a, len + 1);
            }
            let q = &chunk[..len];
            self.footplates(q, &mut feet)
                .map_err(|(k, source)| (q[k], source))?;
            for (k, &f) in feet[..len].iter().enumerate() {
                each(start + k, f);
            }
            if len < CHUNK {
                return Ok(());
            }
            start += len;
        }
    }

    /// Every dynamics term at input crank angle `q` and speed `qd` (the footplate placed in
    /// the target's frame, its Jacobian with respect to `q`), with the bodies of `mass` and the
    /// generated model built once, for many states.
    fn terms_fn(
        &self,
        mass: &MassModel,
    ) -> impl Fn(f64, f64) -> Result<Terms<f64>, LinkageError> + '_;

    /// The input crank's angle at `t = 0`, rad, and its sense (+1 counter-clockwise, -1
    /// clockwise).
    fn motion(&self) -> (f64, f64);

    /// The worst transmission angle over the turn of every loop, rad.
    fn min_transmission(&self) -> f64;

    /// The input crank angle at time `t` (s) for a cycle of `period` s:
    /// `phase + sense 2 pi t / T`.
    fn crank_angle(&self, t: f64, period: f64) -> f64 {
        let (phase, sense) = self.motion();
        phase + sense * TAU * t / period
    }
}

/// Angles per stack buffer of a batch: a multiple of every lane count, so that only the last
/// chunk of a batch has a scalar tail.
pub(crate) const CHUNK: usize = 64;

/// Where a generated model whose input pivot is its origin sits in the target's frame:
/// translated to `origin`, and, when `mirrored`, mirrored about the vertical line through it
/// (`x -> 2 x0 - x`, which keeps gravity pointing down). The mirror turns every dyad's side
/// left into right, every angle `a` of the description into `-a` and the input crank angle
/// `q` into `pi - q`; the generalised force follows from the virtual work `tau dq = tau' dq'`
/// with `dq' = -dq`: `tau = -tau'`, which [`Placement::terms`] writes out term by term.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// The model's origin (its input pivot) in the target's frame, m.
    pub origin: [f64; 2],
    /// Whether the design is the model's mirror image.
    pub mirrored: bool,
}

impl Placement {
    /// -1 for a mirrored design, else 1: the factor of every x offset and angle of the model.
    pub fn sign(&self) -> f64 {
        if self.mirrored {
            -1.0
        } else {
            1.0
        }
    }

    /// The model's crank angle for the design's crank angle `q`.
    pub fn model_q(&self, q: f64) -> f64 {
        if self.mirrored {
            std::f64::consts::PI - q
        } else {
            q
        }
    }

    /// The target frame's point for the model's point `p`.
    pub fn place(&self, p: [f64; 2]) -> [f64; 2] {
        [self.origin[0] + self.sign() * p[0], self.origin[1] + p[1]]
    }

    /// The footplate of `model` at the design's crank angle `q`, placed.
    pub fn footplate<M: Linkage>(&self, model: &M, q: f64) -> Result<[f64; 2], LinkageError> {
        Ok(self.place(model.footplate(self.model_q(q))?))
    }

    /// [`Placement::footplate`] at every `q[i]`, in order, to `each`, through `model`'s
    /// `footplate_batch` (a mirrored design's model angles a chunk at a time on the stack).
    pub fn footplate_batch<M: Linkage>(
        &self,
        model: &M,
        q: &[f64],
        mut each: impl FnMut(Result<[f64; 2], LinkageError>),
    ) {
        let mut placed = |f: Result<[f64; 2], LinkageError>| each(f.map(|p| self.place(p)));
        if !self.mirrored {
            return model.footplate_batch(q, &mut placed);
        }
        let mut buf = [0.0; CHUNK];
        for chunk in q.chunks(CHUNK) {
            let model_q = &mut buf[..chunk.len()];
            for (m, &q) in model_q.iter_mut().zip(chunk) {
                *m = self.model_q(q);
            }
            model.footplate_batch(model_q, &mut placed);
        }
    }

    /// The terms of `model` at the design's crank angle `q` and speed `qd`, placed: the
    /// footplate in the target's frame, the Jacobian and `dJ/dq` with respect to the design's
    /// `q`, the generalised forces on the design's crank.
    pub fn terms<M: Linkage>(
        &self,
        model: &M,
        q: f64,
        qd: f64,
    ) -> Result<Terms<f64>, LinkageError> {
        if !self.mirrored {
            let mut t = model.terms(q, qd)?;
            t.footplate = self.place(t.footplate);
            return Ok(t);
        }
        // q' = pi - q, qd' = -qd; x' = -x. P' = P, d11' = d11, dd11 = -dd11', g = -g',
        // c11 = dd11 qd / 2 = c11'(q', qd'); J = dF/dq = -M J', dJ/dq = M dJ'/dq'.
        let t = model.terms(self.model_q(q), -qd)?;
        Ok(Terms {
            d11: t.d11,
            dd11: -t.dd11,
            c11: t.c11,
            g: -t.g,
            potential: t.potential,
            kinetic: t.kinetic,
            footplate: self.place(t.footplate),
            jacobian: [t.jacobian[0], -t.jacobian[1]],
            jacobian_dq: [-t.jacobian_dq[0], t.jacobian_dq[1]],
        })
    }
}

/// The `body` lines of a design's `linkage!` entry and its closing brace: one slender bar per
/// `(body, segment, length)`, with `mass`'s mass and inertia, its centre of mass at mid-length.
pub(crate) fn body_lines(s: &mut String, mass: &MassModel, bodies: &[(&str, &str, f64)]) {
    use std::fmt::Write as _;
    for &(body, seg, l) in bodies {
        let (m, _, i) = mass.bar(l);
        let _ = writeln!(
            s,
            "    body {body} on {seg}: mass {m}, com at mid, inertia {i};"
        );
    }
    s.push_str("}\n");
}

/// One parameter of a design, for the front's table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Param {
    /// A number (m, or degrees for an angle, or the sense +1/-1).
    Num(f64),
    /// An assembly branch.
    Side(linkage_sim::Side),
}

/// A design drawn at one crank angle, in the target's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Drawing {
    /// A polyline through the links, broken by NaN points, m.
    pub lines: Vec<[f64; 2]>,
    /// The ground pivots by name, m.
    pub ground: Vec<(&'static str, [f64; 2])>,
    /// The footplate, m.
    pub footplate: [f64; 2],
}

/// What the files of a synthesis need of a design beyond its motion.
pub trait Reported: Driven + Clone + PartialEq {
    /// What the design is, for titles ("four-bar", "six-bar").
    const KIND: &'static str;
    /// The design as a `linkage!` entry named `name` (mm, deg, slender-bar bodies of `mass`),
    /// ready to paste into the models file.
    fn model_rs(&self, name: &str, mass: &MassModel) -> String;
    /// Its parameters by name (m, angles in degrees), for the front's table.
    fn parameters(&self) -> Vec<(&'static str, Param)>;
    /// The linkage at crank angle `q`, or `None` where it does not assemble.
    fn drawing(&self, q: f64) -> Option<Drawing>;
}

impl Placement {
    /// The drawing of `model` at the design's crank angle `q`: the polyline through the
    /// points named in `lines` (`""` breaks it), the ground points `ground` and the footplate.
    pub fn drawing<M: Linkage>(
        &self,
        model: &M,
        q: f64,
        lines: &[&str],
        ground: &[&'static str],
    ) -> Option<Drawing> {
        use linkage_sim::PoseView;
        let pose = model.pose(self.model_q(q)).ok()?;
        let at = |name: &str| pose.point(name).map(|p| self.place(p));
        let lines = lines
            .iter()
            .map(|&n| {
                if n.is_empty() {
                    Some([f64::NAN; 2])
                } else {
                    at(n)
                }
            })
            .collect::<Option<Vec<_>>>()?;
        let ground = ground
            .iter()
            .map(|&n| Some((n, at(n)?)))
            .collect::<Option<Vec<_>>>()?;
        Some(Drawing {
            lines,
            ground,
            footplate: self.footplate(model, q).ok()?,
        })
    }
}
