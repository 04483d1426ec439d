//! Position–attitude decoupling (5) (docs/semantics.md §6): from the virtual control `U_p` and
//! the yaw reference to the thrust and the roll/pitch commands.

use crate::numerics::lanes::F;
use crate::numerics::math;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttitudeCommand<const N: usize> {
    pub thrust: F<N>,
    pub phi: F<N>,
    pub theta: F<N>,
}

/// (5), with `asin` clamped and `atan2` for the pitch (docs/semantics.md §6); `φ = 0` where the
/// thrust is zero. `sin_yaw`, `cos_yaw` are of `ψ_d`.
#[inline(always)]
pub fn decouple<const N: usize>(up: &[F<N>; 3], m: F<N>, g: F<N>, sin_yaw: F<N>, cos_yaw: F<N>) -> AttitudeCommand<N> {
    let uzg = up[2] + g;
    let thrust = m * (up[0] * up[0] + up[1] * up[1] + uzg * uzg).sqrt();
    let ratio = ((m / thrust) * (up[0] * sin_yaw - up[1] * cos_yaw)).clamp(F::splat(-1.0), F::splat(1.0));
    let phi = thrust.eq_zero().select(F::splat(0.0), math::asin_f(ratio));
    let theta = math::atan2_f(up[0] * cos_yaw + up[1] * sin_yaw, uzg);
    AttitudeCommand { thrust, phi, theta }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::plant::AttitudeTrig;

    #[test]
    fn decoupled_command_reproduces_the_virtual_control() {
        // At the commanded attitude, the thrust produces exactly U_p (docs/semantics.md §3 vs §6).
        let (m, g) = (F([0.625]), F([9.81]));
        for &up in &[[0.3, -0.7, 1.2], [-2.0, 1.0, -3.0], [0.0, 0.0, 0.0]] {
            for &psi in &[0.0, 0.5, -2.0f64] {
                let up = up.map(|x| F([x]));
                let c = decouple(&up, m, g, F([psi.sin()]), F([psi.cos()]));
                let trig = AttitudeTrig::new(&[c.phi, c.theta, F([psi])]);
                let acc = trig.thrust_acceleration(c.thrust, m, g);
                for k in 0..3 {
                    assert!((acc[k].0[0] - up[k].0[0]).abs() < 1e-12, "{up:?} {psi}: {acc:?}");
                }
            }
        }
    }

    #[test]
    fn zero_thrust_gives_zero_roll() {
        let c = decouple(&[F([0.0]), F([0.0]), F([-9.81])], F([0.625]), F([9.81]), F([0.0]), F([1.0]));
        assert_eq!(c.thrust.0[0], 0.0);
        assert_eq!(c.phi.0[0], 0.0);
    }
}
