//! Build script: finds Debian's MuJoCo 2.2 (package `libmujoco-dev`), checks the header version,
//! generates the FFI with bindgen and links `libmujoco`.
//!
//! Overrides: `MUJOCO_INCLUDE_DIR` (the directory that contains `mujoco/mujoco.h`) and
//! `MUJOCO_LIB_DIR` (the directory that contains `libmujoco.so`).

use std::env;
use std::path::{Path, PathBuf};

const DEFAULT_INCLUDE_DIR: &str = "/usr/include";
const DEFAULT_LIB_DIR: &str = "/usr/lib/x86_64-linux-gnu";
const SUPPORTED_MINOR: &str = "2.2";

fn fail(msg: &str) -> ! {
    eprintln!("\n==================== deoc-harness: MuJoCo build error ====================");
    eprintln!("{msg}");
    eprintln!("===========================================================================\n");
    std::process::exit(1);
}

fn main() {
    println!("cargo:rerun-if-env-changed=MUJOCO_INCLUDE_DIR");
    println!("cargo:rerun-if-env-changed=MUJOCO_LIB_DIR");
    println!("cargo:rerun-if-changed=build.rs");

    let include_dir = PathBuf::from(env::var("MUJOCO_INCLUDE_DIR").unwrap_or_else(|_| DEFAULT_INCLUDE_DIR.into()));
    let lib_dir = PathBuf::from(env::var("MUJOCO_LIB_DIR").unwrap_or_else(|_| DEFAULT_LIB_DIR.into()));
    let header = include_dir.join("mujoco").join("mujoco.h");

    let text = match std::fs::read_to_string(&header) {
        Ok(t) => t,
        Err(e) => fail(&format!(
            "MuJoCo's header was not found at {} ({e}).\n\
             Install Debian's MuJoCo 2.2 development package:\n\
             \n    sudo apt-get install libmujoco-dev libclang-dev\n\n\
             or point the build at another MuJoCo 2.2.x installation with\n\
             MUJOCO_INCLUDE_DIR=<dir containing mujoco/mujoco.h> and\n\
             MUJOCO_LIB_DIR=<dir containing libmujoco.so>.",
            header.display()
        )),
    };
    let version = header_version(&text)
        .unwrap_or_else(|| fail(&format!("{} has no `#define mjVERSION_HEADER`; is it really MuJoCo's header?", header.display())));
    let (major, minor, patch) = (version / 100, (version / 10) % 10, version % 10);
    if format!("{major}.{minor}") != SUPPORTED_MINOR {
        fail(&format!(
            "{} is MuJoCo {major}.{minor}.{patch} (mjVERSION_HEADER {version}); this crate binds MuJoCo {SUPPORTED_MINOR}.x only\n\
             (the thesis's tasks are defined on MuJoCo 2.2; 3.x changed the physics and the API).\n\
             Install Debian's libmujoco-dev 2.2.2 or set MUJOCO_INCLUDE_DIR / MUJOCO_LIB_DIR to a 2.2.x installation.",
            header.display()
        ));
    }
    if !has_library(&lib_dir) {
        fail(&format!(
            "libmujoco.so was not found in {}.\n\
             Install it with `sudo apt-get install libmujoco-dev`, or set MUJOCO_LIB_DIR to the directory that holds libmujoco.so.",
            lib_dir.display()
        ));
    }
    println!("cargo:rustc-link-search=native={}", lib_dir.display());
    println!("cargo:rustc-link-lib=dylib=mujoco");
    println!("cargo:rustc-env=DEOC_MUJOCO_HEADER_VERSION={version}");
    println!("cargo:rerun-if-changed={}", header.display());
    if let Some(v) = rustc_version() {
        println!("cargo:rustc-env=DEOC_RUSTC_VERSION={v}");
    }
    build_git();

    let out = PathBuf::from(env::var("OUT_DIR").expect("cargo sets OUT_DIR")).join("mujoco_ffi.rs");
    // The script reruns on every source change (for the provenance above); bindgen only when its
    // inputs changed: the header, this file (its options), the include directory.
    let stamp_path = out.with_extension("stamp");
    let stamp =
        format!("{:016x}", fnv1a(&[text.as_bytes(), include_str!("build.rs").as_bytes(), include_dir.to_string_lossy().as_bytes()]));
    if out.exists() && std::fs::read_to_string(&stamp_path).is_ok_and(|s| s == stamp) {
        return;
    }
    let bindings = std::panic::catch_unwind(|| generate(&include_dir, &header)).unwrap_or_else(|_| {
        fail(
            "bindgen could not run. It needs libclang: `sudo apt-get install libclang-dev`\n\
             (or set LIBCLANG_PATH to the directory that holds libclang.so).",
        )
    });
    if let Err(e) = bindings.write_to_file(&out) {
        fail(&format!("could not write the generated bindings to {}: {e}", out.display()));
    }
    let _ = std::fs::write(&stamp_path, stamp);
}

/// 64-bit FNV-1a over the pieces, in order.
fn fnv1a(pieces: &[&[u8]]) -> u64 {
    pieces.iter().flat_map(|p| p.iter()).fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// The value of `#define mjVERSION_HEADER NNN` in `mujoco.h`.
fn header_version(text: &str) -> Option<u32> {
    text.lines().find_map(|l| {
        let mut it = l.split_whitespace();
        match (it.next(), it.next(), it.next()) {
            (Some("#define"), Some("mjVERSION_HEADER"), Some(v)) => v.parse().ok(),
            _ => None,
        }
    })
}

fn has_library(dir: &Path) -> bool {
    std::fs::read_dir(dir).is_ok_and(|rd| rd.flatten().any(|e| e.file_name().to_string_lossy().starts_with("libmujoco.so")))
}

/// Runs `git -C <crate dir> args…`; trimmed stdout on success.
fn git(args: &[&str]) -> Option<String> {
    let dir = env::var("CARGO_MANIFEST_DIR").ok()?;
    let out = std::process::Command::new("git").arg("-C").arg(dir).args(args).output().ok()?;
    out.status.success().then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// The source revision the binary is built from, for its runs' provenance: `DEOC_BUILD_GIT_REVISION`
/// (HEAD, or "unknown" outside git) and `DEOC_BUILD_GIT_DIRTY` ("true" if the binary's inputs —
/// src/, mjcf/, build.rs, Cargo.toml, Cargo.lock — differ from HEAD). The script reruns when
/// HEAD moves (a commit, a checkout) or an input changes.
fn build_git() {
    const INPUTS: [&str; 5] = ["src", "mjcf", "build.rs", "Cargo.toml", "Cargo.lock"];
    for input in INPUTS {
        println!("cargo:rerun-if-changed={input}");
    }
    let revision = git(&["rev-parse", "HEAD"]);
    let dirty = revision.as_ref().and_then(|_| {
        let mut args = vec!["status", "--porcelain", "--"];
        args.extend(INPUTS);
        git(&args).map(|s| (!s.is_empty()).to_string())
    });
    if let (Some(git_dir), Some(common)) =
        (git(&["rev-parse", "--absolute-git-dir"]), git(&["rev-parse", "--path-format=absolute", "--git-common-dir"]))
    {
        // (Only files that exist: a missing one would rerun the script on every build.)
        let reference = git(&["symbolic-ref", "-q", "HEAD"]).map(|r| format!("{common}/{r}"));
        for file in [Some(format!("{git_dir}/HEAD")), reference, Some(format!("{common}/packed-refs"))].into_iter().flatten() {
            if Path::new(&file).exists() {
                println!("cargo:rerun-if-changed={file}");
            }
        }
    }
    println!("cargo:rustc-env=DEOC_BUILD_GIT_REVISION={}", revision.unwrap_or_else(|| "unknown".into()));
    println!("cargo:rustc-env=DEOC_BUILD_GIT_DIRTY={}", dirty.unwrap_or_else(|| "unknown".into()));
}

fn rustc_version() -> Option<String> {
    let rustc = env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let out = std::process::Command::new(rustc).arg("-V").output().ok()?;
    Some(String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn generate(include_dir: &Path, header: &Path) -> bindgen::Bindings {
    let builder = bindgen::Builder::default()
        .header(header.to_string_lossy())
        .clang_arg(format!("-I{}", include_dir.display()))
        .allowlist_type("mjModel|mjData|mjVFS|mjtObj|mjtWarning|mjtIntegrator|mjtNum|mjWarningStat")
        // Offscreen rendering (src/mujoco/render/): the scene, context and option types and their enums.
        .allowlist_type(
            "mjrContext|mjrRect|mjvScene|mjvOption|mjvCamera|mjvPerturb|mjtFramebuffer|mjtCatBit|mjtCamera|mjtRndFlag|mjtVisFlag",
        )
        .allowlist_function(
            "mj_(loadXML|makeData|deleteData|deleteModel|resetData|step|forward|rnePostConstraint|\
             name2id|id2name|version|defaultVFS|makeEmptyFileVFS|findFileVFS|deleteVFS|kinematics|camlight)",
        )
        .allowlist_function(
            "mjr_(defaultContext|makeContext|freeContext|setBuffer|render|readPixels)|\
             mjv_(defaultScene|makeScene|freeScene|defaultOption|defaultCamera|defaultPerturb|updateScene)",
        )
        .allowlist_var("mjVERSION_HEADER|mjMAXVFS|mjMAXVFSNAME")
        // The two handler variables are declared by hand in src/mujoco/ffi.rs (their types differ).
        .blocklist_item("mju_user_error|mju_user_warning")
        // Engine errors unwind out of MuJoCo (see src/mujoco/callbacks.rs), so the calls that can
        // raise them must be declared "C-unwind".
        .override_abi(bindgen::Abi::CUnwind, "mj_.*|mjr_.*|mjv_.*")
        .default_enum_style(bindgen::EnumVariation::Rust { non_exhaustive: false })
        .derive_default(false)
        .layout_tests(false)
        .generate_comments(false);
    match builder.generate() {
        Ok(b) => b,
        Err(e) => fail(&format!("bindgen failed on {}: {e}", header.display())),
    }
}
