//! The renderer's typed errors, provoked for real in child processes: a broken or incomplete
//! libEGL.so.1 first on the library path, no EGL vendor, and a software rasteriser other than
//! llvmpipe. Each message names the Debian packages to install.
use std::process::Command;

const PACKAGES: &str = "apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri";

fn render_with(env: &[(&str, &str)]) -> String {
    let out = std::env::temp_dir().join(format!("deoc-render-errors-{}.png", std::process::id()));
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_mujoco-train"));
    cmd.args(["render", "oneroom", "--out"]).arg(&out);
    for (k, v) in env {
        cmd.env(k, v);
    }
    let o = cmd.output().unwrap();
    assert!(!o.status.success(), "rendering succeeded with {env:?}");
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("deoc-fake-egl-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn an_unloadable_libegl_names_the_packages() {
    let dir = scratch("junk");
    std::fs::write(dir.join("libEGL.so.1"), "not a library").unwrap();
    let err = render_with(&[("LD_LIBRARY_PATH", dir.to_str().unwrap())]);
    assert!(err.contains("libEGL.so.1 could not be loaded") && err.contains(PACKAGES), "{err}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_libegl_without_egl_1_5_names_the_missing_function() {
    let dir = scratch("empty");
    std::fs::write(dir.join("e.c"), "int deoc_fake_egl;\n").unwrap();
    let cc = Command::new("cc").args(["-shared", "-fPIC", "-o"]).arg(dir.join("libEGL.so.1")).arg(dir.join("e.c")).status().unwrap();
    assert!(cc.success(), "cc could not build the fake library");
    let err = render_with(&[("LD_LIBRARY_PATH", dir.to_str().unwrap())]);
    assert!(err.contains("libEGL.so.1 has no eglGetPlatformDisplay") && err.contains(PACKAGES), "{err}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn no_egl_vendor_means_no_display() {
    let err = render_with(&[("__EGL_VENDOR_LIBRARY_FILENAMES", "/nonexistent/50_mesa.json")]);
    assert!(err.contains("could not open Mesa's surfaceless display") && err.contains(PACKAGES), "{err}");
}

#[test]
fn a_rasteriser_other_than_llvmpipe_is_refused() {
    let err = render_with(&[("GALLIUM_DRIVER", "softpipe")]);
    assert!(err.contains("renderer is \"softpipe\", not Mesa's llvmpipe"), "{err}");
}
