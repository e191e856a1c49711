//! The value parsers of the command-line flags the settings declare (feature `cli`): the
//! settings' `#[arg]` attributes name them, so a flag parses through the library's `FromStr`.

use std::fmt;

use clap::builder::{PossibleValuesParser, TypedValueParser};

/// A clap parser for an enum with `FromStr`, listing its values in `--help`.
pub fn one_of<T>(values: &'static [&'static str]) -> impl TypedValueParser<Value = T>
where
    T: std::str::FromStr + Clone + Send + Sync + 'static,
{
    PossibleValuesParser::new(values).map(|s| {
        s.parse::<T>()
            .unwrap_or_else(|_| unreachable!("{s} is one of the possible values"))
    })
}

/// A clap parser for an enum without `FromStr`: the flag's words and the values they stand
/// for, listed in `--help` (`choice(&[("auto", None), ("impact", Some(Excitation::Impact))])`).
pub fn choice<T>(pairs: &'static [(&'static str, T)]) -> impl TypedValueParser<Value = T>
where
    T: Clone + Send + Sync + 'static,
{
    PossibleValuesParser::new(pairs.iter().map(|(name, _)| *name)).map(move |s| {
        pairs
            .iter()
            .find(|(name, _)| *name == s)
            .map(|(_, v)| v.clone())
            .unwrap_or_else(|| unreachable!("{s} is one of the possible values"))
    })
}

/// A clap parser for a value with an open syntax (`tukey:0.5`): the library's `FromStr`, its
/// error as clap's message.
pub fn parsed<T>(s: &str) -> Result<T, String>
where
    T: std::str::FromStr,
    T::Err: fmt::Display,
{
    s.parse().map_err(|e: T::Err| e.to_string())
}

/// Parses `LO:HI` (two numbers with a colon: a band in Hz, a range of model orders), the one
/// parser of every such flag; whether the numbers make sense is the command's check.
///
/// ```
/// use modalkit::commands::flags::parse_range;
/// assert_eq!(parse_range::<f64>("10:30"), Ok((10.0, 30.0)));
/// assert!(parse_range::<usize>("10-30").is_err());
/// ```
pub fn parse_range<T: std::str::FromStr>(text: &str) -> Result<(T, T), String> {
    text.split_once(':')
        .and_then(|(a, b)| Some((a.trim().parse().ok()?, b.trim().parse().ok()?)))
        .ok_or_else(|| format!("'{text}' is not LO:HI (two numbers with a colon, e.g. 10:30)"))
}

/// `LO:HI` as an array (`--band 20:200` of synth).
pub fn parse_band(text: &str) -> Result<[f64; 2], String> {
    let (lo, hi) = parse_range(text)?;
    Ok([lo, hi])
}

/// A 1-based channel number (`--references 1,3` of oma) as the settings' 0-based index.
///
/// ```
/// use modalkit::commands::flags::one_based;
/// assert_eq!(one_based("3"), Ok(2));
/// assert!(one_based("0").is_err());
/// ```
pub fn one_based(text: &str) -> Result<usize, String> {
    text.trim()
        .parse::<usize>()
        .ok()
        .filter(|&n| n >= 1)
        .map(|n| n - 1)
        .ok_or_else(|| format!("'{text}' is not a 1-based channel number (e.g. 1,3)"))
}
