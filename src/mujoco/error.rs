//! Typed errors of the MuJoCo wrapper.
use std::path::PathBuf;

/// Everything that can go wrong when talking to MuJoCo.
#[derive(Debug, thiserror::Error)]
pub enum MjError {
    /// The model file does not exist or cannot be read.
    #[error("cannot read model file {path}: {source}")]
    ModelFile {
        /// The path that was given.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// MuJoCo's XML parser or compiler rejected the model; `message` is MuJoCo's own text.
    #[error("MuJoCo could not load the model {origin}: {message}")]
    ModelCompile {
        /// Where the XML came from (a path or "<string>").
        origin: String,
        /// MuJoCo's error message.
        message: String,
    },
    /// The XML text contains a NUL byte or is too large for MuJoCo's virtual file system.
    #[error("invalid model text {origin}: {reason}")]
    ModelText {
        /// Where the XML came from.
        origin: String,
        /// What is wrong with it.
        reason: String,
    },
    /// `mj_makeData` failed (out of memory or a bad model).
    #[error("MuJoCo could not allocate data for model {model}")]
    MakeData {
        /// The model's origin.
        model: String,
    },
    /// MuJoCo raised a fatal engine error (`mju_error`) during a call.
    #[error("MuJoCo engine error during {context}: {message}")]
    Engine {
        /// What the wrapper was doing.
        context: String,
        /// MuJoCo's message.
        message: String,
    },
    /// The simulation state is invalid after an engine error; call `reset` first.
    #[error("the MuJoCo data is poisoned by an earlier engine error ({message}); reset it before stepping")]
    Poisoned {
        /// The earlier engine error.
        message: String,
    },
    /// MuJoCo reported a physics warning during a step (e.g. a bad acceleration, after which it
    /// resets the state itself).
    #[error("MuJoCo physics warning during {context} at t = {time:.4} s: {kind} (info {info}); {message}")]
    PhysicsWarning {
        /// What the wrapper was doing.
        context: String,
        /// The warning's name (e.g. `mjWARN_BADQACC`).
        kind: &'static str,
        /// MuJoCo's info value (usually the offending dof or index).
        info: i32,
        /// Simulation time when the warning was detected.
        time: f64,
        /// MuJoCo's warning text, if it printed one.
        message: String,
    },
    /// A slice given to the wrapper has the wrong length.
    #[error("{name}: expected length {expected}, got {got}")]
    LengthMismatch {
        /// Which quantity.
        name: &'static str,
        /// The model's size.
        expected: usize,
        /// The given size.
        got: usize,
    },
    /// A name was not found in the model.
    #[error("no {kind} named {name:?} in the model")]
    UnknownName {
        /// Object kind (body, joint, ...).
        kind: &'static str,
        /// The name looked up.
        name: String,
    },
    /// The MuJoCo library loaded at run time is not the version the crate was built against.
    #[error("MuJoCo library version {library} does not match the header version {header} this crate was built with; reinstall libmujoco-dev 2.2.x and rebuild")]
    VersionMismatch {
        /// `mj_version()` of the loaded library.
        library: i32,
        /// `mjVERSION_HEADER` at build time.
        header: i32,
    },
}
