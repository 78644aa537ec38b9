//! The sheller as a user drives it: a second drum swapped in through the RON path runs and
//! reports; bad input (a missing part mesh, pods too large for the inlet, an empty sweep
//! range) gives clear errors; a sweep runs a point alone, resumes the rest and collects; a
//! stopped sheller run resumed to its end reports exactly what an unbroken run reports; the
//! outcome over time ends on the run's own rates.
//! Runs are a few milliseconds of machine time with a few pods, so they stay fast.

use arachis::error::Error;
use arachis::io::document::Override;
use arachis::io::progress::ProgressMode;
use arachis::sheller::run::{is_sheller_run, resume_sheller, run_sheller};
use arachis::sheller::sweep::Sweep;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn sheller_file() -> PathBuf {
    root().join("examples/sheller.ron")
}

fn ov(items: &[&str]) -> Vec<Override> {
    items.iter().map(|s| Override::parse(s).unwrap()).collect()
}

/// A short run: 4 pods dropped through the inlet onto the drum, 15 ms.
fn short(extra: &[&str]) -> Vec<Override> {
    let mut v = vec![
        "feed.count=4",
        "feed.per_insertion=4",
        "feed.min=(58.0, 10.0, 165.0)",
        "feed.max=(100.0, 140.0, 190.0)",
        "feed.velocity=(0.0, 0.0, -3.0)",
        "duration=0.015",
        "output.snapshot_every=0.0",
        "output.section_times=[0.015]",
        "output.outcome_every=0.005",
        "checkpoint.every_minutes=None",
    ];
    v.extend_from_slice(extra);
    ov(&v)
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("arachis_sheller_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn second_drum_swapped_through_the_machine_path_runs_and_reports() {
    let mut torques = Vec::new();
    for mesh in ["drum.stl", "drum_4bars.stl"] {
        let out = tmp(mesh);
        let set = format!("machine.parts.0.mesh=\"../meshes/at60/{mesh}\"");
        let (_, report) = run_sheller(
            &sheller_file(),
            &short(&[&set]),
            &out,
            ProgressMode::Lines,
            None,
        )
        .unwrap_or_else(|e| panic!("{mesh}: {e}"));
        assert_eq!(report.fed, 4, "{mesh}: every pod fed");
        assert!(report.drum_power.is_finite() && report.drum_rpm > 200.0);
        for f in [
            "summary.txt",
            "pods.csv",
            "drum_torque_power.png",
            "parts.csv",
        ] {
            assert!(out.join(f).exists(), "{mesh}: {f} written");
        }
        // The outcome over time: a row every 5 ms, the last one the run's own rates.
        let timeline = std::fs::read_to_string(out.join("outcome.csv")).unwrap();
        let rows: Vec<Vec<f64>> = timeline
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
        assert_eq!(times.len(), 3, "{mesh}: {timeline}");
        for (t, want) in times.iter().zip([0.005, 0.010, 0.015]) {
            assert!(
                (t - want).abs() < 1e-5,
                "{mesh}: row at {t} s, not {want} s"
            );
        }
        let last = rows.last().unwrap();
        assert_eq!(last[1], 4.0, "{mesh}: pods in the machine");
        assert_eq!(
            last[2] + last[3] + last[4],
            4.0,
            "{mesh}: every pod has an outcome"
        );
        assert_eq!(last[5], report.shelling_rate, "{mesh}: final shelling rate");
        assert_eq!(last[7], report.breakage_rate, "{mesh}: final breakage rate");
        assert_eq!(
            last[10] + last[11] + last[12],
            report.run.particles as f64,
            "{mesh}: every sphere is somewhere"
        );
        assert!(out.join("outcome_over_time.png").exists());
        let summary = std::fs::read_to_string(out.join("parts_summary.csv")).unwrap();
        torques.push(summary);
        let _ = std::fs::remove_dir_all(&out);
    }
    // The runs differ: the drum with two bars fewer meets the pods otherwise.
    assert_ne!(torques[0], torques[1], "the swapped mesh changed nothing");
}

fn input_error(e: Error) -> arachis::error::InputError {
    match e {
        Error::Input(i) => i,
        other => panic!("expected an input error, got {other}"),
    }
}

#[test]
fn a_missing_part_mesh_is_named() {
    let out = tmp("missing");
    let e = run_sheller(
        &sheller_file(),
        &short(&["machine.parts.0.mesh=\"../meshes/at60/no_such_drum.stl\""]),
        &out,
        ProgressMode::Lines,
        None,
    )
    .err()
    .expect("a missing mesh must fail");
    let text = e.to_string();
    assert!(text.contains("no_such_drum.stl"), "{text}");
    let _ = std::fs::remove_dir_all(&out);
}

/// Runs the short sheller with `extra` overrides in a fresh directory named `name`, which
/// must be refused as bad input before anything runs; returns the error.
fn refused_before_the_run(name: &str, extra: &[&str]) -> arachis::error::InputError {
    let out = tmp(name);
    let e = run_sheller(
        &sheller_file(),
        &short(extra),
        &out,
        ProgressMode::Lines,
        None,
    )
    .err()
    .unwrap_or_else(|| panic!("{extra:?} must fail"));
    assert!(!out.join("series.csv").exists(), "nothing ran");
    let _ = std::fs::remove_dir_all(&out);
    let i = input_error(e);
    assert!(i.file.ends_with("sheller.ron"), "{i}");
    i
}

#[test]
fn pods_too_large_for_the_inlet_are_refused_before_the_run() {
    let i = refused_before_the_run("inlet", &["dimensions.inlet_width=10.0"]);
    assert!(i.message.contains("inlet"), "{i}");
}

#[test]
fn a_non_positive_skin_fraction_is_refused_with_its_line() {
    let i = refused_before_the_run("skin", &["skin_fraction=0.0"]);
    assert!(i.to_string().contains("skin_fraction"), "{i}");
    assert!(i.line.is_some(), "{i}");
}

fn sweep_file(dir: &Path, body: &str) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let p = dir.join("sweep.ron");
    let sheller = sheller_file();
    std::fs::write(
        &p,
        format!("Sweep(sheller: \"{}\", {body})", sheller.display()),
    )
    .unwrap();
    p
}

#[test]
fn an_empty_sweep_range_is_refused() {
    let dir = tmp("sweep_empty");
    for (body, field, words) in [
        (
            "range: Some((from: 400.0, to: 300.0, step: 20.0))",
            "range",
            "empty sweep range",
        ),
        ("rpm: []", "rpm", "empty sweep"),
        (
            "range: Some((from: 300.0, to: 400.0, step: 0.0))",
            "range.step",
            "positive",
        ),
        ("rpm: [300.0], seeds: []", "seeds", "seed"),
    ] {
        let p = sweep_file(&dir, body);
        let e = input_error(Sweep::load(&p, &[]).err().expect(body));
        assert_eq!(e.field.as_deref(), Some(field), "{body}: {e}");
        assert!(e.message.contains(words), "{body}: {e}");
        assert!(e.line.is_some(), "{body}: the line is named: {e}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_sweep_runs_one_point_alone_then_the_rest_then_collects() {
    let dir = tmp("sweep");
    let set = "set: [\"feed.count=1\", \"feed.per_insertion=1\", \"duration=0.002\", \
               \"output.snapshot_every=0.0\", \"output.section_times=[]\", \
               \"checkpoint.every_minutes=None\"]";
    let p = sweep_file(
        &dir,
        &format!("range: Some((from: 300.0, to: 400.0, step: 100.0)), seeds: [1, 2], {set}"),
    );
    let sweep = Sweep::load(&p, &[]).unwrap();
    assert_eq!(sweep.points.len(), 4);
    let out = dir.join("out");
    // Point 2 (400 rpm, seed 1) alone, as a scheduler would start it.
    let r = sweep.run_point(&out, 2, ProgressMode::Lines).unwrap();
    assert_eq!((r.rpm, r.seed), (400.0, 1));
    let stamp = |k: usize| {
        std::fs::metadata(sweep.point_dir(&out, k).join("result.ron"))
            .and_then(|m| m.modified())
            .unwrap()
    };
    let before = stamp(2);
    assert!(sweep.stored(&out, 0).is_none());
    // The rest, with point 1 made to fail (a file where its directory should be): it is
    // reported, the others go on, point 2 is kept.
    let blocker = sweep.point_dir(&out, 1);
    std::fs::create_dir_all(blocker.parent().unwrap()).unwrap();
    std::fs::write(&blocker, "in the way").unwrap();
    let failures = sweep.run_missing(&out, true).unwrap();
    assert_eq!(failures.len(), 1, "{failures:?}");
    assert_eq!(failures[0].0, 1);
    assert_eq!(stamp(2), before, "a finished point is not run again");
    assert!([0, 2, 3].iter().all(|&k| sweep.stored(&out, k).is_some()));
    // The rerun retries only the failed point.
    std::fs::remove_file(&blocker).unwrap();
    let kept = (stamp(0), stamp(3));
    let failures = sweep.run_missing(&out, true).unwrap();
    assert!(failures.is_empty(), "{failures:?}");
    assert_eq!(
        (stamp(0), stamp(3)),
        kept,
        "only the failed point ran again"
    );
    assert!((0..4).all(|k| sweep.stored(&out, k).is_some()));
    // A changed input makes the stored points stale.
    let changed = Sweep::load(&p, &ov(&["set.0=\"feed.count=2\""])).unwrap();
    assert!(changed.stored(&out, 0).is_none());
    let (table, files) = sweep.collect(&out).unwrap();
    assert!(
        table.contains("| 300 | 2 |") && table.contains("| 400 | 2 |"),
        "{table}"
    );
    assert!(files.iter().any(|f| f.ends_with("sweep_rates.png")));
    assert!(files.iter().any(|f| f.ends_with("sweep_shell_damage.png")));
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5, "{csv}");
    // The lowest-to-highest change of the shelling rate, worked from the CSV alone: the
    // difference of the means and Welch's standard error of it, as the table prints them.
    let rate_at = |rpm: &str| -> Vec<f64> {
        csv.lines()
            .skip(1)
            .filter(|l| l.split(',').next() == Some(rpm))
            .map(|l| 100.0 * l.split(',').nth(3).unwrap().parse::<f64>().unwrap())
            .collect()
    };
    let (lo, hi) = (rate_at("300"), rate_at("400"));
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let var = |v: &[f64]| {
        let m = mean(v);
        v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() as f64 - 1.0)
    };
    let change = mean(&hi) - mean(&lo);
    let se = (var(&lo) / lo.len() as f64 + var(&hi) / hi.len() as f64).sqrt();
    let row = format!("| shelling rate (%) | {change:+.1} | {se:.1} |");
    assert!(
        table.contains("From 300 to 400 rpm") && table.contains(&row),
        "{row} not in\n{table}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_stopped_sheller_run_resumes_to_the_same_report() {
    let set = short(&["checkpoint.every_steps=Some(1500)"]);
    let whole = tmp("resume_whole");
    run_sheller(&sheller_file(), &set, &whole, ProgressMode::Lines, None).unwrap();

    // The same run, stopped (as SIGINT would) once its first checkpoint is on disk.
    let broken = tmp("resume_broken");
    let stop = Arc::new(AtomicBool::new(false));
    let watcher = {
        let (stop, dir) = (stop.clone(), broken.join("checkpoints"));
        std::thread::spawn(move || {
            while !stop.load(Ordering::Relaxed) {
                if std::fs::read_dir(&dir).is_ok_and(|mut d| d.next().is_some()) {
                    stop.store(true, Ordering::Relaxed);
                }
                std::thread::sleep(std::time::Duration::from_millis(5));
            }
        })
    };
    let first = run_sheller(
        &sheller_file(),
        &set,
        &broken,
        ProgressMode::Lines,
        Some(stop.clone()),
    );
    stop.store(true, Ordering::Relaxed);
    watcher.join().unwrap();
    assert!(
        matches!(first, Err(Error::Interrupted(_))),
        "the run was not stopped"
    );
    assert!(
        !broken.join("pods.csv").exists(),
        "no report before the end"
    );
    assert!(is_sheller_run(&broken));

    let (_, report) = resume_sheller(&broken, ProgressMode::Lines, None).unwrap();
    assert_eq!(report.fed, 4);
    for f in ["pods.csv", "parts_summary.csv", "series.csv", "outcome.csv"] {
        let a = std::fs::read(whole.join(f)).unwrap();
        let b = std::fs::read(broken.join(f)).unwrap();
        assert!(a == b, "{f} differs after the resume");
    }
    assert!(broken.join("section_015ms.png").exists());
    let _ = std::fs::remove_dir_all(&whole);
    let _ = std::fs::remove_dir_all(&broken);
}

/// A sweep of four one-pod points of 2 ms (seconds each).
fn tiny_sweep(dir: &Path) -> PathBuf {
    let set = "set: [\"feed.count=1\", \"feed.per_insertion=1\", \"duration=0.002\", \
               \"output.snapshot_every=0.0\", \"output.section_times=[]\", \
               \"checkpoint.every_minutes=None\"]";
    sweep_file(dir, &format!("rpm: [300.0, 400.0], seeds: [1, 2], {set}"))
}

#[test]
fn a_point_another_process_is_running_is_not_started_twice() {
    let dir = tmp("sweep_lock");
    let sweep = Sweep::load(&tiny_sweep(&dir), &[]).unwrap();
    let out = dir.join("out");
    let point = sweep.point_dir(&out, 1);
    std::fs::create_dir_all(point.parent().unwrap()).unwrap();
    // Another process holds point 1 (an flock on its own open file, as a second process has).
    let lock = std::fs::File::create(point.with_file_name(format!(
        "{}.lock",
        point.file_name().unwrap().to_string_lossy()
    )))
    .unwrap();
    lock.lock().unwrap();
    let e = sweep
        .run_point(&out, 1, ProgressMode::Lines)
        .expect_err("the point is locked");
    assert!(
        e.to_string().contains("being run by another process"),
        "{e}"
    );
    assert!(!point.exists(), "nothing was written into the point");
    drop(lock);
    let r = sweep.run_point(&out, 1, ProgressMode::Lines).unwrap();
    assert_eq!((r.rpm, r.seed), (300.0, 2));
    // Asked again, the stored point is returned, not run again.
    let stamp = || {
        std::fs::metadata(point.join("result.ron"))
            .unwrap()
            .modified()
            .unwrap()
    };
    let before = stamp();
    assert_eq!(sweep.run_point(&out, 1, ProgressMode::Lines).unwrap(), r);
    assert_eq!(stamp(), before);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_slurm_job_holds_only_the_points_not_done_and_collects_after_them() {
    use arachis::sheller::slurm::{array_spec, write_job, SlurmOptions, SweepCommand};
    assert_eq!(array_spec(&[0, 1, 2, 3, 5, 7, 8]), "0-3,5,7-8");
    assert_eq!(array_spec(&[4]), "4");
    let dir = tmp("sweep_slurm");
    let file = tiny_sweep(&dir);
    let sweep = Sweep::load(&file, &[]).unwrap();
    let out = dir.join("out");
    sweep.run_point(&out, 2, ProgressMode::Lines).unwrap();
    let set = vec!["set=[\"feed.count=1\"]".to_string()];
    let cmd = SweepCommand {
        arachis: Path::new("/opt/arachis/bin/arachis"),
        sweep_file: &file,
        out: &out,
        set: &set,
    };
    let opts = SlurmOptions {
        partition: Some("short".into()),
        time: "00:30:00".into(),
        cpus_per_task: 4,
    };
    let job = write_job(&sweep, &cmd, &opts).unwrap();
    assert_eq!(job.points, vec![0, 1, 3]);
    let array = std::fs::read_to_string(job.array_script.as_ref().unwrap()).unwrap();
    for line in [
        "#SBATCH --array=0-1,3",
        "#SBATCH --cpus-per-task=4",
        "#SBATCH --time=00:30:00",
        "#SBATCH --partition=short",
        "--point \"$SLURM_ARRAY_TASK_ID\"",
        "--set 'set=[\"feed.count=1\"]'",
        "RAYON_NUM_THREADS=\"${SLURM_CPUS_PER_TASK:-1}\"",
    ] {
        assert!(array.contains(line), "{line} in\n{array}");
    }
    let submit = std::fs::read_to_string(&job.submit_script).unwrap();
    assert!(submit.contains("--dependency=afterok:\"$jid\""), "{submit}");
    let collect = std::fs::read_to_string(&job.collect_script).unwrap();
    assert!(collect.contains("--collect"), "{collect}");
    // Every point done: no array, the collect job alone.
    for k in [0, 1, 3] {
        sweep.run_point(&out, k, ProgressMode::Lines).unwrap();
    }
    let job = write_job(&sweep, &cmd, &opts).unwrap();
    assert!(job.points.is_empty() && job.array_script.is_none());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn drum_rpm_keeps_the_drums_own_axis_and_refuses_a_drum_that_cannot_turn() {
    use arachis::sheller::config::ShellerConfig;
    let prepare = |extra: &[&str]| {
        let mut o = vec!["feed.count=1", "feed.per_insertion=1"];
        o.extend_from_slice(extra);
        let ov = ov(&o);
        let (c, doc) = ShellerConfig::load(&sheller_file(), &ov).unwrap();
        let out = tmp("drum_axis");
        let r = c.prepare(&doc, &ov, &out);
        let _ = std::fs::remove_dir_all(&out);
        r
    };
    // A drum along x through (0, 50 mm, 0): the motor built for drum_rpm turns about it.
    let prep = prepare(&[
        "machine.parts.0.drive.axis=(1, 0, 0)",
        "machine.parts.0.drive.centre=(0, 0.05, 0)",
    ])
    .unwrap();
    let drive = &prep.machine_overrides.last().unwrap().value;
    assert!(drive.starts_with("Motor("), "{drive}");
    assert!(drive.contains("axis: (1e0, 0e0, 0e0)"), "{drive}");
    assert!(drive.contains("centre: (0e0, 5e-2, 0e0)"), "{drive}");
    // A fixed drum has no axis to keep.
    let e = prepare(&["machine.parts.0.drive=Fixed"])
        .err()
        .expect("refused");
    let e = input_error(e);
    assert!(e.file.ends_with("at60.ron"), "{e}");
    assert!(
        e.to_string().contains("needs a Rotation or Motor drive"),
        "{e}"
    );
}

#[test]
fn without_a_motor_drum_rpm_sets_the_drums_own_drive_as_through_a_belt() {
    use arachis::machine::drive::Drive;
    use arachis::sheller::config::ShellerConfig;
    let drive_for = |extra: &[&str]| {
        let mut o = vec!["feed.count=1", "feed.per_insertion=1", "motor=None"];
        o.extend_from_slice(extra);
        let ov = ov(&o);
        let (c, doc) = ShellerConfig::load(&sheller_file(), &ov).unwrap();
        let out = tmp("own_drive");
        let prep = c.prepare(&doc, &ov, &out).unwrap();
        let _ = std::fs::remove_dir_all(&out);
        let last = prep.machine_overrides.last().unwrap().clone();
        // The machine file takes the drive as its run will.
        let at60 = Path::new(env!("CARGO_MANIFEST_DIR")).join("machines/at60.ron");
        let (spec, _) = arachis::machine::spec::MachineSpec::load(&at60, &[last]).unwrap();
        spec.parts[0].drive.clone()
    };
    // The AT60's own motor (375 rpm, its curve, 360 rpm at the start) at twice its speed.
    let (spec, _) = arachis::machine::spec::MachineSpec::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("machines/at60.ron"),
        &[],
    )
    .unwrap();
    let Drive::Motor {
        rpm: r0,
        curve: Some(c0),
        initial_rpm: i0,
        axis: a0,
        ..
    } = spec.parts[0].drive.clone()
    else {
        panic!("the AT60 drum has a motor with a curve");
    };
    let Drive::Motor {
        rpm,
        curve: Some(curve),
        initial_rpm,
        axis,
        ..
    } = drive_for(&[&format!("drum_rpm={}", 2.0 * r0)])
    else {
        panic!("still a motor");
    };
    assert_eq!((rpm, initial_rpm, axis), (2.0 * r0, 2.0 * i0, a0));
    assert_eq!(curve.len(), c0.len());
    for ((w, t), (w0, t0)) in curve.iter().zip(&c0) {
        assert!((w - 2.0 * w0).abs() <= 1e-12 * w0.abs(), "{w} vs {w0}");
        assert!((t - 0.5 * t0).abs() <= 1e-12 * t0.abs(), "{t} vs {t0}");
    }
    // A prescribed rotation (turning backwards) takes the speed and keeps its sense and axis.
    let rotation = drive_for(&[
        "drum_rpm=250",
        "machine.parts.0.drive=Rotation(rpm: -100, axis: (1, 0, 0), ramp: 0.1)",
    ]);
    assert_eq!(
        rotation,
        Drive::Rotation {
            rpm: -250.0,
            axis: arachis::Vec3::new(1.0, 0.0, 0.0),
            centre: arachis::Vec3::zeros(),
            ramp: 0.1,
            start: 0.0,
        }
    );
}

#[test]
fn a_machine_that_is_not_the_at60_reports_its_own_zones_and_section() {
    // The anchor drum (a closed 92 mm drum about y) as the sheller's machine, with one
    // declared zone; one pod dropped inside it, 5 ms.
    let out = tmp("own_machine");
    let set = ov(&[
        "machine=\"../machines/liggghts_drum.ron\"",
        "machine.parts.0.material=\"steel\"",
        "machine.parts.0.drive.centre=(0, 0.02, 0)",
        "machine.window=None",
        "machine.zones=[(name: \"chamber\", region: Cylinder(base: (0, 0, 0), axis: (0, 1, 0), \
         radius: 0.046, length: 0.04))]",
        "drum_rpm=Some(60.0)",
        // The default file's end rule names the AT60's regions.
        "end=None",
        "feed.count=1",
        "feed.per_insertion=1",
        "feed.min=(-15.0, 8.0, -15.0)",
        "feed.max=(15.0, 32.0, 15.0)",
        "feed.velocity=(0.0, 0.0, 0.0)",
        "duration=0.005",
        "output.snapshot_every=0.0",
        "output.section_times=[0.005]",
        "output.outcome_every=0.005",
        "checkpoint.every_minutes=None",
    ]);
    let (prep, report) =
        run_sheller(&sheller_file(), &set, &out, ProgressMode::Lines, None).unwrap();
    // The drive: a motor about the drum's own axis and centre.
    let drive = &prep.machine_overrides.last().unwrap().value;
    assert!(drive.contains("centre: (0e0, 2e-2, 0e0)"), "{drive}");
    // The regions: the declared zone (or "elsewhere"), none of the AT60's.
    assert_eq!(report.fed, 1);
    for p in &report.pods {
        for (name, _) in p.kernel_regions.iter().chain(&p.shell_regions) {
            assert!(name == "chamber" || name == "elsewhere", "{name}");
        }
        assert!(
            p.shell_regions.iter().any(|(n, _)| n == "chamber"),
            "{:?}",
            p.shell_regions
        );
    }
    // The section view, drawn from the machine's own parts.
    let png = std::fs::read_dir(&out)
        .unwrap()
        .flatten()
        .find(|e| e.file_name().to_string_lossy().starts_with("section_"))
        .expect("a section view");
    assert!(png.metadata().unwrap().len() > 1000);
    let _ = std::fs::remove_dir_all(&out);
}

/// The anchor drum as the sheller's machine with one zone, `chamber`, the upper part of its
/// inside (z > −10 mm); one pod thrown down from inside the zone. `extra` overrides last.
fn falling_pod_run(name: &str, extra: &[&str]) -> (PathBuf, arachis::sheller::run::ShellerReport) {
    let out = tmp(name);
    let mut items = vec![
        "machine=\"../machines/liggghts_drum.ron\"",
        "machine.parts.0.material=\"steel\"",
        "machine.parts.0.drive.centre=(0, 0.02, 0)",
        "machine.window=None",
        "machine.zones=[(name: \"chamber\", region: Box(min: (-0.05, 0.0, -0.01), \
         max: (0.05, 0.04, 0.05)))]",
        "drum_rpm=Some(60.0)",
        "feed.count=1",
        "feed.per_insertion=1",
        "feed.min=(-15.0, 8.0, -5.0)",
        "feed.max=(15.0, 32.0, 25.0)",
        "feed.velocity=(0.0, 0.0, -3.0)",
        "duration=0.1",
        "end=Some((chamber: [\"chamber\"], inlet: [\"chamber\"], remaining: 0.0))",
        "output.snapshot_every=0.0",
        "output.section_times=[]",
        "output.outcome_every=0.002",
        "checkpoint.every_minutes=None",
    ];
    items.extend_from_slice(extra);
    let (_, report) = run_sheller(
        &sheller_file(),
        &ov(&items),
        &out,
        ProgressMode::Lines,
        None,
    )
    .unwrap();
    (out, report)
}

#[test]
fn the_end_rule_stops_the_run_when_the_chamber_has_emptied() {
    // The pod starts within z = −5…25 mm and its highest sphere must cross the zone's floor at
    // −10 mm: 35 mm at 3 m/s and more, between 5 and 40 ms; the backstop is 100 ms.
    let (out, report) = falling_pod_run("end_rule", &[]);
    assert!(
        report.ended.starts_with("chamber empty"),
        "{}",
        report.ended
    );
    assert!(
        report.machine_time > 0.005 && report.machine_time < 0.04,
        "{}",
        report.machine_time
    );
    assert!(report.run.ended_early);
    // The last row of outcome.csv is the end state; no sphere is left in the zone then, and
    // some was at the row before.
    let csv = std::fs::read_to_string(out.join("outcome.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let zone = header
        .iter()
        .position(|h| *h == "spheres_chamber")
        .unwrap_or_else(|| panic!("{header:?}"));
    assert!(header.contains(&"spheres_elsewhere"), "{header:?}");
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let last = rows.last().unwrap();
    assert!((last[0] - report.machine_time).abs() < 1e-9);
    assert_eq!(last[zone], 0.0);
    assert!(rows[rows.len() - 2][zone] > 0.0);
    let summary = std::fs::read_to_string(out.join("summary.txt")).unwrap();
    assert!(summary.contains("ended by chamber empty"), "{summary}");
    let _ = std::fs::remove_dir_all(&out);
    // The same run with a backstop before the pod leaves the zone says so.
    let (out, report) = falling_pod_run("end_backstop", &["duration=0.004"]);
    assert!(
        report.ended.starts_with("maximum machine time"),
        "{}",
        report.ended
    );
    assert!(!report.run.ended_early);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn an_end_rule_naming_a_region_the_machine_lacks_is_refused() {
    let e = refused_before_the_run(
        "end_region",
        &["end=Some((chamber: [\"drum\", \"attic\"]))"],
    );
    assert!(e.to_string().contains("no region 'attic'"), "{e}");
    assert!(e.to_string().contains("end.chamber"), "{e}");
}
