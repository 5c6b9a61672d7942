//! Watching an episode: `uav-isac animate` writes one GIF frame per slot, the same bytes every
//! run, one panel per scheme; frames differ where the schemes' decisions do; bad input is one
//! error line and no file.

use std::path::{Path, PathBuf};
use std::process::Output;

use uav_isac::baselines::Policy;
use uav_isac::env::{Decision, IsacEnv};
use uav_isac::figures::frame::{FrameRenderer, FRAME_PX};
use uav_isac::schemes::Scheme;
use uav_isac::SystemParams;

use crate::common::{self, bin};

fn tmpdir(name: &str) -> PathBuf {
    common::tmpdir("animate", name)
}

fn animate(args: &[&str], out: &Path) -> Output {
    bin()
        .arg("animate")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

/// (width, height, frames) of a GIF file, read from its block structure.
fn gif_shape(bytes: &[u8]) -> (u16, u16, usize) {
    assert_eq!(&bytes[..6], b"GIF89a");
    let (w, h) = (
        u16::from_le_bytes([bytes[6], bytes[7]]),
        u16::from_le_bytes([bytes[8], bytes[9]]),
    );
    let table = |flags: u8| {
        if flags & 0x80 != 0 {
            3 << ((flags & 7) + 1)
        } else {
            0
        }
    };
    let mut i = 13 + table(bytes[10]);
    let skip_sub_blocks = |mut i: usize| {
        while bytes[i] != 0 {
            i += bytes[i] as usize + 1;
        }
        i + 1
    };
    let mut frames = 0;
    loop {
        match bytes[i] {
            0x21 => i = skip_sub_blocks(i + 2),
            0x2C => {
                frames += 1;
                i += 10 + table(bytes[i + 9]);
                i = skip_sub_blocks(i + 1);
            }
            0x3B => return (w, h, frames),
            b => panic!("unexpected GIF block {b:#x} at {i}"),
        }
    }
}

#[test]
fn an_episode_is_a_deterministic_gif_of_one_frame_per_slot() {
    let dir = tmpdir("gif");
    let (a, b) = (dir.join("a.gif"), dir.join("b.gif"));
    for out in [&a, &b] {
        let o = animate(&["--scheme", "kf-greedy", "--seed", "100"], out);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(String::from_utf8_lossy(&o.stdout).contains("wrote 60 frames"));
    }
    let bytes = std::fs::read(&a).unwrap();
    assert_eq!(
        bytes,
        std::fs::read(&b).unwrap(),
        "two runs wrote different GIFs"
    );
    assert_eq!(
        gif_shape(&bytes),
        (FRAME_PX.0 as u16, FRAME_PX.1 as u16, 60)
    );
    // Side by side: one panel per scheme, the same episode.
    let pair = dir.join("pair.gif");
    let o = animate(
        &[
            "--scheme",
            "kf-greedy",
            "--scheme",
            "kf-follow",
            "--seed",
            "100",
            "--set",
            "n_slots=8",
        ],
        &pair,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let shape = gif_shape(&std::fs::read(&pair).unwrap());
    assert_eq!(shape, (2 * FRAME_PX.0 as u16, FRAME_PX.1 as u16, 8));
}

/// Renders `scheme`'s episode `seed` slot by slot with one plain renderer (same label and
/// colour for every scheme), returning the UAV positions and frames.
fn frames(scheme: &str, seed: u64, slots: usize) -> Vec<(uav_isac::env::SlotInfo, Vec<u8>)> {
    let params = SystemParams::default();
    let mut env = IsacEnv::new(params.clone()).unwrap();
    env.reset_episode(seed);
    let mut policy: Box<dyn Policy> = scheme.parse::<Scheme>().unwrap().baseline().unwrap();
    policy.reset(seed);
    let mut r = FrameRenderer::plain("episode");
    r.restart(&env);
    let mut d = Decision::new(params.k_users);
    let mut out = Vec::new();
    let px = FRAME_PX.0 as usize * FRAME_PX.1 as usize * 3;
    for slot in 0..=slots {
        if slot > 0 {
            policy.decide(&env, &mut d);
            env.step_decision(&d).unwrap();
            r.restart(&env);
        }
        let mut rgb = vec![0u8; px];
        r.render_rgb(&env, &mut rgb).unwrap();
        out.push((env.info().clone(), rgb));
    }
    out
}

#[test]
fn frames_differ_where_the_decisions_do() {
    let (greedy, follow) = (frames("kf-greedy", 101, 3), frames("kf-follow", 101, 3));
    // Before any decision the two episodes are one state.
    assert_eq!(greedy[0].1, follow[0].1, "the start frames differ");
    for slot in 1..greedy.len() {
        let moved_apart = greedy[slot].0 != follow[slot].0;
        assert!(moved_apart, "the planners flew alike at slot {slot}");
        assert_ne!(
            greedy[slot].1, follow[slot].1,
            "slot {slot}: different states, same frame"
        );
    }
}

#[test]
fn bad_animate_input_is_one_error_and_no_file() {
    let dir = tmpdir("bad");
    let run = dir.join("run");
    let o = common::train_tiny_sac(&run, 1);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let run = run.to_str().unwrap();
    // A regular file where the output's directory should be: nothing can be written there.
    std::fs::write(dir.join("plain-file"), b"").unwrap();
    let unwritable = dir.join("plain-file/ep.gif");
    let cases: [(Vec<&str>, &Path, &str); 6] = [
        (
            vec!["--scheme", "ppo", "--seed", "1"],
            &dir.join("a.gif"),
            "ppo",
        ),
        (
            vec!["--scheme", "sac", "--seed", "1"],
            &dir.join("b.gif"),
            "--policy",
        ),
        (
            vec![
                "--scheme",
                "sac",
                "--policy",
                run,
                "--seed",
                "1",
                "--set",
                "k_users=9",
            ],
            &dir.join("c.gif"),
            "k_users",
        ),
        (
            vec!["--scheme", "kf-rand", "--seed", "1", "--set", "n_slots=5"],
            &unwritable,
            "plain-file",
        ),
        // A still frame is a PNG: a .gif name is refused up front, naming the extension.
        (
            vec!["--scheme", "kf-rand", "--seed", "1", "--still", "3"],
            &dir.join("still.gif"),
            "--still writes a .png file (got .gif)",
        ),
        (
            vec!["--scheme", "kf-rand", "--seed", "1"],
            &dir.join("anim.png"),
            "add --still SLOT",
        ),
    ];
    for (args, out, needle) in cases {
        let o = animate(&args, out);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(
            err.contains(needle) && !err.contains("panicked"),
            "{args:?}: {err}"
        );
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert_eq!(
        left.len(),
        2,
        "only the run directory and the plain file stay: {left:?}"
    );
}
