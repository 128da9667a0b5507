//! The sizes of a frame's culling structures: the coarse grid light binning fills (and the
//! cluster pass reads), and the froxels of the cluster grid.

use crate::render::constants::{CLUSTER_SLICES, CLUSTER_TILE, LIGHTS_PER_ROUND};

/// Side of a coarse tile in pixels, unless the masks would not fit one storage binding; then
/// it doubles until they do (see [`BinningGrid::new`]). Unreal's light grid and HDRP
/// pre-cull on 64-pixel tiles too.
pub const COARSE_SIZE: u32 = 64;

/// The coarse grid and the layout of its masks for one size and light count: per coarse
/// tile, `summary_words` (a bit per round of `LIGHTS_PER_ROUND` lights) then `mask_words` (a
/// bit per light).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BinningGrid {
    pub coarse_size: u32,
    pub tiles_x: u32,
    pub tiles_y: u32,
    pub summary_words: u32,
    pub mask_words: u32,
}

impl BinningGrid {
    /// The grid for `width` x `height` and `lights`: 64-pixel coarse tiles, or larger ones
    /// where the masks would pass `limit` bytes (one storage binding). A single coarse tile
    /// needs only a bit a light, far less than the lights' own 64 bytes, so a grid always
    /// exists for lights that fit the device.
    pub fn new(width: u32, height: u32, lights: u32, limit: u64) -> Self {
        let summary_words = lights.div_ceil(32 * LIGHTS_PER_ROUND);
        let mask_words = lights.div_ceil(32);
        let mut coarse_size = COARSE_SIZE;
        loop {
            let grid = Self {
                coarse_size,
                tiles_x: width.div_ceil(coarse_size),
                tiles_y: height.div_ceil(coarse_size),
                summary_words,
                mask_words,
            };
            if grid.bytes() <= limit || (grid.tiles_x == 1 && grid.tiles_y == 1) {
                return grid;
            }
            coarse_size *= 2;
        }
    }

    pub fn coarse_tiles(&self) -> u64 {
        u64::from(self.tiles_x) * u64::from(self.tiles_y)
    }

    /// Bytes of masks the binning pass clears and fills each frame.
    pub fn bytes(&self) -> u64 {
        self.coarse_tiles() * u64::from(self.summary_words + self.mask_words) * 4
    }
}

/// Froxels of a `width` x `height` frame: `CLUSTER_TILE`-pixel tiles by `CLUSTER_SLICES`.
pub fn froxels(width: u32, height: u32) -> u64 {
    u64::from(width.div_ceil(CLUSTER_TILE))
        * u64::from(height.div_ceil(CLUSTER_TILE))
        * u64::from(CLUSTER_SLICES)
}

/// The size a mask buffer grows to for `bytes`: half as much again, in whole words (a
/// storage binding's size is a multiple of 4), within `limit`.
pub(crate) fn grown_size(bytes: u64, limit: u64) -> u64 {
    (bytes + bytes / 2).next_multiple_of(4).min(limit & !3)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coarse_tiles_grow_until_the_masks_fit() {
        let grid = BinningGrid::new(1280, 720, 65536, 128 << 20);
        assert_eq!((grid.coarse_size, grid.tiles_x, grid.tiles_y), (64, 20, 12));
        assert_eq!((grid.summary_words, grid.mask_words), (2, 2048));
        assert_eq!(grid.bytes(), 240 * 2050 * 4);
        let small = BinningGrid::new(1280, 720, 65536, 1 << 20);
        // 64-pixel tiles would need 1.9 MiB; 128-pixel ones need 492 KiB.
        assert_eq!(small.coarse_size, 128);
        assert!(small.bytes() <= 1 << 20);
        let none = BinningGrid::new(640, 360, 0, 1 << 20);
        assert_eq!(none.bytes(), 0);
    }

    #[test]
    fn the_mask_buffer_grows_in_whole_words() {
        // 135 words: half again is 202.5 words, bound as 203.
        assert_eq!(grown_size(540, 1 << 20), 812);
        assert_eq!(grown_size(1 << 20, 1 << 20), 1 << 20);
        assert_eq!(grown_size(1000, 1203), 1200);
    }
}
