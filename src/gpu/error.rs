//! The `gpu` layer's error type. Every variant names what failed and, where there is one, the
//! object or feature involved, so a message can be read without a debugger.

use ash::vk;

/// Errors of the Vulkan layer.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The Vulkan loader library could not be opened.
    #[error("cannot load the Vulkan loader (is libvulkan1 installed? scripts/install-deps.sh installs it): {0}")]
    Loader(#[from] ash::LoadingError),

    /// A Vulkan call returned an error code.
    #[error("{call} failed: {result}")]
    Vulkan {
        /// The Vulkan entry point, e.g. `vkCreateBuffer`.
        call: &'static str,
        /// What it returned.
        result: vk::Result,
    },

    /// No physical device offers a graphics queue at the API version Ashlar needs.
    #[error("no usable Vulkan device: {0}")]
    NoDevice(String),

    /// `ASHLAR_DEVICE` (or an explicit selector) matched none of the devices.
    #[error("device selector {selector:?} matches no device; available: {available}")]
    DeviceNotFound {
        /// The selector as given.
        selector: String,
        /// `index: name` of every device, comma separated.
        available: String,
    },

    /// Validation was required (`ASHLAR_VALIDATION=1` or `Validation::Required`) but cannot
    /// run as asked.
    #[error("validation was required but is unavailable: {0}")]
    ValidationUnavailable(String),

    /// Something asked for a device feature or limit this device does not have.
    #[error("{device} does not support {feature}, which {needed_for} needs")]
    Unsupported {
        /// Device name.
        device: String,
        /// The Vulkan feature, extension or limit, in Vulkan's spelling.
        feature: String,
        /// What asked for it.
        needed_for: String,
    },

    /// A parameter outside what the API or the device accepts.
    #[error("{what} = {value} is out of range: expected {expected}")]
    OutOfRange {
        /// The parameter, e.g. `line_width`.
        what: String,
        /// The value given.
        value: String,
        /// The accepted range, in words.
        expected: String,
    },

    /// The environment asked for something that cannot be satisfied.
    #[error("{variable}={value:?}: {reason}")]
    Environment {
        /// Variable name.
        variable: &'static str,
        /// Its value.
        value: String,
        /// What is wrong with it.
        reason: String,
    },

    /// gpu-allocator could not place a resource.
    #[error("allocating memory for {name}: {source}")]
    Allocation {
        /// The resource's debug name.
        name: String,
        /// What the allocator said.
        source: gpu_allocator::AllocationError,
    },

    /// Waiting for the GPU took longer than the configured timeout.
    #[error("the GPU did not finish {what} within {seconds} s (set ASHLAR_GPU_TIMEOUT_S to wait longer)")]
    Timeout {
        /// What was being waited for.
        what: String,
        /// The timeout.
        seconds: u64,
    },

    /// The caller used an object in a way its documentation rules out.
    #[error("{0}")]
    Usage(String),
}

/// Result of the `gpu` layer.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Attaches the name of the Vulkan call to a raw `vk::Result`.
pub(crate) trait VkResultExt<T> {
    fn vk(self, call: &'static str) -> Result<T>;
}

impl<T> VkResultExt<T> for std::result::Result<T, vk::Result> {
    fn vk(self, call: &'static str) -> Result<T> {
        self.map_err(|result| Error::Vulkan { call, result })
    }
}
