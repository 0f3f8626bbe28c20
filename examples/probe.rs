//! Smoke check of the GPU path: `cargo run --release --example probe [SCENE] [STEPS]`.
fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let scene = args
        .get(1)
        .cloned()
        .unwrap_or("scenes/verify/hertz-impact.toml".into());
    let steps: u64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(1000);
    let (_, p) = repose::scene::load(std::path::Path::new(&scene), &[])?;
    let ctx = repose::gpu::GpuContext::new()?;
    println!("{}", ctx.describe());
    let mut cpu = repose::physics::Solver::new(p.clone()).map_err(anyhow::Error::msg)?;
    let mut g = repose::gpu::GpuSolver::new(ctx, p)?;
    let t = std::time::Instant::now();
    g.advance(steps)?;
    let gt = t.elapsed().as_secs_f64();
    let t = std::time::Instant::now();
    for _ in 0..steps {
        cpu.step()?;
    }
    let ct = t.elapsed().as_secs_f64();
    let c = g.checkpoint(0, "x")?;
    println!(
        "gpu {:.3}s cpu {:.3}s; n {} active {}",
        gt,
        ct,
        cpu.particles.len(),
        g.active_count(0)
    );
    for (a, b) in c.particles.iter().zip(&cpu.particles).take(3) {
        println!(
            "gpu pos {:?} vel {:?}\ncpu pos {:?} vel {:?}",
            a.pos, a.vel, b.pos, b.vel
        );
    }
    println!(
        "ke gpu {:e} cpu {:e}",
        g.kinetic_energy(0),
        cpu.kinetic_energy()
    );
    Ok(())
}
