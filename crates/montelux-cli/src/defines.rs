//! `-D NAME=VALUE`: scene parameters given on the command line, as Mitsuba's `-D spp=64`
//! (the scene refuses names it does not declare).

use anyhow::{bail, Context, Result};

pub fn parse_defines(defs: &[String]) -> Result<Vec<(String, String)>> {
    defs.iter()
        .map(|d| {
            let (k, v) = d.split_once('=').with_context(|| format!("-D {d}: expected NAME=VALUE"))?;
            if k.is_empty() {
                bail!("-D {d}: the parameter name is empty");
            }
            Ok((k.to_string(), v.to_string()))
        })
        .collect()
}
