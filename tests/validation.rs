//! The debug messenger really counts validation errors (otherwise every "validation-clean"
//! assertion of the other tests would be vacuous).

use ash::vk;
use ashlar::gpu::{Device, Validation};

#[test]
fn messenger_counts_an_invalid_call() {
    let device = match Device::headless(Validation::WhenPresent, None) {
        Ok(device) => device,
        Err(e) => panic!("no device: {e}"),
    };
    if !device.instance().validation_enabled() {
        eprintln!(
            "VK_LAYER_KHRONOS_validation not installed or ASHLAR_VALIDATION=0: nothing to check"
        );
        return;
    }
    assert_eq!(device.validation_log().errors(), 0);
    // A zero-sized buffer violates VUID-VkBufferCreateInfo-size-00912.
    let info = vk::BufferCreateInfo::default()
        .size(0)
        .usage(vk::BufferUsageFlags::VERTEX_BUFFER)
        .sharing_mode(vk::SharingMode::EXCLUSIVE);
    // SAFETY: deliberately invalid parameters for the validation layer to catch; the buffer,
    // if the driver makes one, is destroyed right away.
    let raw = unsafe { device.raw().create_buffer(&info, None) };
    if let Ok(buffer) = raw {
        // SAFETY: unused buffer of this device.
        unsafe { device.raw().destroy_buffer(buffer, None) };
    }
    assert!(
        device.validation_log().errors() >= 1,
        "the messenger missed a validation error"
    );
    assert!(device
        .validation_log()
        .messages()
        .iter()
        .any(|m| m.contains("00912")));
}
