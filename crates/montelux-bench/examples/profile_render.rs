//! Render the built-in Cornell box for profiling: `cargo run --release -p montelux-bench --example
//! profile_render -- [spp] [threads] [direct]`.
use montelux::render::{render, Method, RenderOptions, Strategy, World};
use montelux::scene::Scene;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let spp: u32 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(16);
    let threads: Option<usize> = args.get(2).and_then(|s| s.parse().ok());
    let scene = Scene::cornell_box_with(&[]).expect("built-in scene");
    let world = World::new(&scene).expect("world");
    let method =
        if args.get(3).map(|s| s == "direct").unwrap_or(false) { Method::direct(Strategy::Mis) } else { Method::from_scene(&scene.integrator).unwrap() };
    let mut options = RenderOptions::new(method, spp);
    options.threads = threads;
    let out = render(&world, &options, &mut |_| true).expect("render");
    println!("{} spp in {:.3} s: {:.3} Msamples/s", spp, out.seconds, out.samples_per_second() / 1e6);
}
