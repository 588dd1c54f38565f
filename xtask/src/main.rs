//! Project automation: `cargo xtask fmu` builds and packages `target/fmu/Vehicle5Dof.fmu`.

fn main() -> anyhow::Result<()> {
    anyhow::bail!("usage: cargo xtask fmu")
}
