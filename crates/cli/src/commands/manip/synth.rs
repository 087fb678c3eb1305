//! `dexplan manip synth`: the robust controller of thesis section 8.4 on a weighting preset
//! (Table 8.1 or 8.2): H-inf synthesis on the uncertain model (8.15) with the weights of
//! Fig. 8.3, then the robust stability margin from a mu upper bound (thesis: 1.73 and 1.13).

use clap::{Args, ValueEnum};
use dexplan_manip::lti::RmcPreset;

/// Weighting-function presets.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub(crate) enum Preset {
    /// Table 8.1: planar two-finger hand, continuous design.
    #[value(name = "table-8.1")]
    Table81,
    /// Table 8.2: BarrettHand experiment, discretised at T_s = 0.033 s.
    #[value(name = "table-8.2")]
    Table82,
    /// This project's planar simulation design (weighted references, see `RmcPreset::planar`).
    #[value(name = "planar")]
    Planar,
}

/// Synthesise the robust controller on a thesis preset.
#[derive(Debug, Args)]
pub(crate) struct SynthArgs {
    /// Weighting-function preset.
    #[arg(long, value_enum)]
    preset: Preset,
    /// Print JSON (schema dexplan.manip-synth/1) instead of text.
    #[arg(long)]
    json: bool,
}

pub(crate) fn run(a: SynthArgs) -> anyhow::Result<()> {
    let preset = match a.preset {
        Preset::Table81 => RmcPreset::table_8_1(),
        Preset::Table82 => RmcPreset::table_8_2(),
        Preset::Planar => RmcPreset::planar(),
    };
    let started = std::time::Instant::now();
    let d = preset.design().map_err(|e| anyhow::anyhow!("{}: design failed: {e}", preset.name))?;
    let seconds = started.elapsed().as_secs_f64();
    let s = &d.synthesis;
    if a.json {
        let v = serde_json::json!({
            "schema": "dexplan.manip-synth/1",
            "preset": preset.name,
            "sample_time": preset.ts,
            "channels": preset.channels(),
            "plant_order": d.plant.order(),
            "controller_order": s.controller.order(),
            "gamma": s.gamma,
            "gamma_lower": s.gamma_lower,
            "closed_loop_hinf_norm": s.closed_loop_norm,
            "mu_peak": d.mu.mu,
            "mu_peak_frequency": d.mu.frequency,
            "robust_margin": d.robust_margin,
            "thesis_robust_margin": preset.thesis_margin,
            "method": "hinfsyn (first D-K step, D = I); margin = 1 / sup mu upper bound (Osborne D-scaling)",
            "seconds": seconds,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        let ts = preset.ts.map_or("continuous".to_string(), |t| format!("T_s = {t} s"));
        println!("preset {} ({ts}, {} channels)", preset.name, preset.channels());
        println!(
            "gamma            {:.6} (bracket [{:.6}, {:.6}], closed-loop norm {:.6})",
            s.gamma, s.gamma_lower, s.gamma, s.closed_loop_norm
        );
        println!("controller order {} (generalized plant order {})", s.controller.order(), d.plant.order());
        println!(
            "robust margin    {:.3} (1 / mu peak {:.4} at {:.3} rad/s; thesis {:.2})",
            d.robust_margin, d.mu.mu, d.mu.frequency, preset.thesis_margin
        );
        println!("time             {:.1} ms", seconds * 1e3);
    }
    Ok(())
}
