//! Solar radiation pressure on a flat sail (the paper's eq. 6; Montenbruck & Gill eq. 3.73).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::{Context, Perturbation};

/// A flat sail with specular reflectivity eps' (0 = black, eq. 7; 1 = perfect mirror).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Sail {
    /// Specular reflectivity eps' in [0, 1] [-].
    pub reflectivity: f64,
}

/// Eq. (6): F = -P cos(beta) (A/m0) [(1 - eps') S + 2 eps' cos(beta) N] [m/s²] for pressure P
/// [N/m²], area-to-mass ratio A/m0 [m²/kg], reflectivity eps', unit Sun direction S and unit
/// sail normal N, with cos(beta) = N . S.
///
/// The sail is flat and two-sided: when N . S < 0 the lit face's normal is -N, so the force
/// never points towards the Sun (F . S <= 0). A zero area gives exactly zero.
pub fn sail_acceleration(
    pressure: f64,
    area_to_mass: f64,
    reflectivity: f64,
    sun_dir: &Vector3<f64>,
    normal: &Vector3<f64>,
) -> Vector3<f64> {
    if area_to_mass == 0.0 {
        return Vector3::zeros();
    }
    let c = normal.dot(sun_dir);
    let (cos_beta, n) = if c >= 0.0 {
        (c, *normal)
    } else {
        (-c, -*normal)
    };
    let k = -pressure * cos_beta * area_to_mass;
    sun_dir * (k * (1.0 - reflectivity)) + n * (k * 2.0 * reflectivity * cos_beta)
}

impl Perturbation for Sail {
    fn acceleration(&self, ctx: &Context) -> Vector3<f64> {
        if ctx.illumination <= 0.0 {
            return Vector3::zeros();
        }
        sail_acceleration(
            ctx.pressure * ctx.illumination,
            ctx.sail.area_to_mass,
            self.reflectivity,
            &ctx.sun_dir,
            &ctx.sail.normal,
        )
    }
}

/// A sail as specified: its optics and its actual size.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SailSpec {
    /// Specular reflectivity eps' in [0, 1] (0: the paper's black sail, eq. 7).
    pub reflectivity: f64,
    /// The sail's actual area-to-mass ratio A/m0 [m²/kg]; `None` lets the design size it.
    pub area_to_mass: Option<f64>,
}

impl Default for SailSpec {
    fn default() -> Self {
        SailSpec {
            reflectivity: 0.0,
            area_to_mass: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn black_sail_is_eq7() {
        // eps' = 0: F = -C cos(beta) S with C = P A / m0 (eq. 7).
        let s = Vector3::new(0.0, 0.6, 0.8);
        let n = Vector3::new(0.0, 0.0, 1.0);
        let f = sail_acceleration(4.56e-6, 10.0, 0.0, &s, &n);
        assert_relative_eq!(f, -s * (4.56e-6 * 10.0 * 0.8), max_relative = 1e-15);
    }

    #[test]
    fn mirror_pushes_along_the_normal_with_cos_squared() {
        // eps' = 1: F = -2 P (A/m) cos²(beta) N.
        let s = Vector3::new(0.0, 0.6, 0.8);
        let n = Vector3::new(0.0, 0.0, 1.0);
        let f = sail_acceleration(4.56e-6, 1.0, 1.0, &s, &n);
        assert_relative_eq!(f, -n * (2.0 * 4.56e-6 * 0.64), max_relative = 1e-15);
    }

    #[test]
    fn edge_on_and_zero_area_give_nothing_and_back_face_still_pushes_away() {
        let s = Vector3::new(1.0, 0.0, 0.0);
        assert_eq!(
            sail_acceleration(4.56e-6, 5.0, 0.3, &s, &Vector3::new(0.0, 1.0, 0.0)),
            Vector3::zeros()
        );
        assert_eq!(
            sail_acceleration(4.56e-6, 0.0, 0.3, &s, &s),
            Vector3::zeros()
        );
        let n = Vector3::new(-0.6, 0.8, 0.0);
        let f = sail_acceleration(4.56e-6, 5.0, 0.5, &s, &n);
        assert!(f.dot(&s) < 0.0);
        assert_relative_eq!(
            f,
            sail_acceleration(4.56e-6, 5.0, 0.5, &s, &-n),
            max_relative = 1e-15
        );
    }
}
