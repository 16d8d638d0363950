//! The sampling study shows what the report found, over several seeds: at 16 spp
//! stratified and Halton sampling reconstruct the reference better than random sampling,
//! and Halton converges faster (a steeper log-log slope). And `strahl study` writes all
//! of its results.

use crate::common;

use strahl::cpu::Traversal;
use strahl::film::{FilterKind, SamplerKind};
use strahl::render::Backend;
use strahl::study::{StudyOptions, default_scene, measure_all};

#[test]
fn stratified_and_halton_beat_random_and_halton_converges_faster() {
    let options = StudyOptions {
        reference_scale: 8,
        convergence_spp: vec![1, 4, 16, 64, 256],
        seeds: vec![11, 12, 13],
        ..Default::default()
    };
    let samplers = [
        SamplerKind::Random,
        SamplerKind::Stratified,
        SamplerKind::Halton,
    ];
    let (report, _, _) = measure_all(
        &default_scene(),
        Backend::Cpu(Traversal::Bvh),
        &options,
        &samplers,
        false,
    )
    .unwrap();
    let at16 = |s| report.find(s, FilterKind::Box, 0.5, 16).unwrap().rmse;
    let (random, stratified, halton) = (
        at16(SamplerKind::Random),
        at16(SamplerKind::Stratified),
        at16(SamplerKind::Halton),
    );
    eprintln!("16 spp RMSE: random {random:.4}, stratified {stratified:.4}, halton {halton:.4}");
    assert!(
        stratified < random * 0.9,
        "stratified {stratified} vs random {random}"
    );
    assert!(halton < random * 0.9, "halton {halton} vs random {random}");
    let (sr, sh) = (
        report.slope(SamplerKind::Random).unwrap(),
        report.slope(SamplerKind::Halton).unwrap(),
    );
    eprintln!("slopes: random {sr:.3}, halton {sh:.3}");
    assert!(
        (sr + 0.5).abs() < 0.1,
        "random sampling converges as spp^-1/2, got {sr}"
    );
    assert!(
        sh < sr - 0.15,
        "halton slope {sh} is not steeper than random's {sr}"
    );
}

#[test]
fn the_study_command_writes_everything() {
    let dir = common::output_dir().join("study");
    let _ = std::fs::remove_dir_all(&dir);
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_strahl"))
        .args(["study", "--backend", "cpu", "--seeds", "1", "-o"])
        .arg(&dir)
        .output()
        .unwrap();
    common::assert_success(&output);
    for file in [
        "reference.png",
        "sheet_samplers.png",
        "sheet_filters.png",
        "samples.png",
        "convergence.png",
    ] {
        let img = image::open(dir.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert!(img.width() > 60 && img.height() > 40, "{file}");
    }
    for spp in [1, 4] {
        for sampler in ["random", "stratified", "poisson", "halton", "sobol"] {
            for filter in ["box", "triangle", "gaussian", "mitchell", "lanczos"] {
                for radius in ["0.5", "1.5"] {
                    let name = format!("{spp}spp_{sampler}_{filter}_r{radius}.png");
                    let img =
                        image::open(dir.join(&name)).unwrap_or_else(|e| panic!("{name}: {e}"));
                    assert_eq!((img.width(), img.height()), (64, 48));
                }
            }
        }
    }
    let md = std::fs::read_to_string(dir.join("errors.md")).unwrap();
    assert!(md.contains("| halton |") && md.contains("slope"), "{md}");
    let json = std::fs::read_to_string(dir.join("errors.json")).unwrap();
    assert!(
        json.contains("\"comparisons\"")
            && json.contains("\"slopes\"")
            && json.contains("\"sobol\"")
    );
    assert_eq!(json.matches("\"rmse\"").count(), 2 * 5 * 5 * 2 + 5 * 9);
}
