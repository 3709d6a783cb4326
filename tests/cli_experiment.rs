//! `pile eval` and `pile train` end to end, run as a user runs them: real episodes and real
//! push sequences in the simulator, every output file read back.

use std::path::{Path, PathBuf};

use pile::experiment::Results;
use pile::perception::LikelihoodModel;

mod common;
use common::{ok, pile};

fn out_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pile-exp-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn png_size(path: &Path) -> (u32, u32) {
    let img = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    (img.width(), img.height())
}

#[test]
fn eval_runs_two_strategies_on_one_scene_and_agrees_with_pile_run() {
    let dir = out_dir("eval");
    let d = dir.to_str().unwrap();
    let stdout = ok(&pile(&[
        "eval",
        "--strategies",
        "strategies/grasp_only.pile",
        "strategies/adaptive.pile",
        "--scenes",
        "scenes/demo.toml",
        "--seeds",
        "1..1",
        "--downscale",
        "2",
        "--jobs",
        "2",
        "--out",
        d,
    ]));
    assert!(stdout.contains("Count accuracy"), "{stdout}");
    let results = Results::load(&dir.join("results.json")).unwrap();
    assert_eq!(results.episodes.len(), 2);
    assert_eq!(results.strategies(), ["grasp_only", "adaptive"]);
    for e in &results.episodes {
        assert_eq!((e.scene.as_str(), e.seed), ("demo", 1));
        assert_eq!(e.summary.items, 5);
        assert_eq!(e.grasps.len() as u32, e.summary.grasp_attempts);
        // The same episode through `pile run` gives the same summary.
        let run = ok(&pile(&[
            "run",
            &format!("strategies/{}.pile", e.strategy),
            "--scene",
            "scenes/demo.toml",
            "--seed",
            "1",
            "--downscale",
            "2",
            "--json",
        ]));
        let mut summary: serde_json::Value = serde_json::from_str(run.trim()).unwrap();
        // Wall-clock seconds per stage, apart from the deterministic keys, in both outputs.
        let timings = summary.as_object_mut().unwrap().remove("timings").unwrap();
        let recorded = serde_json::to_value(e.timings).unwrap();
        for stage in ["observe", "segment", "decide", "push", "grasp", "evaluate"] {
            assert!(
                timings[stage].as_f64().unwrap() >= 0.0,
                "{stage}: {timings}"
            );
            assert!(
                recorded[stage].as_f64().unwrap() >= 0.0,
                "{stage}: {recorded}"
            );
        }
        assert!(timings["observe"].as_f64().unwrap() > 0.0, "{timings}");
        assert!(
            e.timings.observe > 0.0 && e.timings.segment > 0.0,
            "{recorded}"
        );
        let ours = serde_json::to_value(&e.summary).unwrap();
        assert_eq!(summary, ours, "{}", e.strategy);
        let trace = dir
            .join("traces")
            .join(format!("{}-demo-1.jsonl", e.strategy));
        let last = std::fs::read_to_string(&trace).unwrap();
        assert!(last.lines().last().unwrap().contains("\"end\""), "{last}");
    }
    let table = std::fs::read_to_string(dir.join("table2.md")).unwrap();
    assert!(table.starts_with("# Table II"), "{table}");
    assert!(table.contains("|  |  | grasp_only<br>demo | grasp_only<br>total | adaptive<br>demo"));
    let csv = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3);
    for fig in ["singulation", "pushes_per_item"] {
        assert_eq!(png_size(&dir.join(format!("{fig}.png"))), (820, 460));
        let svg = std::fs::read_to_string(dir.join(format!("{fig}.svg"))).unwrap();
        assert!(svg.contains("<svg") && svg.contains("demo"), "{fig}.svg");
    }
    let (w, h) = png_size(&dir.join("fig8.png"));
    let (aw, ah) = png_size(&dir.join("arrangements/adaptive-demo-1.png"));
    assert!(
        w > aw && h > 2 * ah,
        "fig8 {w}x{h}, one arrangement {aw}x{ah}"
    );
}

#[test]
fn eval_rejects_bad_input_with_clear_messages() {
    let dir = out_dir("eval-bad");
    let d = dir.to_str().unwrap();
    let o = pile(&[
        "eval",
        "--strategies",
        "strategies/fixed.pile",
        "--scenes",
        "scenes/demo.toml",
        "--seeds",
        "5..1",
        "--out",
        d,
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--seeds"));
    let o = pile(&[
        "eval",
        "--strategies",
        "strategies/fixed.pile",
        "--scenes",
        "scenes/absent.toml",
        "--seeds",
        "1",
        "--out",
        d,
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("absent.toml"));
    let bad_model = dir.join("bad_model.toml");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(&bad_model, "edges = [0.0, 1.0]\n").unwrap();
    let model = bad_model.to_str().unwrap();
    let eval = [
        "eval",
        "--strategies",
        "strategies/fixed.pile",
        "--scenes",
        "scenes/demo.toml",
        "--out",
        d,
        "--model",
        model,
    ];
    let run = [
        "run",
        "strategies/fixed.pile",
        "--scene",
        "scenes/demo.toml",
        "--model",
        model,
    ];
    for args in [&eval[..], &run[..]] {
        let o = pile(args);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{}: {e}", args[0]);
        assert!(
            e.contains("bad_model.toml") && e.contains("missing field"),
            "{}: {e}",
            args[0]
        );
    }
}

#[test]
fn train_fits_a_model_that_records_how_it_was_made_and_draws_fig7() {
    let dir = out_dir("train");
    let model_path = dir.join("model.toml");
    let plots = dir.join("plots");
    let args = |out: &Path, jobs: &str| {
        vec![
            "train".to_string(),
            "--scenes".into(),
            "scenes/train_single_1.toml".into(),
            "scenes/train_multi_2.toml".into(),
            "--repeats".into(),
            "2".into(),
            "--heaps".into(),
            "scenes/train_heap_5.toml".into(),
            "--validation".into(),
            "scenes/val_heap_1.toml".into(),
            "--heap-repeats".into(),
            "1".into(),
            "--heap-pushes".into(),
            "8".into(),
            "--seed".into(),
            "7".into(),
            "--downscale".into(),
            "2".into(),
            "--min-per-label".into(),
            "2".into(),
            "--jobs".into(),
            jobs.into(),
            "--out".into(),
            out.display().to_string(),
        ]
    };
    let mut first = args(&model_path, "2");
    first.extend(["--plots".into(), plots.display().to_string()]);
    let first: Vec<&str> = first.iter().map(String::as_str).collect();
    let stdout = ok(&pile(&first));
    assert!(stdout.contains("AUC"), "{stdout}");
    let model = LikelihoodModel::load(&model_path).unwrap();
    let record = model.training.as_ref().expect("a training record");
    assert!(
        record.command.starts_with("pile train --scenes"),
        "{}",
        record.command
    );
    assert_eq!(record.seed, 7);
    assert_eq!(model.resolution, Some([320, 240]), "--downscale 2");
    // Two drops of each pile (one sequence each) and the heap's sequences.
    assert!(record.sequences > 4, "{record:?}");
    assert!(record.pushes > record.single_pushes && record.single_pushes > 0);
    assert_eq!(record.auc.len(), 5);
    assert_eq!(record.heaps, ["scenes/train_heap_5.toml"]);
    assert_eq!(record.validation, ["scenes/val_heap_1.toml"]);
    assert!(record.validation_sequences > 0 && record.validation_pushes > 0);
    assert_eq!(record.validation_auc.len(), 5);
    assert_eq!(record.floors, [0.2, 0.3, 0.5]);
    assert!(record.floors.contains(&model.ratio_min));
    assert!(stdout.contains("ROC on validation"), "{stdout}");
    let text = std::fs::read_to_string(&model_path).unwrap();
    assert!(text.starts_with("# Likelihood model"), "{text}");
    // Single items match their moved selves better than multi-item piles do.
    assert!(model.ratio_of(0.02, 0.99) > model.ratio_of(0.02, 0.55));
    assert_eq!(png_size(&plots.join("roc.png")), (640, 520));
    assert_eq!(png_size(&plots.join("roc_training.png")), (640, 520));
    assert_eq!(png_size(&plots.join("histograms.png")), (900, 420));
    let svg = std::fs::read_to_string(plots.join("roc.svg")).unwrap();
    assert!(svg.contains("AUC") && svg.contains("validation"));
    let sequences: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(plots.join("sequences.json")).unwrap())
            .unwrap();
    let count = |set: &str| sequences[set].as_array().unwrap().len();
    assert_eq!(count("training") as u32, record.sequences);
    assert_eq!(count("validation") as u32, record.validation_sequences);
    // One job or two: the same seed gives the same model, byte for byte.
    let again = dir.join("again.toml");
    let second = args(&again, "1");
    let second: Vec<&str> = second.iter().map(String::as_str).collect();
    ok(&pile(&second));
    let strip = |t: String| {
        t.lines()
            .filter(|l| !l.contains("pile train"))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(strip(text), strip(std::fs::read_to_string(&again).unwrap()));
}

#[test]
fn train_without_multi_item_piles_says_what_is_missing() {
    let dir = out_dir("train-bad");
    let o = pile(&[
        "train",
        "--scenes",
        "scenes/train_single_1.toml",
        "--no-heaps",
        "--validation",
        "scenes/val_heap_1.toml",
        "--heap-repeats",
        "1",
        "--heap-pushes",
        "2",
        "--repeats",
        "1",
        "--downscale",
        "4",
        "--out",
        dir.join("m.toml").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("single-item and multi-item"), "{e}");
    assert!(!dir.join("m.toml").exists());
}

#[test]
fn train_rejects_bin_edges_that_do_not_increase_from_0_to_1() {
    let dir = out_dir("train-edges");
    let model = dir.join("m.toml");
    for edges in [
        &["0", "0.5", "0.4", "1"][..],
        &["0.1", "1"],
        &["0", "0.9"],
        &["0", "0.5", "0.5", "1"],
        &["0", "NaN", "1"],
    ] {
        let mut args = vec!["train", "--edges"];
        args.extend_from_slice(edges);
        args.extend(["--out", model.to_str().unwrap()]);
        let o = pile(&args);
        assert_eq!(o.status.code(), Some(1), "{edges:?}");
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(
            e.contains("--edges must increase from 0 to 1"),
            "{edges:?}: {e}"
        );
        assert!(!model.exists(), "{edges:?}");
    }
}
