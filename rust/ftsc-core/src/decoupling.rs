//! Position–attitude decoupling (5) (SPEC §6): from the virtual control `U_p` and
//! the yaw reference to the thrust and the roll/pitch commands.

use crate::math;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttitudeCommand {
    pub thrust: f64,
    pub phi: f64,
    pub theta: f64,
}

/// (5), with `asin` clamped and `atan2` for the pitch (SPEC §6). `sin_yaw`, `cos_yaw`
/// are of `ψ_d`.
#[inline(always)]
pub fn decouple(up: &[f64; 3], m: f64, g: f64, sin_yaw: f64, cos_yaw: f64) -> AttitudeCommand {
    let uzg = up[2] + g;
    let thrust = m * math::sqrt(up[0] * up[0] + up[1] * up[1] + uzg * uzg);
    let phi = if thrust == 0.0 {
        0.0
    } else {
        math::asin(((m / thrust) * (up[0] * sin_yaw - up[1] * cos_yaw)).clamp(-1.0, 1.0))
    };
    let theta = math::atan2(up[0] * cos_yaw + up[1] * sin_yaw, uzg);
    AttitudeCommand { thrust, phi, theta }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::AttitudeTrig;

    #[test]
    fn decoupled_command_reproduces_the_virtual_control() {
        // At the commanded attitude, the thrust produces exactly U_p (SPEC §3 vs §6).
        let (m, g) = (0.625, 9.81);
        for &up in &[[0.3, -0.7, 1.2], [-2.0, 1.0, -3.0], [0.0, 0.0, 0.0]] {
            for &psi in &[0.0, 0.5, -2.0] {
                let c = decouple(&up, m, g, f64::sin(psi), f64::cos(psi));
                let trig = AttitudeTrig::new(&[c.phi, c.theta, psi]);
                let acc = trig.thrust_acceleration(c.thrust, m, g);
                for k in 0..3 {
                    assert!((acc[k] - up[k]).abs() < 1e-12, "{up:?} {psi}: {acc:?}");
                }
            }
        }
    }

    #[test]
    fn zero_thrust_gives_zero_roll() {
        let c = decouple(&[0.0, 0.0, -9.81], 0.625, 9.81, 0.0, 1.0);
        assert_eq!(c.thrust, 0.0);
        assert_eq!(c.phi, 0.0);
    }
}
