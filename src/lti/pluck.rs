//! The disturbance every loop run starts from: released at rest from the static deflection under a
//! unit held input on every channel, x = −A⁻¹ B 1, scaled so that the largest of the first `n_points`
//! outputs (the point displacements) is 1. The time-domain loop and the rig FMU share it, so that a
//! master wiring the rig FMU starts where the loop FMU starts.

use super::StateSpace;
use nalgebra::DVector;

pub fn unit_pluck(ss: &StateSpace, n_points: usize) -> Result<Vec<f64>, String> {
    let ones = DVector::from_element(ss.n_inputs(), 1.0);
    let x_static =
        ss.a.clone()
            .lu()
            .solve(&(-(&ss.b * ones)))
            .ok_or_else(|| "the state matrix is singular (a rigid-body mode?)".to_string())?;
    let u_max = (ss.c.rows(0, n_points) * &x_static).amax();
    if !(u_max.is_finite() && u_max > 0.0) {
        return Err("equal inputs do not move the points".into());
    }
    Ok((x_static / u_max).as_slice().to_vec())
}
