//! Reading an observed walking pattern from CSV text.

use std::f64::consts::TAU;

use crate::{Error, Result};

/// One gait cycle of observed joint angles, read from CSV: samples at phases in [0, 2π).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct CycleSamples {
    /// Sample phases, rad, strictly increasing from 0.
    pub phases: Vec<f64>,
    /// Hip flexion, in the file's unit.
    pub hip: Vec<f64>,
    /// Knee flexion, in the file's unit.
    pub knee: Vec<f64>,
}

/// Parses CSV text holding one gait cycle.
///
/// Format: lines starting with `#` are comments (attribution, units); the first other line is a
/// header of comma-separated column names; every further non-empty line is a row of numbers.
/// The first column is the abscissa (phase in rad, percent of the cycle, or time in s: any
/// strictly increasing measure of progress through the cycle). The first and the last row are
/// the same gait event one cycle apart (heel strike to next heel strike), so the abscissa is
/// mapped linearly onto phase 0..2π and the last row, which repeats the first instant, is not
/// used as a sample. `hip_column` and `knee_column` name the angle columns.
pub(crate) fn parse_cycle(text: &str, hip_column: &str, knee_column: &str) -> Result<CycleSamples> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(number, line)| (number + 1, line.trim()))
        .filter(|(_, line)| !line.is_empty() && !line.starts_with('#'));
    let (_, header) = lines
        .next()
        .ok_or_else(|| Error::invalid("csv", "no header line", "a header of column names"))?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let column = |name: &str, argument: &str| {
        names.iter().position(|n| *n == name).ok_or_else(|| {
            Error::invalid(argument, name, &format!("one of the CSV columns {names:?}"))
        })
    };
    let hip_index = column(hip_column, "hip_column")?;
    let knee_index = column(knee_column, "knee_column")?;
    let mut abscissa = Vec::new();
    let mut hip = Vec::new();
    let mut knee = Vec::new();
    for (number, line) in lines {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != names.len() {
            return Err(Error::invalid(
                "csv",
                format!("line {number} with {} fields", fields.len()),
                &format!("{} fields as in the header", names.len()),
            ));
        }
        let number_at = |index: usize| -> Result<f64> {
            fields[index]
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    Error::invalid(
                        "csv",
                        format!("{:?} on line {number}", fields[index]),
                        "a finite number",
                    )
                })
        };
        abscissa.push(number_at(0)?);
        hip.push(number_at(hip_index)?);
        knee.push(number_at(knee_index)?);
    }
    if abscissa.len() < 3 {
        return Err(Error::invalid(
            "csv",
            format!("{} data rows", abscissa.len()),
            "at least 3 rows (one cycle, last row closing it)",
        ));
    }
    if let Some(pair) = abscissa.windows(2).find(|w| w[1] <= w[0]) {
        return Err(Error::invalid(
            "csv",
            format!("first column {} followed by {}", pair[0], pair[1]),
            "a strictly increasing first column",
        ));
    }
    let first = abscissa[0];
    let span = abscissa[abscissa.len() - 1] - first;
    abscissa.pop();
    hip.pop();
    knee.pop();
    Ok(CycleSamples {
        phases: abscissa.iter().map(|x| TAU * (x - first) / span).collect(),
        hip,
        knee,
    })
}
