//! Times the ray-traced truth of one built-in scene at 160x90 with each BVH, interleaved:
//! 5 rounds, the order alternating, each timing the BVH build and the render together.
//!
//! `cargo run --release -p ssdo-scenes --example bvh_compare [SCENE]` (default: the default
//! scene). Prints each BVH's median, the ratio and how far the two truths differ.

use std::time::Instant;

use ssdo_scenes::bvh::BvhKind;
use ssdo_scenes::{GroundTruth, GroundTruthParams, Tracer, builtin};

const ROUNDS: usize = 5;
const KINDS: [(BvhKind, &str); 2] = [(BvhKind::Hand, "hand-written"), (BvhKind::Obvhs, "obvhs")];

fn median(xs: &[f64]) -> f64 {
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let name = std::env::args()
        .nth(1)
        .unwrap_or_else(|| ssdo_scenes::DEFAULT_SCENE.to_string());
    let scene = builtin(&name).unwrap_or_else(|e| panic!("{e}"));
    let params = GroundTruthParams {
        radius: scene.reach().0,
        ..Default::default()
    };
    let (w, h) = (160, 90);
    println!(
        "scene {name}: {} triangles, {w}x{h}, {} samples, {} threads",
        scene.triangle_count(),
        params.samples,
        rayon::current_num_threads()
    );
    let mut builds = [Vec::new(), Vec::new()];
    let mut totals = [Vec::new(), Vec::new()];
    let mut truths: [Option<GroundTruth>; 2] = [None, None];
    for round in 0..ROUNDS {
        for j in 0..KINDS.len() {
            let k = (round + j) % KINDS.len();
            let start = Instant::now();
            let tracer = Tracer::with_bvh(&scene, KINDS[k].0);
            builds[k].push(start.elapsed().as_secs_f64());
            let truth = tracer.render(&scene.camera, w, h, &params);
            totals[k].push(start.elapsed().as_secs_f64());
            truths[k] = Some(truth);
        }
    }
    for (k, (_, label)) in KINDS.iter().enumerate() {
        let ms: Vec<String> = totals[k]
            .iter()
            .map(|t| format!("{:.1}", t * 1e3))
            .collect();
        println!(
            "{label:>12}: median {:.1} ms (build {:.2} ms); rounds [{}] ms",
            median(&totals[k]) * 1e3,
            median(&builds[k]) * 1e3,
            ms.join(", ")
        );
    }
    let ratio = median(&totals[1]) / median(&totals[0]);
    println!("ratio obvhs / hand-written: {ratio:.3}");
    let [Some(a), Some(b)] = &truths else {
        unreachable!()
    };
    let visibility = a
        .visibility
        .iter()
        .zip(&b.visibility)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0f32, f32::max);
    let color = a
        .color
        .iter()
        .zip(&b.color)
        .map(|(x, y)| (*x - *y).abs().max_element())
        .fold(0.0f32, f32::max);
    let differing = a.color.iter().zip(&b.color).filter(|(x, y)| x != y).count();
    for (i, (x, y)) in a.color.iter().zip(&b.color).enumerate() {
        if x != y && std::env::var_os("BVH_COMPARE_VERBOSE").is_some() {
            println!(
                "  pixel {i}: depth {} / {}, normal {} / {}, visibility {} / {}",
                a.depth[i], b.depth[i], a.normal[i], b.normal[i], a.visibility[i], b.visibility[i]
            );
        }
    }
    println!(
        "truths: {differing} of {} pixels differ; max |visibility difference| {visibility:.2e}, max |colour difference| {color:.2e}",
        a.color.len()
    );
}
