//! The spatial-algebra building blocks of the algorithms, written once for their two builds
//! (const parameter `F`):
//!
//! - `F = false`, the **portable** build every CPU runs: each block *is* the method it names
//!   ([`Placement::act_inv_motion`], [`Motion::cross`], [`Inertia::apply`], …), the same
//!   operations in the same order, so the same bits;
//! - `F = true`, the build compiled for AVX2 and FMA (x86-64, selected at run time by
//!   [`dispatch!`]): the same quantity (the same formula, Featherstone, *Rigid Body Dynamics
//!   Algorithms*, 2008, eqs. 2.24, 2.31, 2.32) with its products-and-sums fused ([`mac`]:
//!   `a b + c` in one rounding, one instruction there), a few ulps from the portable result.
//!
//! Rust never contracts `a * b + c` into a fused multiply-add by itself, and `f64::mul_add`
//! without the `fma` target feature is a library call: hence the explicit switch.

use crate::inertia::Inertia;
use crate::motion::{Force, Motion};
use crate::placement::Placement;
pub(crate) use crate::so3::mac;
use crate::spatial::ArticulatedInertia;
use nalgebra::{Matrix3, Vector3};

/// Defines a function `$name` running `$body::<true>` compiled for AVX2 and FMA when the CPU
/// has both (checked at run time with `is_x86_feature_detected!`, a cached flag), and the
/// portable `$body::<false>` otherwise (every other CPU and architecture); and `$fast`, the
/// AVX2/FMA build itself (x86-64 only; calling it requires both features). `$body` should be
/// `#[inline(always)]` so that it is compiled inside each wrapper with its features.
macro_rules! dispatch {
    ($(#[$m:meta])* fn $name:ident / $fast:ident ($($a:ident: $t:ty),* $(,)?) = $body:ident) => {
        $(#[$m])*
        #[inline]
        pub(crate) fn $name($($a: $t),*) {
            #[cfg(target_arch = "x86_64")]
            if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                // SAFETY: the AVX2/FMA build only requires the CPU to support AVX2 and FMA,
                // checked just above.
                unsafe { $fast($($a),*) };
                return;
            }
            $body::<false>($($a),*)
        }

        #[doc = concat!("[`", stringify!($body), "`] compiled for AVX2 and FMA (runtime dispatch in [`", stringify!($name), "`]).")]
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2,fma")]
        pub(crate) fn $fast($($a: $t),*) {
            $body::<true>($($a),*)
        }
    };
}
pub(crate) use dispatch;

/// Whether the dispatched functions of [`dispatch!`] run their AVX2/FMA build on this CPU.
#[cfg(test)]
pub(crate) fn fused_build_runs() -> bool {
    #[cfg(target_arch = "x86_64")]
    return std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma");
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// `R x`.
#[inline(always)]
pub(crate) fn rot<const F: bool>(r: &Matrix3<f64>, x: &Vector3<f64>) -> Vector3<f64> {
    if !F {
        return r * x;
    }
    let row = |k: usize| mac::<F>(r[(k, 2)], x.z, mac::<F>(r[(k, 1)], x.y, r[(k, 0)] * x.x));
    Vector3::new(row(0), row(1), row(2))
}

/// `R x + c`.
#[inline(always)]
pub(crate) fn rot_add<const F: bool>(
    r: &Matrix3<f64>,
    x: &Vector3<f64>,
    c: &Vector3<f64>,
) -> Vector3<f64> {
    if !F {
        return r * x + c;
    }
    let row = |k: usize| {
        mac::<F>(
            r[(k, 2)],
            x.z,
            mac::<F>(r[(k, 1)], x.y, mac::<F>(r[(k, 0)], x.x, c[k])),
        )
    };
    Vector3::new(row(0), row(1), row(2))
}

/// `Rᵀ x`.
#[inline(always)]
pub(crate) fn rot_t<const F: bool>(r: &Matrix3<f64>, x: &Vector3<f64>) -> Vector3<f64> {
    if !F {
        return r.tr_mul(x);
    }
    let col = |k: usize| mac::<F>(r[(2, k)], x.z, mac::<F>(r[(1, k)], x.y, r[(0, k)] * x.x));
    Vector3::new(col(0), col(1), col(2))
}

/// `A B` (3×3).
#[inline(always)]
pub(crate) fn mat_mul<const F: bool>(a: &Matrix3<f64>, b: &Matrix3<f64>) -> Matrix3<f64> {
    if !F {
        return a * b;
    }
    Matrix3::from_fn(|k, l| {
        mac::<F>(
            a[(k, 2)],
            b[(2, l)],
            mac::<F>(a[(k, 1)], b[(1, l)], a[(k, 0)] * b[(0, l)]),
        )
    })
}

/// `a × b`.
#[inline(always)]
pub(crate) fn cross<const F: bool>(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector3<f64> {
    if !F {
        return a.cross(b);
    }
    Vector3::new(
        mac::<F>(a.y, b.z, -(a.z * b.y)),
        mac::<F>(a.z, b.x, -(a.x * b.z)),
        mac::<F>(a.x, b.y, -(a.y * b.x)),
    )
}

/// `c + a × b`.
#[inline(always)]
pub(crate) fn add_cross<const F: bool>(
    c: &Vector3<f64>,
    a: &Vector3<f64>,
    b: &Vector3<f64>,
) -> Vector3<f64> {
    if !F {
        return c + a.cross(b);
    }
    Vector3::new(
        mac::<F>(a.y, b.z, mac::<F>(-a.z, b.y, c.x)),
        mac::<F>(a.z, b.x, mac::<F>(-a.x, b.z, c.y)),
        mac::<F>(a.x, b.y, mac::<F>(-a.y, b.x, c.z)),
    )
}

/// `a · b` ([`Placement::compose`]): `R = R_a R_b`, `p = R_a p_b + p_a`.
#[inline(always)]
pub(crate) fn compose<const F: bool>(a: &Placement, b: &Placement) -> Placement {
    if !F {
        return a.compose(b);
    }
    // Written out entry by entry (`Matrix3::new`, as CRBA had it), not through `mat_mul`
    // (`from_fn`): CRBA measured a few per cent faster this way.
    let (ra, rb, pb) = (&a.rotation, &b.rotation, &b.translation);
    let dot = |k: usize, x: [f64; 3], c: f64| {
        mac::<F>(
            ra[(k, 2)],
            x[2],
            mac::<F>(ra[(k, 1)], x[1], mac::<F>(ra[(k, 0)], x[0], c)),
        )
    };
    let col = |l: usize| [rb[(0, l)], rb[(1, l)], rb[(2, l)]];
    let (c0, c1, c2) = (col(0), col(1), col(2));
    let pbv = [pb.x, pb.y, pb.z];
    Placement {
        rotation: Matrix3::new(
            dot(0, c0, 0.0),
            dot(0, c1, 0.0),
            dot(0, c2, 0.0),
            dot(1, c0, 0.0),
            dot(1, c1, 0.0),
            dot(1, c2, 0.0),
            dot(2, c0, 0.0),
            dot(2, c1, 0.0),
            dot(2, c2, 0.0),
        ),
        translation: Vector3::new(
            dot(0, pbv, a.translation.x),
            dot(1, pbv, a.translation.y),
            dot(2, pbv, a.translation.z),
        ),
    }
}

/// [`Placement::act_inv_motion`]: `ω = Rᵀ ω'`, `v = Rᵀ (v' − p × ω')`.
#[inline(always)]
pub(crate) fn act_inv_motion<const F: bool>(x: &Placement, m: &Motion) -> Motion {
    if !F {
        return x.act_inv_motion(m);
    }
    let d = add_cross::<F>(&m.linear, &m.angular, &x.translation);
    Motion {
        linear: rot_t::<F>(&x.rotation, &d),
        angular: rot_t::<F>(&x.rotation, &m.angular),
    }
}

/// [`Placement::act_force`]: `f' = R f`, `n' = R n + p × f'`.
#[inline(always)]
pub(crate) fn act_force<const F: bool>(x: &Placement, f: &Force) -> Force {
    if !F {
        return x.act_force(f);
    }
    let linear = rot::<F>(&x.rotation, &f.linear);
    let rn = rot::<F>(&x.rotation, &f.angular);
    Force {
        angular: add_cross::<F>(&rn, &x.translation, &linear),
        linear,
    }
}

/// [`Motion::cross`]: `a × m = (ω × v' + v × ω', ω × ω')`.
#[inline(always)]
pub(crate) fn motion_cross<const F: bool>(a: &Motion, m: &Motion) -> Motion {
    if !F {
        return a.cross(m);
    }
    Motion {
        linear: add_cross::<F>(&cross::<F>(&a.angular, &m.linear), &a.linear, &m.angular),
        angular: cross::<F>(&a.angular, &m.angular),
    }
}

/// [`Motion::cross_force`]: `v ×* f = (ω × f, ω × n + v × f)`.
#[inline(always)]
pub(crate) fn cross_force<const F: bool>(v: &Motion, f: &Force) -> Force {
    if !F {
        return v.cross_force(f);
    }
    Force {
        linear: cross::<F>(&v.angular, &f.linear),
        angular: add_cross::<F>(&cross::<F>(&v.angular, &f.angular), &v.linear, &f.linear),
    }
}

/// [`Inertia::apply`]: `f = m (v − c × ω)`, `n = I_c ω + c × f`.
#[inline(always)]
pub(crate) fn inertia_apply<const F: bool>(b: &Inertia, m: &Motion) -> Force {
    if !F {
        return b.apply(m);
    }
    let linear = add_cross::<F>(&m.linear, &m.angular, &b.com) * b.mass;
    Force {
        angular: add_cross::<F>(&rot::<F>(&b.inertia, &m.angular), &b.com, &linear),
        linear,
    }
}

/// [`ArticulatedInertia::apply`]: `f = A v + B ω`, `n = Bᵀ v + C ω`.
#[inline(always)]
pub(crate) fn articulated_apply<const F: bool>(ia: &ArticulatedInertia, m: &Motion) -> Force {
    if !F {
        return ia.apply(m);
    }
    let bw = rot::<F>(&ia.b, &m.angular);
    let cw = rot::<F>(&ia.c, &m.angular);
    let row = |a: &Matrix3<f64>, k: usize, x: &Vector3<f64>, c: f64| {
        mac::<F>(
            a[(k, 2)],
            x.z,
            mac::<F>(a[(k, 1)], x.y, mac::<F>(a[(k, 0)], x.x, c)),
        )
    };
    let col = |a: &Matrix3<f64>, k: usize, x: &Vector3<f64>, c: f64| {
        mac::<F>(
            a[(2, k)],
            x.z,
            mac::<F>(a[(1, k)], x.y, mac::<F>(a[(0, k)], x.x, c)),
        )
    };
    let v = &m.linear;
    Force {
        linear: Vector3::new(
            row(&ia.a, 0, v, bw.x),
            row(&ia.a, 1, v, bw.y),
            row(&ia.a, 2, v, bw.z),
        ),
        angular: Vector3::new(
            col(&ia.b, 0, v, cw.x),
            col(&ia.b, 1, v, cw.y),
            col(&ia.b, 2, v, cw.z),
        ),
    }
}

/// [`ArticulatedInertia::sub_rank_one`]: `I − u uᵀ / d` (`u` a force-like column `I S`).
#[inline(always)]
pub(crate) fn articulated_sub_rank_one<const F: bool>(
    ia: &mut ArticulatedInertia,
    u: &Force,
    inv_d: f64,
) {
    if !F {
        return ia.sub_rank_one(u, inv_d);
    }
    let ul = u.linear * inv_d;
    let ua = u.angular * inv_d;
    for l in 0..3 {
        for k in 0..3 {
            ia.a[(k, l)] = mac::<F>(-ul[k], u.linear[l], ia.a[(k, l)]);
            ia.b[(k, l)] = mac::<F>(-ul[k], u.angular[l], ia.b[(k, l)]);
            ia.c[(k, l)] = mac::<F>(-ua[k], u.angular[l], ia.c[(k, l)]);
        }
    }
}

/// [`ArticulatedInertia::transformed`]: the inertia (in the child frame of `x`) in the parent
/// frame, `I_p = X* I X⁻¹`: with `A' = R A Rᵀ`, `B' = R B Rᵀ`, `C' = R C Rᵀ` and `P = [p]`,
/// `A_p = A'`, `B_p = B' − A' P`, `C_p = C' + P B_p − B'ᵀ P`. In the AVX2/FMA build (`F`) the
/// symmetric blocks `A_p`, `C_p` are computed as their upper triangle (mirrored; so they are
/// exactly symmetric) and the products by the skew matrix `P` without its zero entries:
/// row `k` of `A' P` is `a'_k × p` (`a'_k` row `k` of `A'`), column `l` of `P X` is `p × x_l`.
#[inline(always)]
pub(crate) fn articulated_transformed<const F: bool>(
    ia: &ArticulatedInertia,
    x: &Placement,
) -> ArticulatedInertia {
    if !F {
        return ia.transformed(x);
    }
    let r = &x.rotation;
    let t = &x.translation;
    // R S Rᵀ: T = R S, then (T Rᵀ)_kl = t_k · r_l (rows of T and R).
    let rs_rt = |s: &Matrix3<f64>, sym: bool| {
        let m = mat_mul::<F>(r, s);
        let e = |k: usize, l: usize| {
            mac::<F>(
                m[(k, 2)],
                r[(l, 2)],
                mac::<F>(m[(k, 1)], r[(l, 1)], m[(k, 0)] * r[(l, 0)]),
            )
        };
        if sym {
            let (e00, e01, e02, e11, e12, e22) =
                (e(0, 0), e(0, 1), e(0, 2), e(1, 1), e(1, 2), e(2, 2));
            Matrix3::new(e00, e01, e02, e01, e11, e12, e02, e12, e22)
        } else {
            Matrix3::from_fn(e)
        }
    };
    let a = rs_rt(&ia.a, true);
    let b = rs_rt(&ia.b, false);
    let c = rs_rt(&ia.c, true);
    // B_p = B' − A' P: entry (k, l) = b_kl − (a_k × p)_l.
    let bp = Matrix3::from_fn(|k, l| {
        let (l1, l2) = ((l + 1) % 3, (l + 2) % 3);
        // (a_k × p)_l = a_{k,l1} p_{l2} − a_{k,l2} p_{l1}
        mac::<F>(a[(k, l2)], t[l1], mac::<F>(-a[(k, l1)], t[l2], b[(k, l)]))
    });
    // C_p = C' + P B_p − B'ᵀ P, upper triangle: (P B_p)_kl = (p × bp_l)_k,
    // (B'ᵀ P)_kl = (b_k × p)_l with b_k column k of B'.
    let cpe = |k: usize, l: usize| {
        let (k1, k2) = ((k + 1) % 3, (k + 2) % 3);
        let (l1, l2) = ((l + 1) % 3, (l + 2) % 3);
        // (p × bp_l)_k = p_{k1} bp_{k2,l} − p_{k2} bp_{k1,l}
        let pb = mac::<F>(t[k1], bp[(k2, l)], mac::<F>(-t[k2], bp[(k1, l)], c[(k, l)]));
        // − (b_k × p)_l = −(b_{l1,k} p_{l2} − b_{l2,k} p_{l1})
        mac::<F>(b[(l2, k)], t[l1], mac::<F>(-b[(l1, k)], t[l2], pb))
    };
    let (c00, c01, c02, c11, c12, c22) = (
        cpe(0, 0),
        cpe(0, 1),
        cpe(0, 2),
        cpe(1, 1),
        cpe(1, 2),
        cpe(2, 2),
    );
    ArticulatedInertia {
        a,
        b: bp,
        c: Matrix3::new(c00, c01, c02, c01, c11, c12, c02, c12, c22),
    }
}

/// Tests of the two builds of each algorithm against each other.
#[cfg(test)]
pub(crate) mod testing {
    use crate::data::Data;
    use crate::model::Model;

    /// Which build of an algorithm a test runs.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub(crate) enum Build {
        /// The portable body (`F = false`).
        Portable,
        /// The AVX2/FMA wrapper, called directly (only when [`super::fused_build_runs`]).
        Fused,
        /// The public function (dispatching at run time).
        Dispatched,
    }

    /// `(q, q̇, q̈)`: deterministic, spread over several turns (the sines and cosines of every
    /// quadrant) and over ±3 rad/s, ±3 rad/s².
    pub(crate) struct State {
        pub(crate) q: Vec<f64>,
        pub(crate) qd: Vec<f64>,
        pub(crate) qdd: Vec<f64>,
    }

    /// For the UR5 and the Panda (9 DoF, and with its fingers locked), 200 states each: the
    /// dispatched function gives the same bits as the build it selects (the AVX2/FMA one
    /// where the CPU has both, the portable one elsewhere), and the two builds agree entry by
    /// entry to `rel` times the largest magnitude of the portable result. `run` computes an
    /// algorithm's result with the given build.
    pub(crate) fn builds_agree(
        what: &str,
        rel: f64,
        run: impl Fn(&Model, &mut Data, &State, Build) -> Vec<f64>,
    ) {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/urdf/");
        let ur5 = Model::from_urdf_file(format!("{dir}ur5.urdf"), &Default::default()).unwrap();
        let panda = Model::from_urdf_file(format!("{dir}panda.urdf"), &Default::default()).unwrap();
        let panda7 = panda
            .reduced_at_zero(&["panda_finger_joint1", "panda_finger_joint2"])
            .unwrap();
        let mut worst: f64 = 0.0;
        for m in [&ur5, &panda, &panda7] {
            let n = m.nv();
            let mut data = Data::new(m);
            for k in 0..200 {
                let wave = |f: f64, a: f64| -> Vec<f64> {
                    (0..n)
                        .map(|i| (f * (k * n + i) as f64 + 0.1 * k as f64).sin() * a)
                        .collect()
                };
                let s = State {
                    q: wave(0.37, 3.0),
                    qd: wave(0.53, 3.0),
                    qdd: wave(0.71, 3.0),
                };
                let portable = run(m, &mut data, &s, Build::Portable);
                let dispatched = run(m, &mut data, &s, Build::Dispatched);
                if !super::fused_build_runs() {
                    assert_eq!(dispatched, portable, "{what}: the portable build runs");
                    continue;
                }
                let fused = run(m, &mut data, &s, Build::Fused);
                assert_eq!(dispatched, fused, "{what} dispatches to the AVX2/FMA build");
                let scale = portable.iter().fold(0.0f64, |a, x| a.max(x.abs()));
                for (x, y) in portable.iter().zip(&fused) {
                    worst = worst.max((x - y).abs() / scale);
                    assert!(
                        (x - y).abs() <= rel * scale,
                        "{what} ({}, state {k}): {x} vs {y} (scale {scale})",
                        m.name
                    );
                }
            }
        }
        eprintln!("{what}: worst difference {worst:e} of the largest entry");
    }
}
