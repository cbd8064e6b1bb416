//! Checkpoints: a run resumed from a checkpoint ends bit-identical to an uninterrupted one,
//! and damaged or foreign files are refused with a clear error.

use ldgba_core::learn::{CheckpointError, TrainConfig, Trainer, CHECKPOINT_VERSION};
use ldgba_core::mdp::{paper_case1, PAPER_CASE1_TASK};
use ldgba_core::product::{Product, ProductMode, RewardConfig, DEFAULT_MAX_PAIRS};
use ldgba_core::{translate, TranslateOptions};
use std::sync::Arc;

fn trainer(seed: u64) -> Trainer {
    let mdp = paper_case1().unwrap();
    let aut = translate(PAPER_CASE1_TASK, &TranslateOptions::default()).unwrap();
    let p = Product::new(
        &mdp,
        &aut,
        ProductMode::Relaxed,
        RewardConfig::default(),
        DEFAULT_MAX_PAIRS,
    )
    .unwrap();
    let cfg = TrainConfig {
        episodes: 900,
        horizon: 100,
        seed,
        ..TrainConfig::default()
    };
    Trainer::new(Arc::new(p), cfg).unwrap()
}

#[test]
fn resumed_run_is_bit_identical() {
    for (seed, cut) in [(0u64, 1u64), (3, 450), (7, 899)] {
        let mut whole = trainer(seed);
        whole.run(u64::MAX);
        let mut first = trainer(seed);
        first.run(cut);
        let bytes = first.to_checkpoint();
        drop(first);
        let mut resumed = Trainer::from_checkpoint(&bytes, "<memory>").unwrap();
        assert_eq!(resumed.episodes_done(), cut);
        resumed.run(u64::MAX);
        let bits = |t: &Trainer| t.q().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&resumed), bits(&whole), "seed {seed}, cut {cut}");
        assert_eq!(resumed.visits(), whole.visits());
        assert_eq!(resumed.stats(), whole.stats());
        assert_eq!(resumed.steps_done(), whole.steps_done());
    }
}

#[test]
fn damaged_and_foreign_files_are_refused() {
    let mut t = trainer(1);
    t.run(10);
    let good = t.to_checkpoint();
    let message = |bytes: &[u8]| match Trainer::from_checkpoint(bytes, "ck") {
        Err(CheckpointError::Format { message, .. }) => message,
        Err(e) => panic!("unexpected error {e}"),
        Ok(_) => panic!("accepted a bad checkpoint"),
    };
    let mut flipped = good.clone();
    let last = flipped.len() - 20;
    flipped[last] ^= 1;
    assert!(message(&flipped).contains("checksum"));
    assert!(
        message(&good[..good.len() / 2]).contains("checksum")
            || message(&good[..good.len() / 2]).contains("truncated")
    );
    let current = format!("\"version\":{CHECKPOINT_VERSION}");
    let text = String::from_utf8_lossy(&good).replacen(&current, "\"version\":99", 1);
    assert!(message(text.as_bytes()).contains("version 99"));
    assert!(message(b"{}").contains("header") || message(b"{}").contains("no header"));
    let policy = br#"{"format":"ldgba-rl-policy","version":1}
"#;
    assert!(message(policy).contains("expected format"));
}

#[test]
fn checkpoint_files_are_written_atomically() {
    let dir = std::env::temp_dir().join(format!("ldgba-ckpt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.ckpt");
    let mut t = trainer(2);
    t.run(5);
    t.save_checkpoint(&path).unwrap();
    let back = Trainer::load_checkpoint(&path).unwrap();
    assert_eq!(back.q(), t.q());
    // No temporary file is left beside it.
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
    match Trainer::load_checkpoint(&dir.join("missing.ckpt")) {
        Err(CheckpointError::Io { path, .. }) => assert!(path.ends_with("missing.ckpt")),
        other => panic!("{other:?}"),
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
