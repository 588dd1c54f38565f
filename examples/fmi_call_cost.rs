//! Measures the per-call cost of `do_step` + `get_real` through mfde's safe FMI wrapper.
//!
//! `cargo run --release --example fmi_call_cost -- path/to/X.fmu [output_name] [steps]`
//! (defaults: target/fmu/Vehicle5Dof.fmu, the first output, 200000 steps of 1 ms,
//! restarting the instance every 5000 steps so the run stays in the model's horizon).

use mfde::fmi::Fmu;
use std::time::Instant;

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let path = args
        .next()
        .unwrap_or_else(|| "target/fmu/Vehicle5Dof.fmu".to_owned());
    let fmu = Fmu::open(path.as_ref())?;
    let model = fmu.model_description();
    let output = match args.next() {
        Some(name) => model.variable(&name)?.clone(),
        None => model
            .outputs()
            .next()
            .ok_or_else(|| anyhow::anyhow!("the FMU has no output"))?
            .clone(),
    };
    let steps: usize = args.next().map_or(Ok(200_000), |s| s.parse())?;
    let (h, per_run) = (1e-3, 5_000);
    let reference = [output.value_reference];
    let mut value = [0.0];
    let (mut stepping, mut reading, mut done) = (0.0, 0.0, 0);
    while done < steps {
        let mut instance = fmu.instantiate("cost")?;
        instance.setup_experiment(None, 0.0, None)?;
        instance.enter_initialization_mode()?;
        instance.exit_initialization_mode()?;
        let run = per_run.min(steps - done);
        for k in 0..run {
            let t = k as f64 * h;
            let started = Instant::now();
            instance.do_step(t, h, true)?;
            let stepped = Instant::now();
            instance.get_real(&reference, &mut value)?;
            reading += stepped.elapsed().as_secs_f64();
            stepping += (stepped - started).as_secs_f64();
        }
        done += run;
    }
    let ns = |total: f64| total / steps as f64 * 1e9;
    println!("{path}: {steps} steps, output {}", output.name);
    println!(
        "do_step:  {:8.1} ns per call (includes the model's own work)",
        ns(stepping)
    );
    println!("get_real: {:8.1} ns per call (one value)", ns(reading));
    println!(
        "together: {:8.1} ns per communication step",
        ns(stepping + reading)
    );
    Ok(())
}
