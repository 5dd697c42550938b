//! Horizons joined by chords (`-chords` on SSDO-B and SSDO-C): the points a horizon search
//! reads along a screen direction, from the pixel on, are the vertices of a polyline, and where
//! it leaves the radius's sphere its rise counts as one more point's.
//!
//! The points sample a surface at fixed screen steps (C: `HORIZON_STEPS` points a side; B: one
//! centroid per band and layer), so a surface seen at a grazing angle, such as the floor below a
//! wall, falls between them: beyond the radius and faded, while its part inside the radius,
//! which blocks most, goes unseen, and each point that crosses onto it draws a band along the
//! crease. Mirrored by `templates/ssdo/chords.wgsl`.

use crate::shading::dot;

/// How far the near end of a chord may lie behind its far end's tangent plane, as the cosine
/// of the chord with that normal, before the chord is dropped (linearly from 0 down to
/// `-CHORD_RAMP`, [`chord_rise`]): a surface that joins the two ends can only be in front of
/// it; behind it, the far end is a surface before the near one with a gap between (a column
/// before a wall), which blocks nothing at the radius.
pub const CHORD_RAMP: f64 = 0.1;

/// One vertex of a horizon's polyline: a point's position from the pixel, its normal (unit, or
/// zero), its kept share (0 to 1; 0: nothing there) and its colour as it shows to the pixel.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Vertex {
    /// Position, from the pixel's view position.
    pub at: [f64; 3],
    /// The surface's normal there (unit, or zero).
    pub normal: [f64; 3],
    /// How much of the point counts (0 to 1).
    pub share: f64,
    /// Its colour as it shows to the pixel (the bounce a rising chord brings).
    pub color: [f64; 3],
}

impl Vertex {
    /// The pixel itself, of normal `n`: each polyline's first vertex.
    pub fn pixel(n: [f64; 3]) -> Vertex {
        Vertex {
            at: [0.0; 3],
            normal: n,
            share: 1.0,
            color: [0.0; 3],
        }
    }
}

/// The rise of the chord from vertex `a` inside the radius `r`'s sphere to `b` outside it,
/// where it leaves the sphere; 0 when it does not cross. The chord's point `x` at `|x| = r`
/// rises `max(n . x / r, 0)` above the pixel's tangent plane (normal `n`), at most as high as
/// `b`'s tangent plane rises anywhere inside the radius ([`plane_rise`]), times how far `a` lies
/// in front of that plane ([`CHORD_RAMP`]) and both ends' shares: every factor is continuous,
/// so no rounding flips a chord in or out.
pub fn chord_rise(a: &Vertex, b: &Vertex, n: [f64; 3], r: f64) -> f64 {
    let (la, lb) = (dot(a.at, a.at), dot(b.at, b.at));
    if b.share <= 0.0 || la >= r * r || lb <= r * r {
        return 0.0;
    }
    let d = [b.at[0] - a.at[0], b.at[1] - a.at[1], b.at[2] - a.at[2]];
    let (dl, ad) = (dot(d, d), dot(a.at, d));
    let s = (-ad + (ad * ad - dl * (la - r * r)).max(0.0).sqrt()) / dl;
    let x = [a.at[0] + s * d[0], a.at[1] + s * d[1], a.at[2] + s * d[2]];
    let rise = (dot(n, x) / r).max(0.0);
    let join = (1.0 - dot(b.normal, d) / (dl.sqrt() * CHORD_RAMP)).clamp(0.0, 1.0);
    rise.min(plane_rise(b, n, r)) * join * a.share * b.share
}

/// The highest `n . x / |x|` of the points `x` of vertex `b`'s tangent plane within radius
/// `r` of the pixel: 1 where the normal's ray meets the plane inside the sphere, else the
/// highest point of the circle the plane cuts from the sphere (a plane at height `h` above the
/// pixel cuts one of radius `sqrt(r^2 - h^2)`), 0 where it cuts none.
pub fn plane_rise(b: &Vertex, n: [f64; 3], r: f64) -> f64 {
    // The pixel's height above the plane, and the cosine between the two normals.
    let h = -dot(b.normal, b.at);
    let c = dot(n, b.normal);
    if h.abs() >= r {
        return 0.0;
    }
    if c < 0.0 && h > 0.0 && h <= -c * r {
        return 1.0;
    }
    let circle = (r * r - h * h).sqrt();
    ((circle * (1.0 - c * c).max(0.0).sqrt() - h * c) / r).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wall (normal +z) at the pixel, a floor (normal +y) one unit below it: the chord from
    /// a wall point inside the radius to a floor point far beyond rises as the floor does
    /// inside the radius, and a vertex behind the far end's plane drops it.
    #[test]
    fn a_chord_to_the_floor_rises_as_the_floor_and_a_gap_drops_it() {
        let n = [0.0, 0.0, 1.0];
        let r = 2.0;
        let floor = |z: f64| Vertex {
            at: [0.0, -1.0, z],
            normal: [0.0, 1.0, 0.0],
            share: 1.0,
            color: [0.5; 3],
        };
        // The floor plane at height 1 rises sqrt(1 - 1/4) inside r = 2.
        let most = (1.0f64 - 0.25).sqrt();
        assert!((plane_rise(&floor(5.0), n, r) - most).abs() < 1e-12);
        let a = Vertex::pixel(n);
        let rise = chord_rise(&a, &floor(5.0), n, r);
        assert!(rise > 0.5 && rise <= most + 1e-12, "{rise}");
        // Inside the sphere, or both ends outside: no crossing.
        assert_eq!(chord_rise(&a, &floor(1.0), n, r), 0.0);
        assert_eq!(chord_rise(&floor(5.0), &floor(6.0), n, r), 0.0);
        // A column face (normal +z) in front of the wall: the pixel lies behind its plane.
        let column = Vertex {
            at: [0.0, 0.0, 3.0],
            normal: [0.0, 0.0, 1.0],
            ..floor(0.0)
        };
        assert_eq!(chord_rise(&a, &column, n, r), 0.0);
        // Shares scale it.
        let half = Vertex {
            share: 0.5,
            ..floor(5.0)
        };
        assert!((chord_rise(&a, &half, n, r) - 0.5 * rise).abs() < 1e-12);
    }
}
