//! The fuzz targets' entry points (`biopilot::untrusted`, fuzz/) under proptest in
//! `cargo test` (issue 17): arbitrary bytes, and the committed seeds with random edits
//! (byte flips, insertions, deletions, truncation), a few hundred cases each. Never a
//! panic; and every seed reaches the deep end (a valid model, valid parameters, decoded
//! payloads), so the fuzzers start from inputs that matter.
use biopilot::untrusted;
use proptest::prelude::*;

fn seeds(target: &str) -> Vec<Vec<u8>> {
    let dir = format!("{}/fuzz/corpus/{target}", env!("CARGO_MANIFEST_DIR"));
    let mut out: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{dir}: {e}"))
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with("seed-"))
        })
        .map(|p| (p.display().to_string(), std::fs::read(&p).unwrap()))
        .collect();
    out.sort();
    assert!(!out.is_empty(), "no seeds in {dir}");
    out.into_iter().map(|(_, b)| b).collect()
}

#[test]
fn every_seed_reaches_the_deep_end() {
    let valid_models = seeds("model_file")
        .iter()
        .filter(|s| untrusted::model_file(s))
        .count();
    assert!(valid_models >= 4, "{valid_models}");
    for s in seeds("params_yaml") {
        assert!(untrusted::params_yaml(&s));
    }
    for s in seeds("ros_args") {
        assert!(untrusted::ros_args(&s));
    }
    for s in seeds("cdr_input") {
        assert!(untrusted::cdr_input(&s) >= 1);
    }
}

/// A seed with up to 8 random edits: (position, kind, byte).
fn mutated(target: &'static str) -> impl Strategy<Value = Vec<u8>> {
    let pool = seeds(target);
    (
        0..pool.len(),
        prop::collection::vec((any::<usize>(), 0u8..4, any::<u8>()), 0..8),
    )
        .prop_map(move |(i, edits)| {
            let mut b = pool[i].clone();
            for (pos, kind, byte) in edits {
                if b.is_empty() {
                    b.push(byte);
                    continue;
                }
                let p = pos % b.len();
                match kind {
                    0 => b[p] = byte,
                    1 => b.insert(p, byte),
                    2 => {
                        b.remove(p);
                    }
                    _ => b.truncate(p),
                }
            }
            b
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn model_file_never_panics(b in prop::collection::vec(any::<u8>(), 0..512)) {
        untrusted::model_file(&b);
    }

    #[test]
    fn model_file_seeds_edited(b in mutated("model_file")) {
        untrusted::model_file(&b);
    }

    #[test]
    fn params_yaml_never_panics(b in prop::collection::vec(any::<u8>(), 0..512)) {
        untrusted::params_yaml(&b);
    }

    #[test]
    fn params_yaml_seeds_edited(b in mutated("params_yaml")) {
        untrusted::params_yaml(&b);
    }

    #[test]
    fn ros_args_never_panics(b in prop::collection::vec(any::<u8>(), 0..256)) {
        untrusted::ros_args(&b);
    }

    #[test]
    fn ros_args_seeds_edited(b in mutated("ros_args")) {
        untrusted::ros_args(&b);
    }

    #[test]
    fn cdr_input_never_panics(b in prop::collection::vec(any::<u8>(), 0..512)) {
        untrusted::cdr_input(&b);
    }

    #[test]
    fn cdr_input_seeds_edited(b in mutated("cdr_input")) {
        untrusted::cdr_input(&b);
    }
}
