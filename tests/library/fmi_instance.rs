//! The importer's Rust API on the TestOscillator FMU: typed access, FMU state,
//! kept warnings, typed errors, and the archive's extraction limits.

use mfde_test_support::testfmu as builder;

use builder::{Recipe, build_fmu, oscillator};
use mfde::fmi::archive::{ArchiveError, ExtractLimits, FmuArchive};
use mfde::fmi::model_description::Value;
use mfde::fmi::{FmiStatus, Fmu, InstanceError, OpenError};
use std::io::Write;

fn initialised(fmu: &Fmu, settings: &[(&str, Value)]) -> mfde::fmi::Instance {
    let mut instance = fmu.instantiate("test").unwrap();
    instance.setup_experiment(None, 0.0, Some(10.0)).unwrap();
    for (name, value) in settings {
        instance.set_value(name, value).unwrap();
    }
    instance.enter_initialization_mode().unwrap();
    instance.exit_initialization_mode().unwrap();
    instance
}

#[test]
fn typed_access_by_name_and_reference() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&oscillator(dir.path())).unwrap();
    let mut instance = initialised(
        &fmu,
        &[
            ("x0", Value::Real(0.5)),
            ("label", Value::String("left %s".into())),
        ],
    );
    assert_eq!(instance.get_value("x").unwrap(), Value::Real(0.5));
    assert_eq!(
        instance.get_value("label").unwrap(),
        Value::String("left %s".into())
    );
    assert_eq!(
        instance.get_value("positive").unwrap(),
        Value::Boolean(true)
    );
    assert_eq!(instance.get_value("integrator").unwrap(), Value::Integer(1));
    instance.do_step(0.0, 0.1, true).unwrap();
    let mut steps = [0];
    instance.get_integer(&[0], &mut steps).unwrap();
    assert_eq!(steps, [1]);
    match instance.set_value("k", &Value::Integer(3)) {
        Err(InstanceError::WrongType { actual, .. }) => assert_eq!(format!("{actual:?}"), "Real"),
        other => panic!("expected a type error, got {other:?}"),
    }
    assert!(matches!(
        instance.get_real(&[0, 1], &mut [0.0]),
        Err(InstanceError::LengthMismatch {
            references: 2,
            values: 1
        })
    ));
}

#[test]
fn fmu_state_restores_and_survives_serialization() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&oscillator(dir.path())).unwrap();
    let mut instance = initialised(&fmu, &[]);
    instance.do_step(0.0, 0.5, false).unwrap();
    let state = instance.get_fmu_state().unwrap();
    let x_at_half = instance.get_value("x").unwrap();
    let bytes = instance.serialize_fmu_state(&state).unwrap();
    instance.do_step(0.5, 0.5, false).unwrap();
    assert_ne!(instance.get_value("x").unwrap(), x_at_half);
    instance.set_fmu_state(&state).unwrap();
    assert_eq!(instance.get_value("x").unwrap(), x_at_half);
    instance.free_fmu_state(state).unwrap();

    let mut other = initialised(&fmu, &[]);
    let restored = other.deserialize_fmu_state(&bytes).unwrap();
    other.set_fmu_state(&restored).unwrap();
    assert_eq!(other.get_value("x").unwrap(), x_at_half);
    assert!(matches!(
        instance.set_fmu_state(&restored),
        Err(InstanceError::ForeignState)
    ));
    other.free_fmu_state(restored).unwrap();
}

#[test]
fn state_functions_need_the_declared_capability() {
    let dir = tempfile::tempdir().unwrap();
    let xml = builder::XML.replace(
        "canGetAndSetFMUstate=\"true\"",
        "canGetAndSetFMUstate=\"false\"",
    );
    let fmu = Fmu::open(&build_fmu(
        dir.path(),
        "NoState",
        Recipe {
            xml: Some(xml),
            ..Recipe::default()
        },
    ))
    .unwrap();
    let mut instance = initialised(&fmu, &[]);
    let error = instance.get_fmu_state().unwrap_err();
    assert!(
        error.to_string().contains("canGetAndSetFMUstate"),
        "{error}"
    );
}

#[test]
fn warnings_are_kept_and_errors_carry_the_call_and_messages() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&oscillator(dir.path())).unwrap();
    let mut instance = initialised(
        &fmu,
        &[
            ("k", Value::Real(2000.0)),
            ("fail_at_time", Value::Real(0.2)),
        ],
    );
    let warnings = instance.warnings();
    assert!(
        warnings
            .iter()
            .any(|w| w.message == "k = 2000 is stiff for 1 ms sub-steps"),
        "{warnings:?}"
    );
    assert!(warnings.iter().any(|w| {
        w.message
            .contains("fmi2ExitInitializationMode returned fmi2Warning")
    }));
    instance.do_step(0.0, 0.1, true).unwrap();
    match instance.do_step(0.1, 0.2, true) {
        Err(InstanceError::Call {
            function,
            status,
            messages,
        }) => {
            assert_eq!(function, "fmi2DoStep");
            assert_eq!(status, FmiStatus::Error);
            assert_eq!(messages.len(), 1, "only this call's messages: {messages:?}");
            assert!(
                messages[0]
                    .message
                    .starts_with("step from t=0.1 failed: 100% of the budget")
            );
            assert_eq!(messages[0].category, "logStatusError");
        }
        other => panic!("expected an fmi2Error, got {other:?}"),
    }
    assert_eq!(instance.take_messages().len(), 3);
    assert!(instance.messages().is_empty());
}

#[test]
fn an_extracted_directory_opens_as_is() {
    let dir = tempfile::tempdir().unwrap();
    let archive = FmuArchive::open(&oscillator(dir.path())).unwrap();
    let fmu = Fmu::open(archive.root()).unwrap();
    assert_eq!(fmu.model_description().model_name, "TestOscillator");
    let root = archive.root().to_path_buf();
    drop(fmu);
    drop(archive);
    assert!(!root.exists(), "the temporary directory is removed on drop");
}

fn zip_with(dir: &std::path::Path, entries: &[(&str, Vec<u8>)]) -> std::path::PathBuf {
    let path = dir.join("crafted.fmu");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    let options = zip::write::SimpleFileOptions::default();
    zip.start_file("modelDescription.xml", options).unwrap();
    zip.write_all(builder::XML.as_bytes()).unwrap();
    for (name, bytes) in entries {
        zip.start_file(*name, options).unwrap();
        zip.write_all(bytes).unwrap();
    }
    zip.finish().unwrap();
    path
}

/// An unpacked FMU's directory holds a lock file, locked while the archive is open, so
/// that another mfde never takes it for abandoned; an entry of the FMU cannot replace it.
#[test]
fn an_unpacked_fmu_stays_locked_while_it_is_open() {
    let dir = tempfile::tempdir().unwrap();
    let path = zip_with(dir.path(), &[(".mfde-lock", b"from the FMU".to_vec())]);
    let archive = FmuArchive::open(&path).unwrap();
    let lock = std::fs::File::open(archive.root().join(".mfde-lock")).unwrap();
    assert!(
        matches!(lock.try_lock(), Err(std::fs::TryLockError::WouldBlock)),
        "locked while open"
    );
    let root = archive.root().to_path_buf();
    drop(archive);
    assert!(!root.exists(), "removed on drop");
    assert!(lock.try_lock().is_ok(), "the lock ends with the archive");
}

#[test]
fn extraction_limits_stop_zip_bombs() {
    let dir = tempfile::tempdir().unwrap();
    // 64 MiB of zeros deflate to a few dozen kilobytes.
    let bomb = zip_with(dir.path(), &[("resources/zeros.bin", vec![0u8; 64 << 20])]);
    let limits = ExtractLimits {
        max_unpacked_bytes: 1 << 20,
        ..ExtractLimits::default()
    };
    assert!(matches!(
        FmuArchive::open_with_limits(&bomb, limits),
        Err(ArchiveError::TooLarge { .. })
    ));
    let many: Vec<(String, Vec<u8>)> = (0..20)
        .map(|i| (format!("resources/{i}"), vec![]))
        .collect();
    let many: Vec<(&str, Vec<u8>)> = many.iter().map(|(n, b)| (n.as_str(), b.clone())).collect();
    let crowded = zip_with(dir.path(), &many);
    let limits = ExtractLimits {
        max_entries: 10,
        ..ExtractLimits::default()
    };
    assert!(matches!(
        FmuArchive::open_with_limits(&crowded, limits),
        Err(ArchiveError::TooManyEntries { limit: 10 })
    ));
}

#[test]
fn absolute_and_symlink_entries_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let absolute = zip_with(dir.path(), &[("/etc/evil", b"x".to_vec())]);
    assert!(matches!(
        FmuArchive::open(&absolute),
        Err(ArchiveError::UnsafeEntry(_))
    ));

    let path = dir.path().join("link.fmu");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    let options = zip::write::SimpleFileOptions::default();
    zip.start_file("modelDescription.xml", options).unwrap();
    zip.write_all(builder::XML.as_bytes()).unwrap();
    zip.add_symlink("resources/passwd", "/etc/passwd", options)
        .unwrap();
    zip.finish().unwrap();
    match Fmu::open(&path) {
        Err(OpenError::Archive(ArchiveError::Symlink(name))) => {
            assert_eq!(name, "resources/passwd")
        }
        other => panic!("expected a symlink refusal, got {other:?}"),
    }
}

/// `simulate_to_csv` streams the very bytes `simulate` + `write_csv` give, over many
/// blocks (10,001 rows), and a writer that fails stops the simulation with its error.
#[test]
fn streaming_a_simulation_writes_what_simulate_and_write_csv_write() {
    use mfde::fmi::simulation::{SimulationError, SimulationSettings, simulate, simulate_to_csv};
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&oscillator(dir.path())).unwrap();
    let settings = SimulationSettings {
        stop_time: Some(1.0),
        output_interval: Some(1e-4),
        ..SimulationSettings::default()
    };
    let mut expected = Vec::new();
    simulate(&fmu, &settings)
        .unwrap()
        .write_csv(&mut expected)
        .unwrap();
    let mut streamed = Vec::new();
    let summary = simulate_to_csv(fmu.clone(), &settings, &mut streamed).unwrap();
    assert_eq!(summary.rows(), 0, "the rows went to the writer");
    assert_eq!(
        String::from_utf8(streamed).unwrap(),
        String::from_utf8(expected.clone()).unwrap()
    );
    assert_eq!(expected.iter().filter(|&&b| b == b'\n').count(), 10_002);

    /// Accepts `room` bytes, then fails like a full disk.
    struct Full {
        room: usize,
    }
    impl std::io::Write for Full {
        fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
            if bytes.len() > self.room {
                return Err(std::io::Error::other("no space left on device"));
            }
            self.room -= bytes.len();
            Ok(bytes.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    let error = simulate_to_csv(fmu, &settings, &mut Full { room: 100_000 }).unwrap_err();
    assert!(matches!(error, SimulationError::Write(_)), "{error:?}");
    assert!(error.to_string().contains("no space left"), "{error}");
}
