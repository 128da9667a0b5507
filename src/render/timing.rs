//! Per-pass GPU timing from timestamp queries, read back through a ring of buffers so that a
//! frame never waits for the GPU: results arrive a few frames late instead.

use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::Arc;

/// Timing scopes, named as the passes' labels.
pub const SCOPES: [&str; 3] = ["GBufferPass", "LightingPass", "PresentPass"];
const QUERIES: u32 = 2 * SCOPES.len() as u32;
const SLOTS: usize = 4;

/// GPU milliseconds of each pass of one frame.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PassTimes {
    pub gbuffer_ms: f64,
    pub lighting_ms: f64,
    pub present_ms: f64,
}

impl PassTimes {
    pub fn total_ms(&self) -> f64 {
        self.gbuffer_ms + self.lighting_ms + self.present_ms
    }
}

const FREE: u8 = 0;
const ENCODED: u8 = 1;
const MAPPING: u8 = 2;
const MAPPED: u8 = 3;
const FAILED: u8 = 4;

struct Slot {
    buffer: wgpu::Buffer,
    state: Arc<AtomicU8>,
    frame: u64,
}

/// Timestamp queries around the three passes. Create with [`GpuTimer::new`] (None where the
/// device lacks `TIMESTAMP_QUERY`), pass to `Renderer::render`, call [`GpuTimer::after_submit`]
/// after each submit and [`GpuTimer::collect`] whenever results are wanted.
pub struct GpuTimer {
    query_set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    slots: Vec<Slot>,
    period_ns: f64,
    recording: Option<usize>,
    frame: u64,
}

impl GpuTimer {
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue) -> Option<Self> {
        if !device.features().contains(wgpu::Features::TIMESTAMP_QUERY) {
            return None;
        }
        let bytes = u64::from(QUERIES) * 8;
        let query_set = device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("GpuTimer::queries"),
            ty: wgpu::QueryType::Timestamp,
            count: QUERIES,
        });
        let resolve = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("GpuTimer::resolve"),
            size: bytes,
            usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let slots = (0..SLOTS)
            .map(|_| Slot {
                buffer: device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("GpuTimer::readback"),
                    size: bytes,
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                }),
                state: Arc::new(AtomicU8::new(FREE)),
                frame: 0,
            })
            .collect();
        Some(Self {
            query_set,
            resolve,
            slots,
            period_ns: f64::from(queue.get_timestamp_period()),
            recording: None,
            frame: 0,
        })
    }

    /// Starts timing a frame if a readback slot is free; false means this frame goes untimed
    /// (the GPU is more than a few frames behind), which costs nothing.
    pub fn begin_frame(&mut self) -> bool {
        self.recording = self
            .slots
            .iter()
            .position(|s| s.state.load(Ordering::Acquire) == FREE);
        self.recording.is_some()
    }

    pub fn render_writes(&self, scope: u32) -> wgpu::RenderPassTimestampWrites<'_> {
        wgpu::RenderPassTimestampWrites {
            query_set: &self.query_set,
            beginning_of_pass_write_index: Some(2 * scope),
            end_of_pass_write_index: Some(2 * scope + 1),
        }
    }

    pub fn compute_writes(&self, scope: u32) -> wgpu::ComputePassTimestampWrites<'_> {
        wgpu::ComputePassTimestampWrites {
            query_set: &self.query_set,
            beginning_of_pass_write_index: Some(2 * scope),
            end_of_pass_write_index: Some(2 * scope + 1),
        }
    }

    /// Resolves this frame's queries into its readback slot (after the last timed pass).
    pub fn end_frame(&mut self, encoder: &mut wgpu::CommandEncoder) {
        let Some(index) = self.recording.take() else {
            return;
        };
        encoder.resolve_query_set(&self.query_set, 0..QUERIES, &self.resolve, 0);
        let slot = &mut self.slots[index];
        encoder.copy_buffer_to_buffer(&self.resolve, 0, &slot.buffer, 0, None);
        slot.state.store(ENCODED, Ordering::Release);
        slot.frame = self.frame;
        self.frame += 1;
    }

    /// Requests the mapping of every slot resolved in the work just submitted.
    pub fn after_submit(&mut self) {
        for slot in &self.slots {
            if slot.state.load(Ordering::Acquire) == ENCODED {
                slot.state.store(MAPPING, Ordering::Release);
                let state = slot.state.clone();
                slot.buffer
                    .map_async(wgpu::MapMode::Read, .., move |result| {
                        state.store(
                            if result.is_ok() { MAPPED } else { FAILED },
                            Ordering::Release,
                        );
                    });
            }
        }
    }

    /// The frames whose timings have arrived, oldest first; `wait` blocks until every
    /// submitted frame has arrived.
    pub fn collect(&mut self, device: &wgpu::Device, wait: bool) -> Vec<PassTimes> {
        let poll = if wait {
            wgpu::PollType::wait_indefinitely()
        } else {
            wgpu::PollType::Poll
        };
        // A failed poll (device lost) leaves slots mapping; they are reported on a later call.
        let _ = device.poll(poll);
        let mut ready: Vec<(u64, PassTimes)> = Vec::new();
        for slot in &self.slots {
            match slot.state.load(Ordering::Acquire) {
                MAPPED => {
                    let ticks: Vec<u64> = match slot.buffer.slice(..).get_mapped_range() {
                        Ok(view) => bytemuck::cast_slice(&view).to_vec(),
                        Err(_) => Vec::new(),
                    };
                    slot.buffer.unmap();
                    if ticks.len() == QUERIES as usize {
                        let ms = |scope: usize| {
                            ticks[2 * scope + 1].saturating_sub(ticks[2 * scope]) as f64
                                * self.period_ns
                                / 1e6
                        };
                        ready.push((
                            slot.frame,
                            PassTimes {
                                gbuffer_ms: ms(0),
                                lighting_ms: ms(1),
                                present_ms: ms(2),
                            },
                        ));
                    }
                    slot.state.store(FREE, Ordering::Release);
                }
                FAILED => slot.state.store(FREE, Ordering::Release),
                _ => {}
            }
        }
        ready.sort_by_key(|(frame, _)| *frame);
        ready.into_iter().map(|(_, t)| t).collect()
    }
}
