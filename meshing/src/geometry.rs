//! The swimmer-in-channel domain as signed distance functions, with its analytic volume and
//! areas — the reference the mesh generator is checked against.
//!
//! Sign convention: every `*_distance` is negative inside the named solid (or, for
//! [`SwimmerDomain::fluid_distance`], inside the fluid) and its magnitude is the Euclidean
//! distance to the surface outside the solid (a lower bound inside, where unions are involved).
//!
//! - **Channel**: the cylinder `y^2 + (z - offset)^2 < R^2`, `|x - x_mid| < L/2`, centred on the
//!   swimmer's mid-length `x_mid`; the swimmer axis is the x axis, displaced by `offset` towards
//!   -z from the channel axis (the channel spans `z` from `offset - R` to
//!   `offset + R`, i.e. -1.4 to 2.2 in the thesis' off-center set).
//! - **Body**: cylinder `0 <= x <= c`, radius `a`, and a hemisphere of radius `a` centred at
//!   `(c, 0, 0)` (or a flat front face).
//! - **Tail**: the true helical tube of radius `r` around the [`Helix`] centre line, with a flat
//!   root face in the body's rear plane and a hemispherical tip cap (a smooth surface that a
//!   carved mesh follows without a crease; its drag differs from a flat tip's by far less than
//!   the discretisation error); or the thesis' straight cylinder along `-x` of length `L_tail`
//!   with a flat tip.

use crate::helix::Helix;
use crate::vec3::norm;

/// Which tail surface is meshed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TailShape {
    /// The true helical tube around the centre line.
    Helical,
    /// The straight reference cylinder of the thesis' ALE model.
    Straight,
    /// The thesis' straight cylinder displaced by the travelling wave at one instant: every y-z
    /// cross-section is the disc of radius `r` centred on the centre line, `{(x, c_perp(-x) + r n)}`
    /// for `-L <= x <= 0`, flat ends. Volume `pi r^2 L` (Cavalieri); its perpendicular
    /// sections are thinner than the tube's at large pitch angles.
    Sheared,
}

/// The swimmer in its channel.
#[derive(Debug, Clone, PartialEq)]
pub struct SwimmerDomain {
    /// Channel radius.
    pub channel_radius: f64,
    /// Channel length.
    pub channel_length: f64,
    /// Swimmer axis offset from the channel axis (towards -z).
    pub offset: f64,
    /// The swimmer's mid-length from the channel's middle, towards +x (0: centred).
    pub axial: f64,
    /// Body radius.
    pub body_radius: f64,
    /// Length of the body's cylindrical part.
    pub cylinder_length: f64,
    /// Hemispherical nose (otherwise flat).
    pub hemisphere: bool,
    /// Radius of the fillet that rounds the body's rear rim (0: a sharp rim).
    pub rim_radius: f64,
    /// Tail centre line.
    pub helix: Helix,
    /// Filament radius.
    pub filament_radius: f64,
    /// A helical tube whose radius shrinks towards the root (`None`: the constant filament
    /// radius). Only the mesher's offset tube uses it ([`crate::shell`]).
    pub root_taper: Option<RootTaper>,
    /// Tail form.
    pub tail: TailShape,
}

/// The radius of a helical tube that shrinks towards its root,
///
/// ```text
/// rho(s) = r - (r - rho_0) exp(-(s / w)^2),
/// ```
///
/// `r` the domain's `filament_radius`, `rho_0` the radius at the root and `w` the width of the
/// taper: the mesher's offset tube around the tail must stay inside the centre line's curvature
/// radius, which is smallest on the root ramp (0.11 for the D tails). The tube meets the rear
/// face at a right angle (the centre line leaves the face along the axis), a crease the carving
/// resolves with the plane's own function on the tail's side (`carving::PlaneSide`). (An earlier
/// version's conical collar joined it to the face, because the carving chamfered that crease;
/// a tangent fillet was tried too: where it meets the face its surface contains the rays, and the
/// prisms swept there are flat.)
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootTaper {
    /// Radius at the root, `rho_0`.
    pub root_radius: f64,
    /// Width `w` over which the radius grows to the filament radius.
    pub width: f64,
    /// Radius of the filament inside the tapered tube, which the shell between them is swept to.
    pub inner_radius: f64,
}

impl SwimmerDomain {
    /// The helical tube's radius at the centre-line parameter `s` (the filament radius unless
    /// [`SwimmerDomain::root_taper`] is set).
    pub fn tail_radius_at(&self, s: f64) -> f64 {
        let r = self.filament_radius;
        match self.root_taper {
            Some(t) => r - (r - t.root_radius) * (-(s / t.width).powi(2)).exp(),
            None => r,
        }
    }

    /// Total body length.
    pub fn body_length(&self) -> f64 {
        self.cylinder_length + if self.hemisphere { self.body_radius } else { 0.0 }
    }

    /// The x of the channel's middle: the swimmer's mid-length, less its `axial` place.
    pub fn mid_x(&self) -> f64 {
        0.5 * (self.body_length() - self.helix.length()) - self.axial
    }

    /// Signed distance to the channel wall and ends (negative inside the channel).
    pub fn channel_distance(&self, p: [f64; 3]) -> f64 {
        let rho = p[1].hypot(p[2] - self.offset);
        let qx = rho - self.channel_radius;
        let qy = (p[0] - self.mid_x()).abs() - 0.5 * self.channel_length;
        let outside = qx.max(0.0).hypot(qy.max(0.0));
        outside + qx.max(qy).min(0.0)
    }

    /// Signed distance to the body (negative inside).
    pub fn body_distance(&self, p: [f64; 3]) -> f64 {
        let a = self.body_radius;
        let c = self.cylinder_length;
        let rho = self.rim_radius;
        let r = p[1].hypot(p[2]);
        let qx = r - a;
        let qy = (-p[0]).max(p[0] - c);
        // In the quadrant behind the fillet's centre line the nearest boundary point is on the
        // fillet arc (centre (x, r) = (rho, a - rho) in the meridian plane).
        let cyl = if rho > 0.0 && p[0] < rho && r > a - rho {
            (p[0] - rho).hypot(r - (a - rho)) - rho
        } else {
            qx.max(0.0).hypot(qy.max(0.0)) + qx.max(qy).min(0.0)
        };
        if self.hemisphere {
            let sph = norm([p[0] - c, p[1], p[2]]) - a;
            // The union of the cylinder and the front half-ball (the rear half lies inside the
            // cylinder's end region only where x < c, which the cylinder covers).
            cyl.min(if p[0] >= c { sph } else { sph.max(c - p[0]) })
        } else {
            cyl
        }
    }

    /// The point of the helical tube (radius [`SwimmerDomain::tail_radius_at`]) nearest `p`:
    /// radially from the closest centre-line point (`p` itself on the centre line).
    pub fn project_on_helical_tube(&self, p: [f64; 3]) -> [f64; 3] {
        let s = self.closest_on_centre_line(p).0;
        let c = self.helix.point(s);
        let v = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if n == 0.0 {
            return p;
        }
        let rho = self.tail_radius_at(s);
        [c[0] + rho * v[0] / n, c[1] + rho * v[1] / n, c[2] + rho * v[2] / n]
    }

    /// The centre-line parameter `s` of the point of the tail's centre line closest to `p`, and
    /// that distance.
    pub fn closest_on_centre_line(&self, p: [f64; 3]) -> (f64, f64) {
        let h = &self.helix;
        let l = h.length();
        // The centre line has x = -s, so |c(s) - p| >= |s + p_x|: only parameters within the
        // distance d0 of the point at s0 = -p_x can be closer. Coarse search there at 1/48 of a
        // wavelength (at most 0.02), then Newton on g(s) = (c(s) - p) . c'(s) = 0 inside [0, L].
        let d2 = |s: f64| {
            let c = h.point(s);
            (c[0] - p[0]).powi(2) + (c[1] - p[1]).powi(2) + (c[2] - p[2]).powi(2)
        };
        let s0 = (-p[0]).clamp(0.0, l);
        let d0 = d2(s0).sqrt();
        let (lo, hi) = ((-p[0] - d0).max(0.0), (-p[0] + d0).min(l));
        let step = (h.wavelength() / 48.0).min(0.02);
        let n = ((hi - lo) / step).ceil().max(1.0) as usize;
        let mut best = (s0, d0 * d0);
        for k in 0..=n {
            let s = lo + (hi - lo) * k as f64 / n as f64;
            let v = d2(s);
            if v < best.1 {
                best = (s, v);
            }
        }
        let mut s = best.0;
        for _ in 0..20 {
            let e = 1e-6;
            let g = |s: f64| {
                let c = h.point(s);
                let d = h.derivative(s);
                (c[0] - p[0]) * d[0] + (c[1] - p[1]) * d[1] + (c[2] - p[2]) * d[2]
            };
            let gs = g(s);
            let dg = (g((s + e).min(l)) - g((s - e).max(0.0))) / ((s + e).min(l) - (s - e).max(0.0));
            if dg.abs() < 1e-300 {
                break;
            }
            let next = (s - gs / dg).clamp(0.0, l);
            let converged = (next - s).abs() < 1e-13;
            if d2(next) <= d2(s) {
                s = next;
            } else {
                break;
            }
            if converged {
                break;
            }
        }
        (s, d2(s).sqrt())
    }

    /// Signed distance to the tail (negative inside).
    pub fn tail_distance(&self, p: [f64; 3]) -> f64 {
        self.tail_distance_and_parameter(p).0
    }

    /// [`SwimmerDomain::tail_distance`], with the centre-line parameter of the closest point
    /// where the helical tube's distance needed it (`None` for the other forms and far from the
    /// tube, where a lower bound is returned): the mesher's size field reuses it.
    pub fn tail_distance_and_parameter(&self, p: [f64; 3]) -> (f64, Option<f64>) {
        let r = self.filament_radius;
        let l = self.helix.length();
        match self.tail {
            TailShape::Straight => {
                let qx = p[1].hypot(p[2]) - r;
                let qy = p[0].max(-l - p[0]);
                (qx.max(0.0).hypot(qy.max(0.0)) + qx.max(qy).min(0.0), None)
            }
            TailShape::Sheared => {
                let x = p[0].clamp(-l, 0.0);
                let c = self.helix.point(-x);
                let qx = (p[1] - c[1]).hypot(p[2] - c[2]) - r;
                let qy = p[0].max(-l - p[0]);
                (qx.max(0.0).hypot(qy.max(0.0)) + qx.max(qy).min(0.0), None)
            }
            TailShape::Helical => {
                // Far from the tail's enclosing cylinder a lower bound is enough (the sign and the
                // size grading are all that is asked of it there) and saves the curve search.
                let bound = (p[1].hypot(p[2]) - self.helix.amplitude() - r).max(p[0] - 0.1).max(-l - r - 0.1 - p[0]);
                if bound > 0.3 {
                    return (bound, None);
                }
                let (s, d) = self.closest_on_centre_line(p);
                let r = self.tail_radius_at(s);
                // Flat root face in the body's rear plane; beyond the tip the distance is to the
                // tip centre (the hemispherical cap).
                let root = self.helix.point(0.0);
                let t = self.helix.derivative(0.0).normalize();
                let v = [p[0] - root[0], p[1] - root[1], p[2] - root[2]];
                let along_root = -(v[0] * t[0] + v[1] * t[1] + v[2] * t[2]);
                let tube = if s <= 0.0 && along_root > 0.0 {
                    let radial = (norm(v).powi(2) - along_root * along_root).max(0.0).sqrt();
                    (radial - r).max(0.0).hypot(along_root)
                } else {
                    d - r
                };
                (tube, Some(s))
            }
        }
    }

    /// Signed distance of the fluid domain (negative in the fluid): inside the channel, outside
    /// the body and the tail.
    pub fn fluid_distance(&self, p: [f64; 3]) -> f64 {
        self.channel_distance(p).max(-self.body_distance(p)).max(-self.tail_distance(p))
    }

    /// Arc length of the tail's centre line (straight: its length).
    pub fn tail_arc_length(&self) -> f64 {
        match self.tail {
            TailShape::Helical => self.helix.arc_length(),
            TailShape::Straight | TailShape::Sheared => self.helix.length(),
        }
    }

    /// Exact fluid volume: channel minus body minus tail (a tube of radius `r` swept
    /// perpendicularly along a curve of length `S` has volume `pi r^2 S` while its curvature
    /// radius exceeds `r`).
    pub fn fluid_volume(&self) -> f64 {
        std::f64::consts::PI * self.channel_radius.powi(2) * self.channel_length
            - self.body_volume()
            - self.tail_volume()
    }

    /// Exact body volume: cylinder, nose, less the rim fillet's corner.
    pub fn body_volume(&self) -> f64 {
        use std::f64::consts::PI;
        let a = self.body_radius;
        PI * a * a * self.cylinder_length + if self.hemisphere { 2.0 / 3.0 * PI * a.powi(3) } else { 0.0 }
            - self.fillet_corrections().1
    }

    /// Exact tail volume: the tube (`pi r^2 S`) and, for the helical tube, its hemispherical cap.
    pub fn tail_volume(&self) -> f64 {
        use std::f64::consts::PI;
        let r = self.filament_radius;
        PI * r * r * self.tail_arc_length()
            + if self.tail == TailShape::Helical { 2.0 / 3.0 * PI * r.powi(3) } else { 0.0 }
    }

    /// Exact body surface area in contact with the fluid (the tail's root disc excluded).
    pub fn body_area(&self) -> f64 {
        use std::f64::consts::PI;
        let a = self.body_radius;
        let front = if self.hemisphere { 2.0 * PI * a * a } else { PI * a * a };
        2.0 * PI * a * self.cylinder_length + front + PI * a * a - PI * self.filament_radius.powi(2)
            + self.fillet_corrections().0
    }

    /// The rim fillet's change of the body's area (added) and volume (removed). In the meridian
    /// plane the fillet replaces the corner square `[0, rho] x [a - rho, a]` outside the quarter
    /// disc of radius `rho` about `(rho, a - rho)`; by Pappus' theorems
    ///
    /// ```text
    /// dA = 2 pi rho ((a - rho) pi/2 + rho) - pi (a^2 - (a - rho)^2) - 2 pi a rho,
    /// dV = 2 pi (rho^2 (a - rho/2) - pi rho^2/4 (a - rho + 4 rho / (3 pi))).
    /// ```
    pub fn fillet_corrections(&self) -> (f64, f64) {
        use std::f64::consts::PI;
        let (a, rho) = (self.body_radius, self.rim_radius);
        let da = 2.0 * PI * rho * ((a - rho) * PI / 2.0 + rho) - PI * (a * a - (a - rho).powi(2)) - 2.0 * PI * a * rho;
        let dv = 2.0 * PI * (rho * rho * (a - rho / 2.0) - PI * rho * rho / 4.0 * (a - rho + 4.0 * rho / (3.0 * PI)));
        (da, dv)
    }

    /// Exact tail surface area: the tube and its tip (hemispherical cap or flat disc).
    pub fn tail_area(&self) -> f64 {
        use std::f64::consts::PI;
        let r = self.filament_radius;
        let tip = if self.tail == TailShape::Helical { 2.0 * PI * r * r } else { PI * r * r };
        if self.tail == TailShape::Sheared {
            // Lateral area: |dX/dx x dX/dtheta| = r sqrt(1 + (c_perp' . n)^2), by Gauss-Legendre
            // in x and the (spectrally accurate) trapezoidal rule in theta.
            let l = self.helix.length();
            let lateral = crate::quadrature::gauss_legendre(0.0, l, 2000, |s| {
                let d = self.helix.derivative(s);
                let n = 64;
                (0..n)
                    .map(|k| {
                        let t = 2.0 * PI * k as f64 / n as f64;
                        let c = d[1] * t.cos() + d[2] * t.sin();
                        r * (1.0 + c * c).sqrt() * 2.0 * PI / n as f64
                    })
                    .sum::<f64>()
                    / d[0].abs()
            });
            return lateral + tip;
        }
        2.0 * PI * r * self.tail_arc_length() + tip
    }

    /// The smallest curvature radius of the centre line (sampled), which must exceed the
    /// filament radius for the tube to be a valid surface.
    pub fn min_curvature_radius(&self) -> f64 {
        let h = &self.helix;
        let n = 4000;
        let mut min = f64::INFINITY;
        for k in 1..n {
            let s = h.length() * k as f64 / n as f64;
            let e = 1e-5;
            let d1 = h.derivative(s);
            let d2 = {
                let a = h.derivative(s + e);
                let b = h.derivative(s - e);
                [(a[0] - b[0]) / (2.0 * e), (a[1] - b[1]) / (2.0 * e), (a[2] - b[2]) / (2.0 * e)]
            };
            let cross = [d1[1] * d2[2] - d1[2] * d2[1], d1[2] * d2[0] - d1[0] * d2[2], d1[0] * d2[1] - d1[1] * d2[0]];
            let kappa = norm(cross) / d1.norm().powi(3);
            if kappa > 0.0 {
                min = min.min(1.0 / kappa);
            }
        }
        min
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::helix::{Envelope, Handedness};

    /// A thesis swimmer in channel 1 (sharp rear rim), shared with the mesher's tests.
    pub(crate) fn domain(b: f64, lambda: f64, tail: TailShape) -> SwimmerDomain {
        SwimmerDomain {
            channel_radius: 1.8,
            channel_length: 50.0,
            offset: 0.0,
            axial: 0.0,
            body_radius: 0.79,
            cylinder_length: 3.21,
            hemisphere: true,
            rim_radius: 0.0,
            helix: Helix::new(b, lambda, 4.8, Envelope::Gaussian { width: 0.3 }, Handedness::Left, 0.0).unwrap(),
            filament_radius: 0.05,
            root_taper: None,
            tail,
        }
    }

    #[test]
    fn body_distance_at_known_points() {
        let d = domain(0.2, 1.6, TailShape::Helical);
        assert!((d.body_distance([1.0, 1.0, 0.0]) - 0.21).abs() < 1e-12);
        assert!((d.body_distance([4.5, 0.0, 0.0]) - 0.5).abs() < 1e-12);
        assert!((d.body_distance([-0.3, 0.2, 0.0]) - 0.3).abs() < 1e-12);
        assert!(d.body_distance([2.0, 0.0, 0.0]) < 0.0);
        assert!((d.body_distance([3.21 + 0.79, 0.0, 0.0])).abs() < 1e-12);
    }

    #[test]
    fn tail_distance_matches_brute_force_sampling() {
        let d = domain(0.4, 0.8, TailShape::Helical);
        let pts = [[-2.0, 0.3, 0.1], [-4.0, -0.2, 0.45], [-1.3, 0.0, -0.39], [-3.33, 0.1, 0.0]];
        for p in pts {
            let (_, dist) = d.closest_on_centre_line(p);
            let brute = (0..=200_000)
                .map(|k| {
                    let c = d.helix.point(4.8 * k as f64 / 200_000.0);
                    norm([c[0] - p[0], c[1] - p[1], c[2] - p[2]])
                })
                .fold(f64::INFINITY, f64::min);
            assert!(dist <= brute + 1e-9 && brute - dist < 1e-6, "{p:?}: {dist} vs {brute}");
        }
    }

    #[test]
    fn points_on_the_tube_are_at_zero_distance() {
        let d = domain(0.3, 1.2, TailShape::Helical);
        for k in 1..50 {
            let s = 0.2 + 4.4 * k as f64 / 50.0;
            let c = d.helix.point(s);
            let t = d.helix.derivative(s);
            // A unit normal: t x e_x, normalised (t is never parallel to e_x here).
            let n = [0.0, t[2], -t[1]];
            let nn = norm(n);
            let p = [c[0], c[1] + 0.05 * n[1] / nn, c[2] + 0.05 * n[2] / nn];
            assert!(d.tail_distance(p).abs() < 1e-8, "s = {s}: {}", d.tail_distance(p));
        }
    }

    #[test]
    fn fluid_distance_sign() {
        let d = domain(0.2, 1.6, TailShape::Straight);
        assert!(d.fluid_distance([10.0, 0.0, 0.0]) < 0.0); // in front of the swimmer
        assert!(d.fluid_distance([2.0, 0.0, 0.0]) > 0.0); // in the body
        assert!(d.fluid_distance([-2.0, 0.0, 0.0]) > 0.0); // in the straight tail
        assert!(d.fluid_distance([-2.0, 0.2, 0.0]) < 0.0);
        assert!(d.fluid_distance([0.0, 1.9, 0.0]) > 0.0); // beyond the wall
        assert!((d.channel_distance([0.0, 1.8, 0.0])).abs() < 1e-12);
    }

    #[test]
    fn sheared_cylinder_sections_are_discs_on_the_centre_line() {
        let mut d = domain(0.3, 1.2, TailShape::Sheared);
        for k in 1..40 {
            let s = 4.8 * k as f64 / 40.0;
            let c = d.helix.point(s);
            // Any point at distance r in the y-z plane from the centre-line point is on the surface.
            let t = 0.7 * k as f64;
            let p = [c[0], c[1] + 0.05 * t.cos(), c[2] + 0.05 * t.sin()];
            assert!(d.tail_distance(p).abs() < 1e-12, "s = {s}");
            assert!(d.tail_distance([c[0], c[1], c[2]]) < 0.0);
        }
        // Cavalieri: the volume is that of the straight cylinder; with no amplitude, so is the area.
        let straight = domain(0.3, 1.2, TailShape::Straight);
        assert!((d.fluid_volume() - straight.fluid_volume()).abs() < 1e-12);
        assert!(d.tail_area() > straight.tail_area());
        d.helix = Helix::new(0.0, 1.2, 4.8, Envelope::Uniform, Handedness::Left, 0.0).unwrap();
        assert!((d.tail_area() - straight.tail_area()).abs() < 1e-10, "{} vs {}", d.tail_area(), straight.tail_area());
    }

    #[test]
    fn rim_fillet_distance_and_measures() {
        let mut d = domain(0.2, 1.6, TailShape::Straight);
        d.rim_radius = 0.1;
        // On the arc, at 45 degrees: distance 0; the sharp corner is now outside.
        let s = std::f64::consts::FRAC_1_SQRT_2 * 0.1;
        assert!(d.body_distance([0.1 - s, 0.69 + s, 0.0]).abs() < 1e-12);
        assert!((d.body_distance([0.0, 0.79, 0.0]) - (2f64.sqrt() - 1.0) * 0.1).abs() < 1e-12);
        // The fillet's measures against a fine quadrature of the arc (Pappus by hand).
        let (da, dv) = d.fillet_corrections();
        let n = 200_000;
        let (mut arc_area, mut quarter) = (0.0, 0.0);
        for k in 0..n {
            let t = (k as f64 + 0.5) / n as f64 * std::f64::consts::FRAC_PI_2;
            let r = 0.69 + 0.1 * t.sin();
            arc_area += 2.0 * std::f64::consts::PI * r * 0.1 * std::f64::consts::FRAC_PI_2 / n as f64;
            // the quarter disc as thin radial wedges: area element rho drho dt integrated
            quarter += 2.0
                * std::f64::consts::PI
                * (0.69 + 2.0 / 3.0 * 0.1 * t.sin())
                * 0.5
                * 0.01
                * std::f64::consts::FRAC_PI_2
                / n as f64;
        }
        let square = 2.0 * std::f64::consts::PI * 0.74 * 0.01;
        let flat = std::f64::consts::PI * (0.79f64.powi(2) - 0.69f64.powi(2)) + 2.0 * std::f64::consts::PI * 0.79 * 0.1;
        assert!((da - (arc_area - flat)).abs() < 1e-9, "{da} vs {}", arc_area - flat);
        assert!((dv - (square - quarter)).abs() < 1e-9, "{dv} vs {}", square - quarter);
    }

    #[test]
    fn analytic_measures() {
        use std::f64::consts::PI;
        let d = domain(0.2, 1.6, TailShape::Straight);
        let body = PI * 0.79f64.powi(2) * 3.21 + 2.0 / 3.0 * PI * 0.79f64.powi(3);
        let tail = PI * 0.05f64.powi(2) * 4.8;
        assert!((d.fluid_volume() - (PI * 1.8f64.powi(2) * 50.0 - body - tail)).abs() < 1e-9);
        let h = domain(0.4, 0.8, TailShape::Helical);
        assert!(h.tail_arc_length() > 3.0 * 4.8, "D6 arc length {}", h.tail_arc_length());
        // The D6 centre line curves with radius > the filament radius: a valid tube.
        assert!(h.min_curvature_radius() > 0.05, "{}", h.min_curvature_radius());
    }
}
