//! The lane kernel's spike bench (issue 17): render the built-in Cornell box with the
//! scalar or the experimental lane kernel and print the render's own samples/s (and the
//! lanes' occupancy = live lanes / (8 · packet steps)):
//! `cargo run --release -p montelux-bench --example lanes_spike -- [scalar|lanes] [spp]
//! [threads] [res] [max_depth] [repeats]`. Each repeat is one render in the same process
//! (the first warms caches and the thread pool); every render's rate is printed.
use montelux::render::lanes::{self, Kernel};
use montelux::render::{render, Method, RenderOptions, World};
use montelux::scene::Scene;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |i: usize, default: &str| args.get(i).cloned().unwrap_or_else(|| default.to_string());
    let kernel = match arg(1, "lanes").as_str() {
        "scalar" => Kernel::Scalar,
        "lanes" => Kernel::Lanes,
        k => panic!("kernel {k}: scalar or lanes"),
    };
    let spp: u32 = arg(2, "16").parse().expect("spp");
    let threads: usize = arg(3, "2").parse().expect("threads");
    let res = arg(4, "256");
    let max_depth = arg(5, "8");
    let repeats: usize = arg(6, "2").parse().expect("repeats");
    let scene = Scene::cornell_box_with(&[("res".into(), res.clone()), ("max_depth".into(), max_depth)]).expect("built-in scene");
    let world = World::new(&scene).expect("world");
    let mut options = RenderOptions::new(Method::from_scene(&scene.integrator).expect("method"), spp);
    options.threads = Some(threads);
    options.kernel = kernel;
    for r in 0..repeats {
        let before = lanes::occupancy();
        let out = render(&world, &options, &mut |_| true).expect("render");
        let after = lanes::occupancy();
        let occ = lanes::Occupancy { steps: after.steps - before.steps, lane_steps: after.lane_steps - before.lane_steps };
        println!(
            "{kernel:?} {res}² spp {spp} threads {threads} render {r}: {:.3} s, {:.3} Msamples/s{}",
            out.seconds,
            out.samples_per_second() / 1e6,
            if occ.steps > 0 { format!(", occupancy {:.3} ({} packet steps)", occ.fraction(), occ.steps) } else { String::new() }
        );
    }
}
