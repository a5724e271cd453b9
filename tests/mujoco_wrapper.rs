//! The safe MuJoCo wrapper: versions, loading errors, engine errors and physics warnings.
use deoc::mujoco::{check_version, library_version, Data, MjError, Model, ObjKind};
use std::sync::Arc;

const SLIDER: &str = r#"<mujoco><worldbody><body name="ball" pos="0 0 1"><joint name="j" type="slide"/>
<geom type="sphere" size="0.1"/></body></worldbody><actuator><motor joint="j"/></actuator></mujoco>"#;

/// Thirty spheres compiled far apart, so a small `nstack` suffices for compilation but not for
/// a step once they are all moved into the same place.
fn pile(nstack: usize) -> String {
    let bodies: String =
        (0..30).map(|i| format!(r#"<body pos="0 0 {}"><freejoint/><geom type="sphere" size="0.1"/></body>"#, 0.2 + i as f64)).collect();
    format!(r#"<mujoco><size nstack="{nstack}"/><worldbody><geom type="plane" size="1 1 1"/>{bodies}</worldbody></mujoco>"#)
}

#[test]
fn library_matches_header_2_2() {
    check_version().unwrap();
    assert_eq!(library_version() / 10, 22, "expected MuJoCo 2.2.x");
}

#[test]
fn malformed_mjcf_reports_mujocos_message() {
    let err = Model::from_xml_str("<mujoco><worldbody><body><joint range='0 1'/><geom size='1'/></body></worldbody></mujoco>").unwrap_err();
    let text = err.to_string();
    assert!(matches!(err, MjError::ModelCompile { .. }), "{err:?}");
    assert!(text.contains("joint has `range` but not `limited`"), "{text}");
    let err = Model::from_xml_str("<mujoco><worldbody>").unwrap_err();
    assert!(matches!(err, MjError::ModelCompile { .. }), "{err:?}");
}

#[test]
fn missing_model_file_is_a_typed_error() {
    let err = Model::from_xml_path("/nonexistent/model.xml").unwrap_err();
    assert!(matches!(err, MjError::ModelFile { .. }));
    assert!(err.to_string().contains("/nonexistent/model.xml"));
}

#[test]
fn sizes_names_and_lengths() {
    let m = Arc::new(Model::from_xml_str(SLIDER).unwrap());
    assert_eq!((m.nq(), m.nv(), m.nu(), m.nbody()), (1, 1, 1, 2));
    assert_eq!(m.id(ObjKind::Body, "ball").unwrap(), 1);
    assert_eq!(m.name(ObjKind::Joint, 0).as_deref(), Some("j"));
    assert!(matches!(m.id(ObjKind::Body, "nope"), Err(MjError::UnknownName { .. })));
    let mut d = Data::new(m.clone()).unwrap();
    assert_eq!(d.xpos().len(), 6);
    assert_eq!(d.cinert().len(), 20);
    let err = d.set_ctrl(&[1.0, 2.0]).unwrap_err();
    assert!(matches!(err, MjError::LengthMismatch { name: "ctrl", expected: 1, got: 2 }));
    // The ball falls freely under gravity along the slide joint: z(t) after one Euler step.
    d.step().unwrap();
    assert!((d.qvel()[0] + 9.81 * m.timestep()).abs() < 1e-12, "{}", d.qvel()[0]);
}

#[test]
fn bad_control_is_reported_as_physics_warning() {
    let mut d = Data::new(Arc::new(Model::from_xml_str(SLIDER).unwrap())).unwrap();
    d.ctrl_mut()[0] = f64::NAN;
    match d.step() {
        Err(MjError::PhysicsWarning { kind: "mjWARN_BADCTRL", message, .. }) => assert!(message.contains("CTRL"), "{message}"),
        other => panic!("expected a BADCTRL warning, got {other:?}"),
    }
    // The counter was consumed: the next (clean) step is fine.
    d.ctrl_mut()[0] = 0.0;
    d.step().unwrap();
}

#[test]
fn engine_error_unwinds_into_a_typed_error_and_poisons_data() {
    let m = Arc::new(Model::from_xml_str(&pile(5000)).unwrap());
    let mut d = Data::new(m).unwrap();
    for b in 0..30 {
        d.qpos_mut()[7 * b + 2] = 0.1;
    }
    match d.step() {
        Err(MjError::Engine { message, context }) => {
            assert!(message.contains("Stack overflow"), "{message}");
            assert!(context.contains("mj_step"), "{context}");
        }
        other => panic!("expected an engine error, got {other:?}"),
    }
    assert!(matches!(d.step(), Err(MjError::Poisoned { .. })));
    d.reset();
    d.step().unwrap();
}

#[test]
fn models_can_be_used_from_several_threads() {
    let m = Arc::new(Model::from_xml_str(SLIDER).unwrap());
    let handles: Vec<_> = (0..2)
        .map(|_| {
            let m = m.clone();
            std::thread::spawn(move || {
                let mut d = Data::new(m).unwrap();
                for _ in 0..100 {
                    d.step().unwrap();
                }
                d.qpos()[0]
            })
        })
        .collect();
    let z: Vec<f64> = handles.into_iter().map(|h| h.join().unwrap()).collect();
    assert_eq!(z[0], z[1]);
}
