//! Parsers of command-line values: sizes, vectors, SAT variant names.

use crate::failure::Failure;
use glam::Vec3;
use ssdo_core::Variant;

/// Parses a SAT variant name for `ssdo sat --variant`.
pub fn parse_variant(name: &str) -> Result<ssdo_core::SatVariant, Failure> {
    match Variant::parse(name).map_err(Failure::input)? {
        Variant::Sat(v) => Ok(v),
        other => Err(Failure::input(format!(
            "`{name}` is an {} variant; `ssdo sat` takes a `sat-` variant (see `ssdo variants`)",
            other.method()
        ))),
    }
}

/// Parses `WIDTHxHEIGHT`.
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("size `{s}` must be WIDTHxHEIGHT, e.g. 1920x1080"))?;
    let n = |t: &str| match t.trim().parse::<u32>() {
        Ok(0) => Err(format!("size `{s}`: width and height must be at least 1")),
        Ok(v) => Ok(v),
        Err(_) => Err(format!("size `{s}`: `{t}` is not a whole number")),
    };
    Ok((n(w)?, n(h)?))
}

/// Parses `x,y,z` into a finite vector.
pub fn parse_vec3(s: &str) -> Result<Vec3, String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|t| {
            t.trim()
                .parse::<f32>()
                .map_err(|_| format!("`{t}` in `{s}` is not a number"))
        })
        .collect::<Result<_, _>>()?;
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok(Vec3::new(x, y, z)),
        [_, _, _] => Err(format!("`{s}` has a non-finite component")),
        _ => Err(format!(
            "`{s}` must be three comma-separated numbers, e.g. 0.5,1,0.3"
        )),
    }
}
