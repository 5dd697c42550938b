//! The summed-area-table family: its knobs, their names, and the constraints on them.

use crate::error::{ParseError, Refusal};
use crate::limits::DeviceLimits;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Smallest tile: below 64 elements a workgroup does too little work to pay for its barriers.
pub const MIN_TILE: u32 = 64;
/// Largest tile the space enumerates: beyond the paper's 2048 (its D3D11 limit), for
/// algorithms whose workgroup memory does not grow with the tile.
pub const MAX_TILE: u32 = 8192;
/// Elements per invocation the space enumerates: the paper uses 2.
pub const PER_INVOCATION: &[u32] = &[2, 4, 8];
/// `LOG_BANKS` values for the GPU Gems 3 padding: 8, 16 and 32 banks.
pub const LOG_BANKS: &[u32] = &[3, 4, 5];
/// Invocations per workgroup of the serial column pass: one column each, 64 columns a group
/// so that adjacent invocations read adjacent texels of a row.
pub const SERIAL_COLUMN_GROUP: u32 = 64;
/// Smallest subgroup size WebGPU allows; the subgroup scan's array is sized for it, so the
/// generated shader does not depend on the device.
pub const MIN_SUBGROUP_SIZE: u32 = 4;
/// Bytes of one table element: a vec4 of 32-bit values in every precision mode.
pub const ELEMENT_BYTES: u32 = 16;
/// Fixed-point scale of the u32 mode: 16 bits, so a box of up to 65,536 texels sums exactly
/// in wrapping u32 arithmetic.
pub const FIXED_SCALE: f32 = 65535.0;
/// Largest box whose sum the u32 mode gives exactly: 65,536 x 65,535 < 2^32.
pub const MAX_EXACT_BOX_TEXELS: u64 = 65536;
/// Offset subtracted in the f32-offset mode: inputs are normalised to [0, 1], so 0.5 centres
/// them and partial sums random-walk around zero instead of growing with the image.
pub const DEFAULT_OFFSET: f32 = 0.5;

/// How one input's texels enter a table: `texel - offset` (f32-offset and u32 modes), then,
/// in the u32 mode, times `scale`, clamped to [0, 1] and quantised to 16 bits (the SAT
/// shaders' `to_elem`, which [`Encoding::quantise`] mirrors operation for operation). A
/// consumer undoes it: in the u32 mode, a box sum `S` of `n` texels minus `n` times the
/// quantised zero ([`Encoding::zero_point`]) is an exact integer whose product with
/// [`Encoding::step`] is the sum of the texels' values; in the f32 modes the sum plus `n`
/// times the offset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Encoding {
    /// Subtracted per channel.
    pub offset: [f32; 4],
    /// Multiplied per channel after the offset (u32 mode only).
    pub scale: [f32; 4],
}

impl Encoding {
    /// The default of a precision mode: f32-offset subtracts [`DEFAULT_OFFSET`]; u32 takes
    /// inputs in [0, 1] as they are.
    pub fn default_for(precision: Precision) -> Self {
        let offset = match precision {
            Precision::F32Offset => DEFAULT_OFFSET,
            _ => 0.0,
        };
        Encoding {
            offset: [offset; 4],
            scale: [1.0; 4],
        }
    }

    /// The u32 encoding of values in `[lo, hi]` per channel, with 0 (what a consumer writes
    /// for "nothing here") landing on a whole step, so that zeros cancel exactly. `lo <= 0 <=
    /// hi`; a channel with `lo < 0` spends 32767 steps on each side of zero.
    pub fn for_range(lo: [f32; 4], hi: [f32; 4]) -> Self {
        let mut e = Encoding {
            offset: [0.0; 4],
            scale: [1.0; 4],
        };
        for c in 0..4 {
            let (lo, hi) = (lo[c].min(0.0), hi[c].max(0.0));
            if lo < 0.0 {
                let half = (-lo).max(hi).max(f32::MIN_POSITIVE);
                e.offset[c] = -half;
                e.scale[c] = 32767.0 / (FIXED_SCALE * half);
            } else {
                e.scale[c] = 1.0 / hi.max(f32::MIN_POSITIVE);
            }
        }
        e
    }

    /// The u32 mode's stored value of `v` in channel `c`, in the shader's f32 arithmetic.
    pub fn quantise(&self, v: f32, c: usize) -> u32 {
        (((v - self.offset[c]) * self.scale[c]).clamp(0.0, 1.0) * FIXED_SCALE).round_ties_even()
            as u32
    }

    /// The stored value of 0 in channel `c`.
    pub fn zero_point(&self, c: usize) -> u32 {
        self.quantise(0.0, c)
    }

    /// The value of one quantisation step in channel `c`.
    pub fn step(&self, c: usize) -> f32 {
        1.0 / (FIXED_SCALE * self.scale[c])
    }
}

/// How a workgroup scans one tile of a line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ScanAlgorithm {
    /// The paper's work-efficient Blelloch up-sweep/down-sweep over the whole tile in workgroup memory.
    Blelloch,
    /// Each invocation scans its elements serially in registers; a Blelloch tree scans the
    /// per-invocation totals only (workgroup memory does not grow with elements per invocation).
    Raking,
    /// Serial per invocation, then subgroup exclusive adds, then one scan of the subgroup totals.
    Subgroup,
    /// No tree: each invocation walks a whole line, `per_invocation` elements a step; a
    /// workgroup takes `tile / per_invocation` lines. No barriers at all.
    Serial,
}

/// Bank-conflict padding of workgroup-memory indices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum BankPadding {
    /// No padding.
    None,
    /// GPU Gems 3 ch. 39: `i + (i >> LOG_BANKS) + (i >> 2*LOG_BANKS)` (the operator order the
    /// paper's code got wrong).
    Gems {
        /// log2 of the number of memory banks.
        log_banks: u32,
    },
}

/// Which textures one dispatch scans.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InputSet {
    /// One vec4 texture.
    One,
    /// Two vec4 textures at once (normal+depth and colour, as the paper does).
    Two,
}

/// Number format of the table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Precision {
    /// Plain f32 sums.
    F32,
    /// f32 sums of `value - offset`: keeps corner values small, so box sums lose fewer bits.
    F32Offset,
    /// 16-bit fixed point summed in wrapping u32: box sums exact for boxes up to 65,536 texels.
    FixedU32,
}

/// How the column pass runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ColumnPass {
    /// The row kernel again, one workgroup per column (the paper's scheme).
    Tree,
    /// One invocation per column walking down it; adjacent invocations read adjacent texels.
    Serial,
}

/// Where the table lives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Storage {
    /// A storage buffer, one plane per input; the column pass works in place. Bounded by
    /// `max_storage_buffer_binding_size` (128 MiB on lavapipe: 2048x4096 texels).
    Buffer,
    /// A 2D array texture, one layer per input (rows write an intermediate texture that the
    /// columns read); bounded only by the texture size limit.
    Texture,
}

/// One summed-area-table variant: every structural knob of its row and column passes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct SatVariant {
    /// Elements one workgroup scans at a time; lines longer than a tile carry a running sum.
    pub tile: u32,
    /// Elements each invocation loads and scans.
    pub per_invocation: u32,
    /// The tile scan.
    pub scan: ScanAlgorithm,
    /// Workgroup-memory padding of the tree part of the scan.
    pub padding: BankPadding,
    /// One or two input textures.
    pub inputs: InputSet,
    /// Number format.
    pub precision: Precision,
    /// Column strategy.
    pub columns: ColumnPass,
    /// Buffer or texture output.
    pub storage: Storage,
    /// Every line fits one tile: the tree scans run once per line, with no running sum
    /// carried between tiles and no barrier for it (lines longer than the tile are refused).
    #[serde(default)]
    pub single_tile: bool,
}

impl Default for SatVariant {
    /// The default: fits the WebGPU default limits (32 invocations, no workgroup memory) and
    /// was the fastest scheme on lavapipe at 1920x1080 in `cargo xtask bench` (barrier-free
    /// serial rows and columns; on wide GPUs the tree and subgroup scans expose more parallelism).
    fn default() -> Self {
        SatVariant {
            tile: 64,
            per_invocation: 2,
            scan: ScanAlgorithm::Serial,
            padding: BankPadding::None,
            inputs: InputSet::One,
            precision: Precision::F32Offset,
            columns: ColumnPass::Serial,
            storage: Storage::Buffer,
            single_tile: false,
        }
    }
}

impl ScanAlgorithm {
    /// Every scan, in name order.
    pub const ALL: [ScanAlgorithm; 4] = [
        ScanAlgorithm::Blelloch,
        ScanAlgorithm::Raking,
        ScanAlgorithm::Subgroup,
        ScanAlgorithm::Serial,
    ];

    /// The word used in variant names and templates.
    pub fn token(self) -> &'static str {
        match self {
            ScanAlgorithm::Blelloch => "blelloch",
            ScanAlgorithm::Raking => "raking",
            ScanAlgorithm::Subgroup => "subgroup",
            ScanAlgorithm::Serial => "serial",
        }
    }
}

impl Precision {
    /// Every precision mode, in name order.
    pub const ALL: [Precision; 3] = [Precision::F32, Precision::F32Offset, Precision::FixedU32];

    /// The word used in variant names and templates.
    pub fn token(self) -> &'static str {
        match self {
            Precision::F32 => "f32",
            Precision::F32Offset => "f32off",
            Precision::FixedU32 => "u32fix",
        }
    }
}

impl Storage {
    /// The word used in names: `buf` or `tex`.
    pub fn token(self) -> &'static str {
        match self {
            Storage::Buffer => "buf",
            Storage::Texture => "tex",
        }
    }
}

impl InputSet {
    /// Number of textures.
    pub fn count(self) -> u32 {
        match self {
            InputSet::One => 1,
            InputSet::Two => 2,
        }
    }
}

impl BankPadding {
    /// The padded index of `i`.
    pub fn pad(self, i: u32) -> u32 {
        match self {
            BankPadding::None => i,
            BankPadding::Gems { log_banks } => i + (i >> log_banks) + (i >> (2 * log_banks)),
        }
    }

    /// log2 of the bank count, 0 when unpadded (the template's switch).
    pub fn log_banks(self) -> u32 {
        match self {
            BankPadding::None => 0,
            BankPadding::Gems { log_banks } => log_banks,
        }
    }
}

impl SatVariant {
    /// Invocations per workgroup of the tile scan.
    pub fn workgroup_size(&self) -> u32 {
        self.tile / self.per_invocation.max(1)
    }

    /// Entries of the tree the workgroup scans in shared memory (before padding), per input.
    pub fn tree_len(&self) -> u32 {
        match self.scan {
            ScanAlgorithm::Blelloch => self.tile,
            ScanAlgorithm::Raking => self.workgroup_size(),
            ScanAlgorithm::Subgroup | ScanAlgorithm::Serial => 0,
        }
    }

    /// Workgroup-array length per input, including padding.
    pub fn shared_len(&self) -> u32 {
        match self.scan {
            // One slot per subgroup, sized for the smallest subgroup WebGPU allows.
            ScanAlgorithm::Subgroup => self.workgroup_size().div_ceil(MIN_SUBGROUP_SIZE),
            // WGSL has no zero-length arrays; the serial scan leaves its one slot unused.
            ScanAlgorithm::Serial => 1,
            _ => {
                let n = self.tree_len();
                self.padding.pad(n - 1) + 1
            }
        }
    }

    /// Workgroup memory of the tile-scan pass, in bytes: the arrays, the running sum and the
    /// tile total, per input.
    pub fn workgroup_bytes(&self) -> u32 {
        (self.shared_len() + 2) * ELEMENT_BYTES * self.inputs.count()
    }

    /// Structural constraints that hold on every device.
    pub fn check_structure(&self) -> Result<(), Refusal> {
        if !self.tile.is_power_of_two() || !(MIN_TILE..=MAX_TILE).contains(&self.tile) {
            return Err(Refusal::new(
                "tile",
                self.tile,
                format!("a power of two in {MIN_TILE}..={MAX_TILE}"),
            ));
        }
        if !PER_INVOCATION.contains(&self.per_invocation) {
            return Err(Refusal::new(
                "per_invocation",
                self.per_invocation,
                "one of 2, 4, 8",
            ));
        }
        if let BankPadding::Gems { log_banks } = self.padding {
            if !LOG_BANKS.contains(&log_banks) {
                return Err(Refusal::new("log_banks", log_banks, "one of 3, 4, 5"));
            }
            if matches!(self.scan, ScanAlgorithm::Subgroup | ScanAlgorithm::Serial) {
                return Err(Refusal::new(
                    "padding",
                    self.padding_token(),
                    "nopad with the subgroup and serial scans (they have no shared-memory tree to pad)",
                ));
            }
            // The padding adds i >> LOG_BANKS: zero for every index of a tree no longer than
            // 2^LOG_BANKS, so such a variant is its nopad twin under another name.
            let n = self.tree_len();
            if n <= 1 << log_banks {
                return Err(Refusal::new(
                    "padding",
                    self.padding_token(),
                    format!(
                        "nopad for a tree of {n} entries (tile / per_invocation for raking): \
                         with 2^{log_banks} banks no index of it moves, so it is the nopad shader"
                    ),
                ));
            }
        }
        if self.single_tile && self.scan == ScanAlgorithm::Serial {
            return Err(Refusal::new(
                "single_tile",
                "1tile",
                "a tree or subgroup scan (the serial scan walks whole lines and has no tiles)",
            ));
        }
        if self.scan == ScanAlgorithm::Serial && self.columns == ColumnPass::Tree {
            return Err(Refusal::new(
                "columns",
                "coltree",
                "colserial with the serial scan (a serial tree column pass is the serial column pass)",
            ));
        }
        Ok(())
    }

    /// Every constraint: structure, then the device's limits.
    pub fn check(&self, limits: &DeviceLimits) -> Result<(), Refusal> {
        self.check_structure()?;
        let wg = self.workgroup_size();
        let max_wg = limits
            .max_invocations_per_workgroup
            .min(limits.max_workgroup_size_x);
        if wg > max_wg {
            return Err(Refusal::new(
                "tile / per_invocation",
                format!("{} / {} = {wg} invocations", self.tile, self.per_invocation),
                format!(
                    "at most {max_wg} invocations per workgroup on {}",
                    limits.source
                ),
            ));
        }
        if self.scan == ScanAlgorithm::Subgroup && !limits.subgroups {
            return Err(Refusal::new(
                "scan",
                "subgroup",
                format!(
                    "a device with subgroup operations; {} has none",
                    limits.source
                ),
            ));
        }
        let bytes = self.workgroup_bytes();
        if bytes > limits.max_workgroup_storage_bytes {
            return Err(Refusal::new(
                "workgroup memory",
                format!("{bytes} bytes"),
                format!(
                    "at most {} bytes on {}",
                    limits.max_workgroup_storage_bytes, limits.source
                ),
            ));
        }
        Ok(())
    }

    fn padding_token(&self) -> String {
        match self.padding {
            BankPadding::None => "nopad".into(),
            BankPadding::Gems { log_banks } => format!("gems{log_banks}"),
        }
    }

    /// Longest line (row, and column with the tree column pass) the variant scans: `tile` for
    /// a single-tile variant, unbounded otherwise.
    pub fn max_line(&self) -> Option<u32> {
        self.single_tile.then_some(self.tile)
    }

    /// The stable name: `sat-t{tile}-e{per}-{scan}-{pad}-x{inputs}-{precision}-col{columns}-{buf|tex}`,
    /// then `-1tile` for a single-tile variant.
    pub fn name(&self) -> String {
        let (scan, precision) = (self.scan.token(), self.precision.token());
        let columns = match self.columns {
            ColumnPass::Tree => "coltree",
            ColumnPass::Serial => "colserial",
        };
        let storage = self.storage.token();
        format!(
            "sat-t{}-e{}-{scan}-{}-x{}-{precision}-{columns}-{storage}{}",
            self.tile,
            self.per_invocation,
            self.padding_token(),
            self.inputs.count(),
            if self.single_tile { "-1tile" } else { "" }
        )
    }

    /// Parses a name written by [`SatVariant::name`]. Parsing checks only the form; call
    /// [`SatVariant::check`] for the limits.
    pub fn parse(name: &str) -> Result<Self, ParseError> {
        const FORM: &str = "expected sat-t<TILE>-e<2|4|8>-<blelloch|raking|subgroup|serial>-\
            <nopad|gems3|gems4|gems5>-<x1|x2>-<f32|f32off|u32fix>-<coltree|colserial>-<buf|tex>\
            [-1tile], e.g. sat-t64-e2-serial-nopad-x1-f32off-colserial-buf";
        let err = |reason: String| ParseError {
            name: name.into(),
            reason,
        };
        let parts: Vec<&str> = name.split('-').collect();
        let single_tile = parts.len() == 10 && parts[9] == "1tile";
        if !(parts.len() == 9 || single_tile) || parts[0] != "sat" {
            return Err(err(FORM.into()));
        }
        let number = |part: &str, prefix: &str, knob: &str| -> Result<u32, ParseError> {
            part.strip_prefix(prefix)
                .and_then(|n| n.parse().ok())
                .ok_or_else(|| err(format!("bad {knob} `{part}`; {FORM}")))
        };
        let tile = number(parts[1], "t", "tile")?;
        let per_invocation = number(parts[2], "e", "elements per invocation")?;
        let scan = ScanAlgorithm::ALL
            .into_iter()
            .find(|s| s.token() == parts[3])
            .ok_or_else(|| err(format!("bad scan `{}`; {FORM}", parts[3])))?;
        let padding = match parts[4] {
            "nopad" => BankPadding::None,
            other => BankPadding::Gems {
                log_banks: number(other, "gems", "padding")?,
            },
        };
        let inputs = match parts[5] {
            "x1" => InputSet::One,
            "x2" => InputSet::Two,
            other => return Err(err(format!("bad inputs `{other}`; {FORM}"))),
        };
        let precision = Precision::ALL
            .into_iter()
            .find(|p| p.token() == parts[6])
            .ok_or_else(|| err(format!("bad precision `{}`; {FORM}", parts[6])))?;
        let columns = match parts[7] {
            "coltree" => ColumnPass::Tree,
            "colserial" => ColumnPass::Serial,
            other => return Err(err(format!("bad column pass `{other}`; {FORM}"))),
        };
        let storage = match parts[8] {
            "buf" => Storage::Buffer,
            "tex" => Storage::Texture,
            other => return Err(err(format!("bad storage `{other}`; {FORM}"))),
        };
        Ok(SatVariant {
            tile,
            per_invocation,
            scan,
            padding,
            inputs,
            precision,
            columns,
            storage,
            single_tile,
        })
    }
}

impl fmt::Display for SatVariant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_padding_that_moves_no_index_is_refused_and_left_out_of_the_space() {
        let raking = SatVariant {
            tile: 64,
            per_invocation: 8,
            scan: ScanAlgorithm::Raking,
            padding: BankPadding::Gems { log_banks: 3 },
            columns: ColumnPass::Tree,
            ..SatVariant::default()
        };
        // 8 entries, 8 banks: no index moves.
        let r = raking.check_structure().unwrap_err().to_string();
        assert!(r.contains("gems3") && r.contains("8 entries"), "{r}");
        // 32 entries: gems3 moves indices 8.. and is a shader of its own.
        let wider = SatVariant {
            per_invocation: 2,
            ..raking
        };
        assert!(wider.check_structure().is_ok());
        let space = crate::space::sat_space();
        assert!(!space.contains(&raking) && space.contains(&wider));
        assert!(space.iter().all(|v| v.check_structure().is_ok()));
    }

    #[test]
    fn a_range_encoding_decodes_box_sums_to_within_half_a_step_per_texel() {
        let e = Encoding::for_range([-40.0, -22.5, 0.0, 0.0], [40.0, 22.5, 0.0, 50.0]);
        for c in 0..4 {
            // Zero is a whole step: members' steps minus the zeros cancel exactly.
            let zero = e.zero_point(c);
            assert_eq!(e.quantise(0.0, c), zero);
            assert!(zero == 0 || zero == 32767, "{c}: {zero}");
        }
        let values = [-39.9f32, -12.25, 0.0, 0.001, 7.5, 39.99];
        for c in [0usize, 3] {
            let vals: Vec<f32> = values
                .iter()
                .map(|v| if c == 3 { v.abs() } else { *v })
                .collect();
            let steps: i64 = vals
                .iter()
                .map(|&v| e.quantise(v, c) as i64 - e.zero_point(c) as i64)
                .sum();
            let got = steps as f64 * e.step(c) as f64;
            let want: f64 = vals.iter().map(|&v| v as f64).sum();
            let bound = 0.5 * e.step(c) as f64 * vals.len() as f64 + 1e-9;
            assert!((got - want).abs() <= bound, "{c}: {got} vs {want}");
        }
        // Out of range clamps to the ends.
        assert_eq!(e.quantise(1e9, 3), FIXED_SCALE as u32);
        assert_eq!(e.quantise(-1e9, 0), 0);
        let unit = Encoding::default_for(Precision::FixedU32);
        assert_eq!(unit.quantise(1.0, 0), 65535);
        assert_eq!(unit.zero_point(2), 0);
    }

    #[test]
    fn names_round_trip() {
        for v in crate::space::sat_space() {
            assert_eq!(SatVariant::parse(&v.name()).unwrap(), v);
        }
    }

    #[test]
    fn gems_padding_is_the_intended_operator_order() {
        let p = BankPadding::Gems { log_banks: 4 };
        // (n >> 4) + (n >> 8), not n >> (4 + n) >> 8 as in the paper's code.
        assert_eq!(p.pad(0), 0);
        assert_eq!(p.pad(16), 17);
        assert_eq!(p.pad(256), 256 + 16 + 1);
        assert_eq!(p.pad(2047), 2047 + 127 + 7);
    }

    #[test]
    fn refusals_name_knob_value_and_limit() {
        let v = SatVariant {
            tile: 1000,
            ..Default::default()
        };
        let r = v.check(&DeviceLimits::lavapipe()).unwrap_err();
        assert_eq!(r.knob, "tile");
        assert_eq!(r.value, "1000");
        assert!(r.limit.contains("power of two"), "{r}");

        let v = SatVariant {
            tile: 2048,
            per_invocation: 2,
            ..Default::default()
        };
        let r = v.check(&DeviceLimits::webgpu()).unwrap_err();
        assert!(r.to_string().contains("1024 invocations"), "{r}");
        assert!(r.to_string().contains("at most 256"), "{r}");

        let v = SatVariant {
            tile: 2048,
            per_invocation: 2,
            scan: ScanAlgorithm::Blelloch,
            padding: BankPadding::Gems { log_banks: 4 },
            ..Default::default()
        };
        let r = v.check(&DeviceLimits::lavapipe()).unwrap_err();
        assert_eq!(r.knob, "workgroup memory", "{r}");
    }

    #[test]
    fn bad_names_say_what_is_accepted() {
        let e = SatVariant::parse("sat-t1024-e4-quick-nopad-x1-f32-coltree-buf").unwrap_err();
        assert!(e.reason.contains("bad scan `quick`"), "{e}");
        assert!(e.reason.contains("blelloch|raking|subgroup|serial"), "{e}");
        assert!(SatVariant::parse("nonsense").is_err());
    }
}
