//! Command-line ergonomics: `--set` overrides validated like the file, and
//! `deposit scenes` listing every scene.

use std::process::Command;

use deposit::scene::{apply_overrides, load_scene};

fn deposit(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_deposit"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

#[test]
fn set_overrides_fields_and_is_validated_like_the_file() {
    let mut loaded = load_scene(None).unwrap();
    apply_overrides(
        &mut loaded,
        &[
            "droplet.drying_time_s=2.5".into(),
            "diffusion.step=Planar".into(),
            "outputs.profile_bins=7".into(),
        ],
    )
    .unwrap();
    assert_eq!(loaded.scene.droplet.drying_time_s, 2.5);
    assert_eq!(
        loaded.scene.diffusion.unwrap().step,
        deposit::scene::StepConvention::Planar
    );
    assert_eq!(loaded.scene.outputs.profile_bins, 7);
    for (bad, expect) in [
        ("droplet.contact_angle_deg=95", "between 0 and 90"),
        ("droplet.colour=1", "unknown field `colour`"),
        ("droplet.drying_time_s=abc", "expected f64"),
        ("nosuch.field=1", "no section `nosuch`"),
        ("seed", "path.to.field=value"),
    ] {
        let mut loaded = load_scene(None).unwrap();
        let e = apply_overrides(&mut loaded, &[bad.to_string()])
            .unwrap_err()
            .to_string();
        assert!(e.contains(expect), "--set {bad}: {e}");
    }
}

#[test]
fn check_accepts_set_and_scenes_lists_the_paper_scenes() {
    let out = deposit(&[
        "check",
        "scenes/paper/adc-1s.ron",
        "--set",
        "droplet.drying_time_s=10.0",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("ticks                       100000"));
    let out = deposit(&["scenes"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("built-in"));
    for name in [
        "a-1s", "dc-1s", "ac-1s", "ad-1s", "adc-1s", "a-10s", "dc-10s", "ac-10s", "ad-10s",
        "adc-10s",
    ] {
        assert!(
            text.contains(&format!("scenes/paper/{name}.ron")),
            "{name} missing from\n{text}"
        );
    }
}

#[test]
fn animate_writes_a_gif_with_the_requested_frames() {
    let out = std::env::temp_dir().join(format!("deposit-animate-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    deposit(&[
        "run",
        "--out",
        out.to_str().unwrap(),
        "--repeats",
        "1",
        "--set",
        "droplet.drying_time_s=0.05",
        "--animate",
        "5",
    ]);
    let gif = std::fs::read(out.join("animation.gif")).unwrap();
    assert_eq!(&gif[..6], b"GIF89a");
    // One graphic control extension per frame.
    let frames = gif.windows(3).filter(|w| *w == [0x21, 0xF9, 0x04]).count();
    assert_eq!(frames, 5);
    for picture in [
        "final.png",
        "final.svg",
        "profile.png",
        "evolution.png",
        "front.png",
    ] {
        assert!(out.join(picture).exists(), "{picture} missing");
    }
    std::fs::remove_dir_all(&out).unwrap();
}
