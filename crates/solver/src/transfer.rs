//! Moving a wrench between a robot's grip point and the object's reference point (Choi–Lee eq. 3–5),
//! used by the load distribution and by the grasp matrix alike: `S_i`, `R_i`, `R_i⁻¹`, their
//! closed-form products with a wrench, and `V_i = J_iᵀ R_i⁻¹`. World frame, wrenches force first
//! ([f (N); m (N·m)]), offsets `r_i` = grip point − reference point (m).

use nalgebra::{DMatrix, Matrix3, Matrix6, MatrixXx6, Vector3, Vector6};

/// `S_i = [r_i]×` (Choi–Lee eq. 3), so that `S_i f = r_i × f`. World frame.
pub fn cross_matrix(r: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0)
}

/// `R_i = [I 0; S_i I]` (Choi–Lee eq. 3): maps robot i's grip wrench `F_i` (at the grip point) to
/// the same wrench at the reference point, `h_i = R_i F_i`. World frame, force first.
pub fn wrench_transfer(r: &Vector3<f64>) -> Matrix6<f64> {
    let mut m = Matrix6::identity();
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&cross_matrix(r));
    m
}

/// `R_i⁻¹ = [I 0; −S_i I]` (Choi–Lee eq. 4), closed form.
pub fn wrench_transfer_inverse(r: &Vector3<f64>) -> Matrix6<f64> {
    wrench_transfer(&-r)
}

/// `h = R_i F_i` (eq. 3): grip-point wrench to reference-point wrench, `[f; m + r × f]`.
pub fn grip_to_reference(r: &Vector3<f64>, grip: &Vector6<f64>) -> Vector6<f64> {
    let f = grip.fixed_rows::<3>(0).into_owned();
    let m = grip.fixed_rows::<3>(3) + r.cross(&f);
    Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
}

/// `F_i = R_i⁻¹ h` (eq. 4): reference-point wrench to grip-point wrench, `[f; m − r × f]`.
pub fn reference_to_grip(r: &Vector3<f64>, h: &Vector6<f64>) -> Vector6<f64> {
    grip_to_reference(&-r, h)
}

/// `V_i = J_iᵀ R_i⁻¹` (Choi–Lee eq. 5), n_i × 6: joint torques produced by a reference-point
/// wrench `h_i` applied by robot i, `τ_i = V_i h_i + u_i`. Allocates; the hot path never forms it.
pub fn torque_map(jacobian: &DMatrix<f64>, r: &Vector3<f64>) -> MatrixXx6<f64> {
    let rinv = wrench_transfer_inverse(r);
    jacobian.transpose() * rinv
}
