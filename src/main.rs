//! The strahl command line; all of it is [`strahl::cli`].

fn main() -> std::process::ExitCode {
    quiet_headless_vulkan_layers();
    strahl::cli::main(set_env_before_gpu)
}

/// Set an environment variable for a driver to read ([`strahl::cli::SetEnv`]).
fn set_env_before_gpu(key: &str, value: &str) {
    // SAFETY: `strahl::cli` calls this only on the main thread, before it creates a GPU
    // instance. Its other threads then (the interrupt handler's, blocked reading its
    // signal pipe, and rayon's workers, idle once the scene has loaded) never read the
    // environment, so nothing reads it while it changes.
    unsafe { std::env::set_var(key, value) };
}

/// On a headless machine (no `XDG_RUNTIME_DIR`), Mesa's implicit device-select Vulkan
/// layer prints "error: XDG_RUNTIME_DIR is invalid" twice while probing for a Wayland
/// compositor; strahl chooses its adapter itself, so the layer is switched off there.
/// (Here and not in the library, which forbids `unsafe`.)
fn quiet_headless_vulkan_layers() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none()
        && std::env::var_os("NODEVICE_SELECT").is_none()
    {
        // SAFETY: called first thing in `main`, before any other thread exists, so no
        // other code can be reading the environment concurrently.
        unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
    }
}
