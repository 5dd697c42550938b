//! The window of a frame that holds geometry: the passes of SSDO-B and SSDO-C skip the sky
//! around it (see `params.region` in the templates' `ssdo/common.wgsl`).

use crate::image_pass::mip_size;
use crate::settings::SsdoParams;
use serde::{Deserialize, Serialize};

/// A pixel rectangle `[x0, x1) x [y0, y1)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Region {
    /// First column.
    pub x0: u32,
    /// First row.
    pub y0: u32,
    /// One past the last column.
    pub x1: u32,
    /// One past the last row.
    pub y1: u32,
}

impl Region {
    /// The whole `width x height` frame.
    pub fn full(width: u32, height: u32) -> Self {
        Region {
            x0: 0,
            y0: 0,
            x1: width,
            y1: height,
        }
    }

    /// The region a frame's uniforms name (`params.region`), clipped to the frame; one that
    /// is empty after clipping (the default's zero size included) is the whole frame. The
    /// passes write this back into the uniforms, so the WGSL `region()` sees it as is.
    pub fn of_params(p: &SsdoParams) -> Self {
        let [x0, y0, x1, y1] = p.region;
        let r = Region {
            x0: x0.min(p.width),
            y0: y0.min(p.height),
            x1: x1.min(p.width),
            y1: y1.min(p.height),
        };
        if r.is_empty() {
            Region::full(p.width, p.height)
        } else {
            r
        }
    }

    /// `p` with its region normalised by [`Region::of_params`].
    pub fn normalise(p: &SsdoParams) -> SsdoParams {
        SsdoParams {
            region: Region::of_params(p).to_uniform(),
            ..*p
        }
    }

    /// As `params.region`.
    pub fn to_uniform(self) -> [u32; 4] {
        [self.x0, self.y0, self.x1, self.y1]
    }

    /// Width in pixels (0 when empty).
    pub fn width(&self) -> u32 {
        self.x1.saturating_sub(self.x0)
    }

    /// Height in pixels (0 when empty).
    pub fn height(&self) -> u32 {
        self.y1.saturating_sub(self.y0)
    }

    /// Pixels inside.
    pub fn area(&self) -> u64 {
        self.width() as u64 * self.height() as u64
    }

    /// Whether it covers no pixel.
    pub fn is_empty(&self) -> bool {
        self.area() == 0
    }

    /// The texels of mip `mip` of a `width x height` frame that hold any of its pixels, grown
    /// by `margin` texels and clipped to the mip: the WGSL `mip_region(margin)` of a non-empty
    /// region. Never empty (an empty region keeps one texel).
    pub fn at_mip(&self, width: u32, height: u32, mip: u32, margin: u32) -> Region {
        let (mw, mh) = mip_size(width, height, mip);
        let step = (1u32 << mip) - 1;
        let lo = |v: u32, n: u32| (v >> mip).min(n - 1);
        let hi = |v: u32| v.saturating_add(step) >> mip;
        let (x0, y0) = (lo(self.x0, mw), lo(self.y0, mh));
        let (x1, y1) = (
            hi(self.x1).max(x0 + 1).min(mw),
            hi(self.y1).max(y0 + 1).min(mh),
        );
        Region {
            x0: x0.saturating_sub(margin),
            y0: y0.saturating_sub(margin),
            x1: (x1 + margin).min(mw),
            y1: (y1 + margin).min(mh),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mip_windows_cover_every_pixel_and_a_zero_size_is_the_frame() {
        let r = Region {
            x0: 5,
            y0: 3,
            x1: 17,
            y1: 9,
        };
        assert_eq!(
            r.at_mip(64, 32, 2, 0),
            Region {
                x0: 1,
                y0: 0,
                x1: 5,
                y1: 3
            }
        );
        assert_eq!(
            r.at_mip(64, 32, 2, 1),
            Region {
                x0: 0,
                y0: 0,
                x1: 6,
                y1: 4
            }
        );
        // Every pixel of the region lies in a texel of its window.
        for mip in 0..3 {
            let w = r.at_mip(64, 32, mip, 0);
            for y in r.y0..r.y1 {
                for x in r.x0..r.x1 {
                    assert!(
                        (w.x0..w.x1).contains(&(x >> mip)) && (w.y0..w.y1).contains(&(y >> mip))
                    );
                }
            }
        }
        let mut p = SsdoParams {
            width: 40,
            height: 20,
            ..Default::default()
        };
        assert_eq!(Region::of_params(&p), Region::full(40, 20));
        p.region = [2, 3, 100, 10];
        assert_eq!(Region::of_params(&p).x1, 40);
        p.region = [30, 3, 10, 10];
        assert_eq!(Region::of_params(&p), Region::full(40, 20));
        // An empty region still has a one-texel window.
        let empty = Region {
            x0: 8,
            y0: 8,
            x1: 8,
            y1: 8,
        };
        assert_eq!(empty.at_mip(16, 16, 1, 0).area(), 1);
    }
}
