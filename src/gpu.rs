//! Headless GPU context: adapter choice, device creation and capture of wgpu validation errors.

use std::sync::{Arc, Mutex};

use crate::error::{Error, Result};

/// Everything needed to talk to one GPU: instance, adapter, device, queue and an error log.
///
/// The renderer itself only borrows a `Device` and a `Queue`; this type is the convenient way for
/// binaries and tests to get them.
pub struct GpuContext {
    pub instance: wgpu::Instance,
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub errors: ErrorLog,
}

/// Validation errors reported by wgpu outside any error scope, kept until taken.
///
/// wgpu's default handler panics; a renderer embedded in a program must turn errors into values.
#[derive(Clone, Default)]
pub struct ErrorLog(Arc<Mutex<Vec<String>>>);

impl ErrorLog {
    /// Routes the device's uncaptured errors into this log.
    pub fn attach(&self, device: &wgpu::Device) {
        let log = self.0.clone();
        device.on_uncaptured_error(Arc::new(move |error: wgpu::Error| {
            // The description carries the whole cause chain; Display gives only its kind.
            let text = match error {
                wgpu::Error::Validation { description, .. }
                | wgpu::Error::Internal { description, .. } => description,
                other => other.to_string(),
            };
            log.lock().unwrap_or_else(|e| e.into_inner()).push(text);
        }));
    }

    /// Removes and returns the errors seen so far.
    pub fn take(&self) -> Vec<String> {
        std::mem::take(&mut *self.0.lock().unwrap_or_else(|e| e.into_inner()))
    }
}

impl GpuContext {
    /// A context with no window: picks an adapter (honouring `WGPU_BACKEND`, `WGPU_ADAPTER_NAME`
    /// and `WGPU_POWER_PREF`) and creates a device.
    pub fn new_headless() -> Result<Self> {
        let instance = wgpu::Instance::new(instance_descriptor());
        pollster::block_on(Self::from_instance(instance, None))
    }

    /// A context on `instance` whose adapter can present to `surface`, if one is given.
    pub async fn from_instance(
        instance: wgpu::Instance,
        surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Self> {
        let adapter = select_adapter(&instance, surface).await?;
        let (device, queue) = request_device(&adapter).await?;
        let errors = ErrorLog::default();
        errors.attach(&device);
        Ok(Self {
            instance,
            adapter,
            device,
            queue,
            errors,
        })
    }

    /// "name (backend, device type)", e.g. `llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan, Cpu)`.
    pub fn adapter_summary(&self) -> String {
        let info = self.adapter.get_info();
        format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type)
    }

    /// Whether GPU timestamps can be written at pass boundaries.
    pub fn has_timestamps(&self) -> bool {
        self.device
            .features()
            .contains(wgpu::Features::TIMESTAMP_QUERY)
    }

    /// Waits for all submitted work, then fails if wgpu reported any validation error.
    pub fn finish(&self) -> Result<()> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| Error::Gpu(format!("waiting for the GPU: {e}")))?;
        let errors = self.errors.take();
        if errors.is_empty() {
            Ok(())
        } else {
            Err(Error::Gpu(errors.join("\n")))
        }
    }
}

/// Instance settings from the environment (`WGPU_BACKEND` and friends). Without
/// `WGPU_BACKEND` only the primary backends are tried (Vulkan, Metal, DX12): the GL fallback
/// adds nothing a headless renderer needs and logs EGL errors on machines without a display.
pub fn instance_descriptor() -> wgpu::InstanceDescriptor {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
    if wgpu::Backends::from_env().is_none() {
        desc.backends = wgpu::Backends::PRIMARY;
    }
    desc
}

/// Picks an adapter: the one whose name contains `WGPU_ADAPTER_NAME` (case-insensitive) if set,
/// else wgpu's choice for `WGPU_POWER_PREF`. Never panics: a missing adapter is an error that
/// names the packages which provide software Vulkan.
pub async fn select_adapter(
    instance: &wgpu::Instance,
    surface: Option<&wgpu::Surface<'_>>,
) -> Result<wgpu::Adapter> {
    if let Ok(wanted) = std::env::var("WGPU_ADAPTER_NAME") {
        let wanted = wanted.to_lowercase();
        let adapters = instance.enumerate_adapters(wgpu::Backends::all()).await;
        let names: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
        return adapters
            .into_iter()
            .filter(|a| surface.is_none_or(|s| a.is_surface_supported(s)))
            .find(|a| a.get_info().name.to_lowercase().contains(&wanted))
            .ok_or_else(|| {
                Error::NoAdapter(format!(
                    "WGPU_ADAPTER_NAME={wanted} matches none of [{}]",
                    names.join(", ")
                ))
            });
    }
    instance
        .request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::from_env().unwrap_or_default(),
            compatible_surface: surface,
            ..Default::default()
        })
        .await
        .map_err(|e| Error::NoAdapter(e.to_string()))
}

/// Creates a device with the WebGPU default limits (so the code runs on strict devices), the
/// adapter's own buffer-size limits (so large light counts fit where the hardware allows), and
/// timestamp queries where the adapter has them.
pub async fn request_device(adapter: &wgpu::Adapter) -> Result<(wgpu::Device, wgpu::Queue)> {
    let supported = adapter.limits();
    let required_limits = wgpu::Limits {
        max_storage_buffer_binding_size: supported.max_storage_buffer_binding_size,
        max_buffer_size: supported.max_buffer_size,
        ..wgpu::Limits::default()
    };
    let required_features = adapter.features()
        & (wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS);
    adapter
        .request_device(&wgpu::DeviceDescriptor {
            label: Some("tilelight::device"),
            required_features,
            required_limits,
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        })
        .await
        .map_err(|cause| Error::RequestDevice {
            adapter: adapter.get_info().name,
            cause,
        })
}
