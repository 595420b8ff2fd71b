//! `swarmfield gen FAMILY [--seed N] [options] [-o/--output FILE [--force]]`: a random scenario of a
//! named family as TOML, validated before it is written.

use crate::cli::{GenArgs, GenOptionArgs};
use crate::exit::{self, Failure};
use anyhow::{Context, anyhow};
use swarmfield::Scenario;
use swarmfield::generate::{Family, GenOptions, generate};
use swarmfield::scenario::{Override, ScenarioFile};

/// Parses a family name.
pub fn parse_family(name: &str) -> Result<Family, Failure> {
    Family::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = Family::ALL.iter().map(|f| f.name()).collect();
        Failure::input(anyhow!("family {name:?}: must be one of {}", names.join(", ")))
    })
}

/// The library's options from the flags.
#[must_use]
pub fn options(args: &GenOptionArgs) -> GenOptions {
    GenOptions {
        drones: args.drones,
        obstacles: args.obstacles,
        size: args.size,
        radius_min: args.radius_min,
        radius_max: args.radius_max,
        paper_weight: args.paper_weight,
    }
}

/// The generator flags as given, for the file's header comment.
fn flags(o: &GenOptionArgs) -> String {
    let mut out = String::new();
    let mut add = |name: &str, v: Option<String>| {
        if let Some(v) = v {
            out.push_str(&format!(" --{name} {v}"));
        }
    };
    add("drones", o.drones.map(|v| v.to_string()));
    add("obstacles", o.obstacles.map(|v| v.to_string()));
    add("size", o.size.map(|v| v.to_string()));
    add("radius-min", o.radius_min.map(|v| v.to_string()));
    add("radius-max", o.radius_max.map(|v| v.to_string()));
    if o.paper_weight {
        out.push_str(" --paper-weight");
    }
    out
}

/// Generates one scene and validates it with the `overrides` (`sweep --set`) applied.
pub fn scene(
    family: Family,
    seed: u64,
    options: &GenOptions,
    overrides: &[Override],
) -> Result<(ScenarioFile, Scenario), Failure> {
    let file = generate(family, seed, options).map_err(Failure::input)?;
    let name = format!("{family}-{seed}");
    // A generator bug must never hand out an invalid scene.
    let scenario = Scenario::from_file_with(&file, &name, overrides).map_err(Failure::input)?;
    Ok((file, scenario))
}

/// Runs the command.
pub fn run(args: &GenArgs) -> Result<u8, Failure> {
    let family = parse_family(&args.family)?;
    if let Some(path) = &args.output
        && path.exists()
        && !args.force
    {
        return Err(Failure::output(anyhow!("{}: already exists; pass --force to replace it", path.display())));
    }
    let (file, _) = scene(family, args.seed, &options(&args.options), &[])?;
    let body = toml::to_string(&file).context("cannot serialise the scenario").map_err(Failure::output)?;
    let text = format!("# swarmfield gen {family} --seed {}{}\n{body}", args.seed, flags(&args.options));
    match &args.output {
        Some(path) => crate::output::write_file_atomic(path, args.force, |w| w.write_all(text.as_bytes()))
            .map_err(Failure::output)?,
        None => crate::output::print_stdout(&text)?,
    }
    Ok(exit::SUCCESS)
}
