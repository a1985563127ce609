//! Scalar and SO(3) helpers: a fast `(sin, cos)`, the skew matrix, Rodrigues' formula, the
//! SO(3) exponential and logarithm, and how far a matrix is from a rotation.

use nalgebra::{Matrix3, Vector3};

/// The skew-symmetric matrix `[a]` with `[a] b = a × b`.
#[inline(always)]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// `a b + c`: one fused multiply-add (one rounding) when `F`, else a product and a sum (two
/// roundings, the portable code's result). `F` only in code compiled with the `fma` target
/// feature (where it is one instruction; elsewhere `mul_add` is a library call).
#[inline(always)]
pub(crate) fn mac<const F: bool>(a: f64, b: f64, c: f64) -> f64 {
    if F { a.mul_add(b, c) } else { a * b + c }
}

/// Largest deviation of a matrix from a rotation: `max(‖RᵀR − 1‖_max, |det R − 1|)`.
pub fn rotation_deviation(r: &Matrix3<f64>) -> f64 {
    (r.transpose() * r - Matrix3::identity())
        .amax()
        .max((r.determinant() - 1.0).abs())
}

/// `(sin x, cos x)` in pure Rust (fdlibm's kernels, Cody–Waite reduction by π/2 in three
/// 33-bit parts), accurate to ~1 ulp for |x| < 2²⁰; larger or non-finite arguments fall back to
/// `f64::sin_cos`. Why not `f64::sin_cos`: glibc's `sincos` (its FMA/AVX variant) costs
/// ~50 ns per call here when called from SSE2 code (a third of CRBA's time on a UR5), this
/// inlines to ~20 multiply-adds.
#[inline(always)]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    const FRAC_2_PI: f64 = std::f64::consts::FRAC_2_PI;
    const PIO2_1: f64 = 1.5707963267341256;
    const PIO2_2: f64 = 6.077100506303966e-11;
    const PIO2_3: f64 = 2.0222662487111665e-21;
    const PIO2_3T: f64 = 8.4784276603689e-32;
    // Also catches NaN and ±∞ (`is_finite` alone would not bound |n|).
    if x.is_nan() || x.abs() >= 1_048_576.0 {
        return x.sin_cos();
    }
    // Round to nearest by the 1.5·2⁵² trick (`f64::round` is a libm call without SSE4.1).
    const SHIFTER: f64 = 6_755_399_441_055_744.0;
    let n = (x * FRAC_2_PI + SHIFTER) - SHIFTER;
    // n·PIO2_k is exact (|n| < 2²⁰, each part has 33 significant bits).
    let r = (((x - n * PIO2_1) - n * PIO2_2) - n * PIO2_3) - n * PIO2_3T;
    let (sin_r, cos_r) = kernel_sin_cos(r);
    // Quadrant k: (sin, cos) = (s, c), (c, −s), (−s, −c), (−c, s). Random angles make a
    // `match` here mispredict; selects and sign tables compile without branches.
    const SIN_SIGN: [f64; 4] = [1.0, 1.0, -1.0, -1.0];
    const COS_SIGN: [f64; 4] = [1.0, -1.0, -1.0, 1.0];
    let k = ((n as i64) & 3) as usize;
    let swap = k & 1 == 1;
    let a = if swap { cos_r } else { sin_r };
    let b = if swap { sin_r } else { cos_r };
    (a * SIN_SIGN[k], b * COS_SIGN[k])
}

/// fdlibm's `__kernel_sin` / `__kernel_cos` of a reduced argument `r ∈ [−π/4, π/4]`.
#[inline(always)]
fn kernel_sin_cos(r: f64) -> (f64, f64) {
    kernel_sin_cos_f::<false>(r)
}

/// [`kernel_sin_cos`], its Horner steps fused ([`mac`]) when `F` (the AVX2/FMA builds);
/// without `F` the same operations as fdlibm's.
#[inline(always)]
fn kernel_sin_cos_f<const F: bool>(r: f64) -> (f64, f64) {
    let z = r * r;
    // fdlibm __kernel_sin / __kernel_cos on [−π/4, π/4].
    const S1: f64 = -0.16666666666666632;
    const S2: f64 = 0.00833333333332249;
    const S3: f64 = -0.0001984126982985795;
    const S4: f64 = 2.7557313707070068e-06;
    const S5: f64 = -2.5050760253406863e-08;
    const S6: f64 = 1.58969099521155e-10;
    const C1: f64 = 0.0416666666666666;
    const C2: f64 = -0.001388888888887411;
    const C3: f64 = 2.480158728947673e-05;
    const C4: f64 = -2.7557314351390663e-07;
    const C5: f64 = 2.087572321298175e-09;
    const C6: f64 = -1.1359647557788195e-11;
    let m = mac::<F>;
    // S2 + z (S3 + z (S4 + z (S5 + z S6))), sin r = r + (z r) (S1 + z ps)
    let ps = m(z, m(z, m(z, m(z, S6, S5), S4), S3), S2);
    let sin_r = m(z * r, m(z, ps, S1), r);
    // z (C1 + z (C2 + … + z C6)), cos r = w + (((1 − w) − z/2) + z pc), w = 1 − z/2
    let pc = z * m(z, m(z, m(z, m(z, m(z, C6, C5), C4), C3), C2), C1);
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let cos_r = w + m(z, pc, (1.0 - w) - hz);
    (sin_r, cos_r)
}

/// [`sin_cos`] of every `x[i]` into `out[i]`, without `F` the same values bit for bit,
/// written so that the loop has no branch and vectorises: when every argument is below 2²⁰ in magnitude (the
/// test is false for NaN), the quadrant comes from the low bits of the rounding sum and its
/// signs and swap are bit masks (a negation is exact, so flipping the sign bit equals
/// [`sin_cos`]'s multiplication by ±1); otherwise each element goes through [`sin_cos`].
/// Panics if the slices' lengths differ.
///
/// `F` (the AVX2/FMA builds): the kernels' Horner steps and the reduction's multiply-subtracts
/// fused ([`mac`]); then not the same bits as [`sin_cos`], but like it within 2 ulps of
/// `f64::sin_cos` (tested).
#[inline(always)]
pub(crate) fn sin_cos_slice_f<const F: bool>(x: &[f64], out: &mut [(f64, f64)]) {
    assert_eq!(x.len(), out.len());
    if !x.iter().fold(true, |ok, &v| ok & (v.abs() < 1_048_576.0)) {
        for (o, &v) in out.iter_mut().zip(x) {
            *o = sin_cos(v);
        }
        return;
    }
    const FRAC_2_PI: f64 = std::f64::consts::FRAC_2_PI;
    const PIO2_1: f64 = 1.5707963267341256;
    const PIO2_2: f64 = 6.077100506303966e-11;
    const PIO2_3: f64 = 2.0222662487111665e-21;
    const PIO2_3T: f64 = 8.4784276603689e-32;
    const SHIFTER: f64 = 6_755_399_441_055_744.0;
    const SIGN: u64 = 1 << 63;
    for (o, &v) in out.iter_mut().zip(x) {
        let t = v * FRAC_2_PI + SHIFTER;
        let n = t - SHIFTER;
        // t's ulp is 1 and SHIFTER's mantissa ends in 52 − 1 zero bits: its low bits are n's.
        let k = t.to_bits();
        // (The products by the first three parts are exact: fused or not, the same bits.)
        let m = mac::<F>;
        let r = m(-n, PIO2_3T, m(-n, PIO2_3, m(-n, PIO2_2, m(-n, PIO2_1, v))));
        let (sin_r, cos_r) = kernel_sin_cos_f::<F>(r);
        // Quadrant k mod 4: (sin, cos) = (s, c), (c, −s), (−s, −c), (−c, s).
        let swap = 0u64.wrapping_sub(k & 1);
        let (sb, cb) = (sin_r.to_bits(), cos_r.to_bits());
        let a = (cb & swap) | (sb & !swap);
        let b = (sb & swap) | (cb & !swap);
        let sin_sign = (k & 2) << 62;
        let cos_sign = (k.wrapping_add(1) & 2) << 62;
        *o = (
            f64::from_bits(a ^ (sin_sign & SIGN)),
            f64::from_bits(b ^ (cos_sign & SIGN)),
        );
    }
}

/// Rodrigues' formula `1 + sin q [a] + (1 − cos q) [a]²` for a unit axis `a`.
#[inline]
pub(crate) fn axis_rotation(a: &Vector3<f64>, s: f64, c: f64) -> Matrix3<f64> {
    let k = skew(a);
    Matrix3::identity() + k * s + (k * k) * (1.0 - c)
}

/// The rotation matrix `exp([φ]) = 1 + (sin θ/θ) [φ] + ((1 − cos θ)/θ²) [φ]²`, `θ = |φ|`
/// (Rodrigues' formula; the SO(3) exponential, inverse of
/// [`log3`] for `θ ≤ π`). `(1 − cos θ)/θ²` is computed as
/// `½ (sin(θ/2)/(θ/2))²`, which has no cancellation for small θ.
pub fn exp3(phi: &Vector3<f64>) -> Matrix3<f64> {
    let theta = phi.norm();
    if theta == 0.0 {
        return Matrix3::identity();
    }
    let half = 0.5 * theta;
    let sinc_half = half.sin() / half;
    let k = skew(phi);
    Matrix3::identity() + k * (theta.sin() / theta) + (k * k) * (0.5 * sinc_half * sinc_half)
}

/// The rotation vector `θ a` of a rotation matrix (SO(3) logarithm, `|θ| ≤ π`), through the
/// unit quaternion `(w, v)` with `w ≥ 0`: `θ a = 2 atan2(|v|, w) v / |v|`, which stays accurate
/// near 0 and near π (unlike `acos((tr R − 1)/2)`).
pub fn log3(r: &Matrix3<f64>) -> Vector3<f64> {
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(
        &nalgebra::Rotation3::from_matrix_unchecked(*r),
    );
    let (mut w, mut v) = (q.w, q.imag());
    if w < 0.0 {
        w = -w;
        v = -v;
    }
    let s = v.norm();
    if s < 1e-300 {
        return Vector3::zeros();
    }
    v * (2.0 * s.atan2(w) / s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn portable_sin_cos_slice_is_sin_cos_bit_for_bit() {
        let mut x: Vec<f64> = (-20000..20000)
            .map(|k| k as f64 * 0.000_913_7 * 57.0)
            .collect();
        x.extend((-40..40).map(|k| k as f64 * std::f64::consts::FRAC_PI_2));
        x.extend([0.0, -0.0, 1e-300, -1e-300, 1_048_575.9, -1_048_575.9]);
        let mut out = vec![(0.0, 0.0); x.len()];
        sin_cos_slice_f::<false>(&x, &mut out);
        for (&v, &(s, c)) in x.iter().zip(&out) {
            let (s0, c0) = sin_cos(v);
            assert_eq!(
                (s.to_bits(), c.to_bits()),
                (s0.to_bits(), c0.to_bits()),
                "x = {v}"
            );
        }
        // Out of range or NaN anywhere: every element through sin_cos.
        for bad in [f64::NAN, f64::INFINITY, 2.0e6] {
            let x = [0.3, bad, -1.2];
            let mut out = [(0.0, 0.0); 3];
            sin_cos_slice_f::<false>(&x, &mut out);
            for (&v, &(s, c)) in x.iter().zip(&out) {
                let (s0, c0) = sin_cos(v);
                assert_eq!((s.to_bits(), c.to_bits()), (s0.to_bits(), c0.to_bits()));
            }
        }
    }

    /// Distance in units in the last place of `b` between `a` and `b` (the spacing of
    /// doubles at |b|; subnormal spacing near zero).
    fn ulps(a: f64, b: f64) -> f64 {
        let spacing = f64::from_bits(b.abs().to_bits() + 1) - b.abs();
        (a - b).abs() / spacing.max(f64::from_bits(1))
    }

    /// Both builds of [`sin_cos_slice_f`] (portable; fused Horner steps) are within 2 ulps of
    /// `f64::sin_cos` (glibc's, correctly rounded in practice) for every argument below 2²⁰
    /// in magnitude, the kernel's range (fdlibm's kernels are < 1 ulp; the Cody–Waite
    /// reduction by 3 × 33 + 53 bits of π/2 adds far less; fusing only changes roundings
    /// inside the polynomials), and equal to it beyond (the fallback) and for non-finite
    /// arguments. A cover of [−2²⁰, 2²⁰]: every magnitude from 1e-300, a fine grid over the
    /// joint-angle range ±4π, the multiples of π/2 (where one result is near zero) and
    /// random arguments (proptest).
    #[test]
    fn sin_cos_slice_within_two_ulps_of_std() {
        let check = |x: &[f64]| -> f64 {
            let mut worst: f64 = 0.0;
            let (mut portable, mut fused) = (vec![(0.0, 0.0); x.len()], vec![(0.0, 0.0); x.len()]);
            sin_cos_slice_f::<false>(x, &mut portable);
            // Without the `fma` target feature `mul_add` is a (correctly rounded) library
            // call: the same bits as the AVX2/FMA build's instruction.
            sin_cos_slice_f::<true>(x, &mut fused);
            for (k, &v) in x.iter().enumerate() {
                let (s0, c0) = v.sin_cos();
                for (s, c) in [portable[k], fused[k]] {
                    if v.is_finite() {
                        let e = ulps(s, s0).max(ulps(c, c0));
                        assert!(
                            e <= 2.0,
                            "x = {v:e}: ({s:e}, {c:e}) vs ({s0:e}, {c0:e}), {e} ulps"
                        );
                        worst = worst.max(e);
                    } else {
                        assert!(s.is_nan() && c.is_nan());
                    }
                }
            }
            worst
        };
        let mut x: Vec<f64> = (-30000..=30000)
            .map(|k| k as f64 * (4.0 * std::f64::consts::PI / 30000.0))
            .collect();
        x.extend((-3000..3000).map(|k| k as f64 * std::f64::consts::FRAC_PI_2));
        x.extend((-300..20).flat_map(|e| [10f64.powi(e), -(10f64.powi(e)) * 1.37]));
        x.extend([1_048_575.9, -1_048_575.9, 1_048_576.0, 1e300, -0.0]);
        let worst = check(&x);
        eprintln!("sin_cos_slice: worst {worst} ulps");
        assert!(check(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]) == 0.0);
        proptest::proptest!(proptest::prelude::ProptestConfig::with_cases(2000), |(v in -1_048_576.0f64..1_048_576.0, w in -7.0f64..7.0)| {
            check(&[v, w, v * 1e-6, w * 1e-9]);
        });
    }

    #[test]
    fn sin_cos_matches_libm() {
        let mut worst: f64 = 0.0;
        let mut x = -1000.0f64;
        while x < 1000.0 {
            for y in [x, x * 1e-3, x * 1e-9, x * 1e3] {
                let (s, c) = sin_cos(y);
                let (s0, c0) = y.sin_cos();
                worst = worst.max((s - s0).abs()).max((c - c0).abs());
            }
            x += 0.000_913_7;
        }
        // A few ulps of 1: the kernels are fdlibm's, only the reduction differs.
        assert!(worst < 4.0 * f64::EPSILON, "worst {worst:e}");
        for k in -40..40 {
            // Near multiples of π/2 the small result keeps its relative accuracy.
            let y = k as f64 * std::f64::consts::FRAC_PI_2;
            let (s, c) = sin_cos(y);
            let (s0, c0) = y.sin_cos();
            assert!(
                (s - s0).abs() <= 4.0 * f64::EPSILON * s0.abs(),
                "{k}: {s:e} {s0:e}"
            );
            assert!(
                (c - c0).abs() <= 4.0 * f64::EPSILON * c0.abs(),
                "{k}: {c:e} {c0:e}"
            );
        }
        assert!(sin_cos(f64::NAN).0.is_nan());
        assert_eq!(sin_cos(1e300), 1e300f64.sin_cos());
    }

    #[test]
    fn log3_inverts_exp() {
        for (k, w) in [
            Vector3::new(0.3, -0.2, 0.1),
            Vector3::new(1e-9, 2e-9, -1e-9),
            Vector3::new(0.0, 0.0, 3.1),
            Vector3::new(-1.0, 2.0, 0.5).normalize() * (std::f64::consts::PI - 1e-7),
            Vector3::new(2.0, -1.0, 0.0),
        ]
        .iter()
        .enumerate()
        {
            let r = *nalgebra::Rotation3::from_scaled_axis(*w).matrix();
            let got = log3(&r);
            assert!(
                (got - w).norm() <= 1e-9 * w.norm().max(1e-9),
                "{k}: {got} vs {w}"
            );
        }
        assert_eq!(log3(&Matrix3::identity()), Vector3::zeros());
    }
}
