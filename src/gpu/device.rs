//! The logical device, its queue and the memory allocator.

use std::ffi::CStr;
use std::mem::ManuallyDrop;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

use ash::vk;
use ash::vk::Handle;
use gpu_allocator::vulkan::{
    Allocation, AllocationCreateDesc, AllocationScheme, Allocator, AllocatorCreateDesc,
};
use gpu_allocator::{AllocationSizes, AllocatorDebugSettings, MemoryLocation};

use super::adapter::{Adapter, AdapterInfo, Features};
use super::error::{Error, Result, VkResultExt};
use super::instance::{Instance, ValidationLog};

const DEFAULT_TIMEOUT: Duration = Duration::from_secs(120);

/// Logical devices created and not yet destroyed in this process.
static LIVE_DEVICES: AtomicUsize = AtomicUsize::new(0);

/// How many [`Device`]s of this process are alive (created, `vkDestroyDevice` not yet called).
/// A program that has dropped all its renderers and still sees one here leaked an
/// `Arc<Device>`, and with it every object the device owns: the validation layer never gets
/// to check their teardown. `ashlar` checks this before it exits under `ASHLAR_VALIDATION=1`.
pub fn live_devices() -> usize {
    LIVE_DEVICES.load(Ordering::SeqCst)
}

/// The logical device. Shared through `Arc` by every object made from it, so it is destroyed
/// last; the allocator is dropped just before the device, after every allocation is freed.
pub struct Device {
    instance: Arc<Instance>,
    adapter: Adapter,
    raw: ash::Device,
    queue: Mutex<vk::Queue>,
    allocator: ManuallyDrop<Mutex<Allocator>>,
    debug_utils: Option<ash::ext::debug_utils::Device>,
    timeout: Duration,
}

fn lock<T>(mutex: &Mutex<T>) -> MutexGuard<'_, T> {
    match mutex.lock() {
        Ok(guard) => guard,
        Err(poisoned) => poisoned.into_inner(),
    }
}

impl Device {
    /// Creates the logical device with every optional feature of [`Features`] the adapter has.
    pub fn new(instance: Arc<Instance>, adapter: Adapter) -> Result<Arc<Self>> {
        let features = adapter.info.features;
        let core = vk::PhysicalDeviceFeatures::default()
            .wide_lines(features.wide_lines)
            .large_points(features.large_points)
            .fill_mode_non_solid(features.fill_mode_non_solid)
            .geometry_shader(features.geometry_shader)
            .multi_draw_indirect(features.multi_draw_indirect)
            .draw_indirect_first_instance(features.draw_indirect_first_instance)
            .pipeline_statistics_query(features.pipeline_statistics_query)
            .depth_clamp(features.depth_clamp)
            .independent_blend(features.independent_blend)
            .sampler_anisotropy(features.sampler_anisotropy)
            .shader_clip_distance(features.shader_clip_distance)
            .occlusion_query_precise(features.occlusion_query_precise);
        let mut extensions: Vec<*const std::ffi::c_char> = Vec::new();
        let mut provoking =
            vk::PhysicalDeviceProvokingVertexFeaturesEXT::default().provoking_vertex_last(true);
        let mut uint8 =
            vk::PhysicalDeviceIndexTypeUint8FeaturesEXT::default().index_type_uint8(true);
        let mut lines = vk::PhysicalDeviceLineRasterizationFeaturesEXT::default()
            .stippled_rectangular_lines(features.stippled_rectangular_lines)
            .bresenham_lines(features.bresenham_lines)
            .stippled_bresenham_lines(features.stippled_bresenham_lines);
        let mut portability = vk::PhysicalDevicePortabilitySubsetFeaturesKHR::default()
            .triangle_fans(features.triangle_fans)
            .point_polygons(features.point_polygons);
        let mut border = vk::PhysicalDeviceCustomBorderColorFeaturesEXT::default()
            .custom_border_colors(true)
            .custom_border_color_without_format(true);
        let mut border_swizzle = vk::PhysicalDeviceBorderColorSwizzleFeaturesEXT::default()
            .border_color_swizzle(true)
            .border_color_swizzle_from_image(true);
        let mut features2 = vk::PhysicalDeviceFeatures2::default().features(core);
        if features.portability_subset {
            // Required by VUID-VkDeviceCreateInfo-pProperties-04451 when the device lists it.
            extensions.push(ash::khr::portability_subset::NAME.as_ptr());
            features2 = features2.push_next(&mut portability);
        }
        if features.provoking_vertex_last {
            extensions.push(ash::ext::provoking_vertex::NAME.as_ptr());
            features2 = features2.push_next(&mut provoking);
        }
        if features.index_type_uint8 {
            extensions.push(ash::ext::index_type_uint8::NAME.as_ptr());
            features2 = features2.push_next(&mut uint8);
        }
        if features.stippled_rectangular_lines
            || features.bresenham_lines
            || features.stippled_bresenham_lines
        {
            extensions.push(ash::ext::line_rasterization::NAME.as_ptr());
            features2 = features2.push_next(&mut lines);
        }
        if features.custom_border_colors {
            extensions.push(ash::ext::custom_border_color::NAME.as_ptr());
            features2 = features2.push_next(&mut border);
            // The extension requires VK_EXT_custom_border_color.
            if features.border_color_swizzle {
                extensions.push(ash::ext::border_color_swizzle::NAME.as_ptr());
                features2 = features2.push_next(&mut border_swizzle);
            }
        }
        let priorities = [1.0f32];
        let queue_info = vk::DeviceQueueCreateInfo::default()
            .queue_family_index(adapter.info.queue_family)
            .queue_priorities(&priorities);
        let create_info = vk::DeviceCreateInfo::default()
            .queue_create_infos(std::slice::from_ref(&queue_info))
            .enabled_extension_names(&extensions)
            .push_next(&mut features2);
        let vki = instance.handle();
        // SAFETY: the adapter comes from this instance; every feature and extension enabled is
        // one it reported; the pointers in `create_info` outlive the call.
        let raw =
            unsafe { vki.create_device(adapter.raw, &create_info, None) }.vk("vkCreateDevice")?;
        // SAFETY: the queue family and index 0 were requested above.
        let queue = unsafe { raw.get_device_queue(adapter.info.queue_family, 0) };

        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: vki.clone(),
            device: raw.clone(),
            physical_device: adapter.raw,
            // Leak reports on shutdown are on by default: a leak here is a bug to see.
            debug_settings: AllocatorDebugSettings::default(),
            buffer_device_address: false,
            allocation_sizes: AllocationSizes::default(),
        });
        let allocator = match allocator {
            Ok(allocator) => allocator,
            Err(source) => {
                // SAFETY: nothing was created from the device yet.
                unsafe { raw.destroy_device(None) };
                return Err(Error::Allocation {
                    name: "allocator".into(),
                    source,
                });
            }
        };
        let debug_utils = instance
            .debug_utils()
            .map(|_| ash::ext::debug_utils::Device::new(vki, &raw));
        let timeout = match std::env::var("ASHLAR_GPU_TIMEOUT_S") {
            Ok(value) => match value.parse::<u64>() {
                Ok(seconds) if seconds > 0 => Duration::from_secs(seconds),
                _ => {
                    // SAFETY: nothing but the allocator was created; it is dropped first.
                    drop(allocator);
                    unsafe { raw.destroy_device(None) };
                    return Err(Error::Environment {
                        variable: "ASHLAR_GPU_TIMEOUT_S",
                        value,
                        reason: "expected a whole number of seconds greater than 0".into(),
                    });
                }
            },
            Err(_) => DEFAULT_TIMEOUT,
        };
        log::info!(
            "device: {} ({:?}, Vulkan {})",
            adapter.info.name,
            adapter.info.kind,
            adapter.info.api_version
        );
        LIVE_DEVICES.fetch_add(1, Ordering::SeqCst);
        Ok(Arc::new(Self {
            instance,
            adapter,
            raw,
            queue: Mutex::new(queue),
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
            debug_utils,
            timeout,
        }))
    }

    /// Creates an instance and a device chosen by [`super::adapter::select`].
    pub fn headless(
        validation: super::instance::Validation,
        selector: Option<&str>,
    ) -> Result<Arc<Self>> {
        Self::headless_without(validation, selector, &[] as &[&str])
    }

    /// Like [`Device::headless`], with the named features (Vulkan spelling, e.g. `wideLines`)
    /// treated as absent, plus those listed in `ASHLAR_DISABLE_FEATURES` (comma separated):
    /// to exercise fallbacks and feature errors on a device that has everything.
    pub fn headless_without<S: AsRef<str>>(
        validation: super::instance::Validation,
        selector: Option<&str>,
        disabled: &[S],
    ) -> Result<Arc<Self>> {
        let instance = Instance::new(validation)?;
        let mut adapter = super::adapter::select(&instance, selector)?;
        adapter.info.features = adapter.info.features.without(disabled)?;
        if let Ok(list) = std::env::var("ASHLAR_DISABLE_FEATURES") {
            let names: Vec<&str> = list.split(',').collect();
            adapter.info.features =
                adapter
                    .info
                    .features
                    .without(&names)
                    .map_err(|e| Error::Environment {
                        variable: "ASHLAR_DISABLE_FEATURES",
                        value: list.clone(),
                        reason: e.to_string(),
                    })?;
        }
        Self::new(instance, adapter)
    }

    /// The raw device.
    ///
    /// # Safety
    /// Objects created from it must be destroyed before the last `Arc<Device>` is dropped, and
    /// not while the GPU still uses them.
    pub unsafe fn raw(&self) -> &ash::Device {
        &self.raw
    }

    pub(crate) fn handle(&self) -> &ash::Device {
        &self.raw
    }

    /// The instance this device was made from.
    pub fn instance(&self) -> &Arc<Instance> {
        &self.instance
    }

    /// What the device offers.
    pub fn info(&self) -> &AdapterInfo {
        &self.adapter.info
    }

    /// Supported (and enabled) optional features.
    pub fn features(&self) -> &Features {
        &self.adapter.info.features
    }

    /// The validation messages counted so far (zero when validation is off).
    pub fn validation_log(&self) -> &Arc<ValidationLog> {
        self.instance.validation_log()
    }

    /// How long a wait for the GPU may take before it is reported as an error.
    pub fn timeout(&self) -> Duration {
        self.timeout
    }

    pub(crate) fn queue(&self) -> MutexGuard<'_, vk::Queue> {
        lock(&self.queue)
    }

    /// An error saying this device lacks `feature`, which `needed_for` needs.
    pub fn unsupported(&self, feature: impl Into<String>, needed_for: impl Into<String>) -> Error {
        Error::Unsupported {
            device: self.adapter.info.name.clone(),
            feature: feature.into(),
            needed_for: needed_for.into(),
        }
    }

    /// Gives a Vulkan object a name that validation messages and debuggers show.
    pub(crate) fn set_name<H: Handle>(&self, handle: H, name: &str) {
        let Some(debug_utils) = &self.debug_utils else {
            return;
        };
        let Ok(name) = std::ffi::CString::new(name) else {
            return;
        };
        let info = vk::DebugUtilsObjectNameInfoEXT::default()
            .object_handle(handle)
            .object_name(name.as_c_str());
        // SAFETY: `handle` is a live object of this device; naming has no other effect.
        let _ = unsafe { debug_utils.set_debug_utils_object_name(&info) };
    }

    pub(crate) fn allocate(
        &self,
        name: &str,
        requirements: vk::MemoryRequirements,
        location: MemoryLocation,
        linear: bool,
    ) -> Result<Allocation> {
        lock(&self.allocator)
            .allocate(&AllocationCreateDesc {
                name,
                requirements,
                location,
                linear,
                allocation_scheme: AllocationScheme::GpuAllocatorManaged,
            })
            .map_err(|source| Error::Allocation {
                name: name.to_owned(),
                source,
            })
    }

    pub(crate) fn free(&self, allocation: Allocation) {
        if let Err(error) = lock(&self.allocator).free(allocation) {
            log::error!("freeing GPU memory: {error}");
        }
    }

    /// Bytes allocated and reserved by the allocator right now.
    pub fn memory_usage(&self) -> MemoryUsage {
        let report = lock(&self.allocator).generate_report();
        MemoryUsage {
            allocated_bytes: report.total_allocated_bytes,
            reserved_bytes: report.total_capacity_bytes,
            allocations: report.allocations.len(),
        }
    }

    /// Whether `format` supports `features` with optimal tiling.
    pub fn format_supports(&self, format: vk::Format, features: vk::FormatFeatureFlags) -> bool {
        // SAFETY: plain query on the device's physical device.
        let props = unsafe {
            self.instance
                .handle()
                .get_physical_device_format_properties(self.adapter.raw, format)
        };
        props.optimal_tiling_features.contains(features)
    }

    /// Whether a device extension was enabled.
    pub fn extension_enabled(&self, name: &CStr) -> bool {
        let f = &self.adapter.info.features;
        (name == ash::ext::provoking_vertex::NAME && f.provoking_vertex_last)
            || (name == ash::ext::index_type_uint8::NAME && f.index_type_uint8)
            || (name == ash::ext::custom_border_color::NAME && f.custom_border_colors)
            || (name == ash::ext::border_color_swizzle::NAME
                && f.custom_border_colors
                && f.border_color_swizzle)
            || (name == ash::ext::line_rasterization::NAME
                && (f.stippled_rectangular_lines
                    || f.bresenham_lines
                    || f.stippled_bresenham_lines))
    }
}

/// A snapshot of the allocator's bookkeeping.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct MemoryUsage {
    /// Bytes handed out to resources.
    pub allocated_bytes: u64,
    /// Bytes of `VkDeviceMemory` blocks the allocator holds.
    pub reserved_bytes: u64,
    /// Live allocations.
    pub allocations: usize,
}

impl Drop for Device {
    fn drop(&mut self) {
        // Teardown only: every resource, command buffer and fence holds an Arc<Device>, so the
        // GPU has no work of ours left that a fence did not already wait for; this covers a
        // submission abandoned by a panic.
        // SAFETY: the device is valid; nothing else uses it any more.
        let _ = unsafe { self.raw.device_wait_idle() };
        // SAFETY: the allocator is dropped exactly once, here, before the device.
        unsafe { ManuallyDrop::drop(&mut self.allocator) };
        // SAFETY: every child object is gone (see above).
        unsafe { self.raw.destroy_device(None) };
        LIVE_DEVICES.fetch_sub(1, Ordering::SeqCst);
    }
}
