//! Measuring and tuning: image metrics against the ground truth (RMSE, FLIP, SSIM) and the
//! seeded search that fits the methods' numeric settings.

pub mod fit;
pub mod metrics;
