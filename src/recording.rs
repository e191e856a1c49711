//! The data model every reader produces and every analysis consumes.
//!
//! A [`Recording`] is a set of equally long [`Channel`]s sampled at one rate. Readers
//! (`io`) and the synthesizers (`model::synth`) both produce it, so every analysis runs the same
//! way on measured and on synthesized data.

use std::path::PathBuf;

use thiserror::Error;

/// Errors about a recording's structure or about choosing its channels.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum RecordingError {
    /// The selector names no channel; the message lists the ones there are.
    #[error("unknown channel '{selector}'; the channels are: {available}")]
    UnknownChannel {
        #[doc = "The selector as given."]
        selector: String,
        #[doc = "The channels there are, comma-separated."]
        available: String,
    },
    /// A channel number outside 1..=count.
    #[error("channel number {number} is out of range; there are {count} channels: {available}")]
    ChannelOutOfRange {
        /// The 1-based channel number given.
        number: usize,
        /// Channels in the recording.
        count: usize,
        /// The channels there are, comma-separated.
        available: String,
    },
    /// The selector names several channels (equal names); the message lists them.
    #[error("channel '{selector}' is ambiguous: it matches {matches}")]
    AmbiguousChannel {
        #[doc = "The selector as given."]
        selector: String,
        #[doc = "The channels it matches."]
        matches: String,
    },
    /// An empty selector or list.
    #[error("empty channel selection")]
    EmptySelection,
    /// Channels of different lengths cannot form one recording.
    #[error("channel '{name}' has {len} samples but the first channel has {expected}")]
    LengthMismatch {
        /// The channel whose length differs.
        name: String,
        /// Its length, samples.
        len: usize,
        /// The first channel's length, samples.
        expected: usize,
    },
    /// The sample rate must be a positive finite number.
    #[error("sample rate must be a positive finite number of Hz, got {0}")]
    BadSampleRate(f64),
}

/// Where a recording came from: a file (with its format) or a synthesizer.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Source {
    /// The file path, when read from a file.
    pub path: Option<PathBuf>,
    /// `csv`, `wav`, `synth`, ...
    pub format: String,
    /// Free-form description (e.g. "PCM 24-bit, 3 channels" or the synthesis recipe).
    pub description: String,
}

/// One channel: a name, a unit (empty when not stated) and its samples.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// Channel name, unique within a recording.
    pub name: String,
    /// Engineering unit such as `N`, `g` or `m/s^2`; empty when the file does not say.
    pub unit: String,
    /// The samples, in `unit`.
    pub samples: Vec<f64>,
}

impl Channel {
    /// A channel with a name, unit and samples.
    ///
    /// ```
    /// let ch = modalkit::Channel::new("force", "N", vec![0.0, 1.0]);
    /// assert_eq!(ch.label(), "force [N]");
    /// ```
    pub fn new(name: impl Into<String>, unit: impl Into<String>, samples: Vec<f64>) -> Self {
        Channel {
            name: name.into(),
            unit: unit.into(),
            samples,
        }
    }

    /// `name [unit]`, or just `name` when the unit is unknown.
    pub fn label(&self) -> String {
        if self.unit.is_empty() {
            self.name.clone()
        } else {
            format!("{} [{}]", self.name, self.unit)
        }
    }
}

/// A multi-channel recording at one sample rate.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// Sample rate fs, Hz (S/s).
    pub sample_rate_hz: f64,
    /// The channels, all of the same length.
    pub channels: Vec<Channel>,
    /// Where the recording came from.
    pub source: Source,
    /// `key: value` metadata from the file (CSV `# key: value` comments, synthesis parameters).
    pub metadata: Vec<(String, String)>,
}

impl Recording {
    /// Builds a recording, checking the sample rate and that all channels are equally long.
    ///
    /// ```
    /// use modalkit::{Channel, Recording, Source};
    /// let rec = Recording::new(
    ///     100.0,
    ///     vec![Channel::new("a", "g", vec![0.0; 10]), Channel::new("b", "g", vec![1.0; 10])],
    ///     Source::default(),
    /// )
    /// .unwrap();
    /// assert_eq!(rec.len(), 10);
    /// assert!((rec.duration_s() - 0.1).abs() < 1e-12);
    /// ```
    pub fn new(
        sample_rate_hz: f64,
        channels: Vec<Channel>,
        source: Source,
    ) -> Result<Self, RecordingError> {
        if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
            return Err(RecordingError::BadSampleRate(sample_rate_hz));
        }
        if let Some(first) = channels.first() {
            let expected = first.samples.len();
            for ch in &channels {
                if ch.samples.len() != expected {
                    return Err(RecordingError::LengthMismatch {
                        name: ch.name.clone(),
                        len: ch.samples.len(),
                        expected,
                    });
                }
            }
        }
        Ok(Recording {
            sample_rate_hz,
            channels,
            source,
            metadata: Vec::new(),
        })
    }

    /// Number of samples (frames) per channel.
    pub fn len(&self) -> usize {
        self.channels.first().map_or(0, |c| c.samples.len())
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Record length in seconds: samples / sample rate.
    pub fn duration_s(&self) -> f64 {
        self.len() as f64 / self.sample_rate_hz
    }

    /// Index of the channel a selector names; see [`find_channel`].
    pub fn channel_index(&self, selector: &str) -> Result<usize, RecordingError> {
        find_channel_with_units(
            self.channels
                .iter()
                .map(|c| (c.name.as_str(), c.unit.as_str())),
            selector,
        )
    }

    /// The channel a selector names: a name (case-insensitive, unit suffix ignored) or a
    /// 1-based number.
    ///
    /// ```
    /// use modalkit::{Channel, Recording, Source};
    /// let rec = Recording::new(
    ///     10.0,
    ///     vec![Channel::new("Force", "N", vec![0.0]), Channel::new("acc1", "g", vec![0.0])],
    ///     Source::default(),
    /// )
    /// .unwrap();
    /// assert_eq!(rec.channel("force").unwrap().name, "Force");
    /// assert_eq!(rec.channel("ACC1 [g]").unwrap().name, "acc1");
    /// assert_eq!(rec.channel("2").unwrap().name, "acc1");
    /// assert!(rec.channel("acc9").unwrap_err().to_string().contains("Force, acc1"));
    /// ```
    pub fn channel(&self, selector: &str) -> Result<&Channel, RecordingError> {
        Ok(&self.channels[self.channel_index(selector)?])
    }

    /// Indices of a comma-separated list of selectors, or of every channel for `all`.
    pub fn select(&self, list: &str) -> Result<Vec<usize>, RecordingError> {
        select_channels_with_units(
            self.channels
                .iter()
                .map(|c| (c.name.as_str(), c.unit.as_str())),
            list,
        )
    }
}

/// Splits a header cell such as `acc1[g]`, `acc1 [g]` or `acc1 (g)` into name and unit.
///
/// ```
/// use modalkit::recording::split_name_unit;
/// assert_eq!(split_name_unit("acc1 [m/s^2]"), ("acc1".to_string(), Some("m/s^2".to_string())));
/// assert_eq!(split_name_unit("force (N)"), ("force".to_string(), Some("N".to_string())));
/// assert_eq!(split_name_unit(" time "), ("time".to_string(), None));
/// ```
pub fn split_name_unit(cell: &str) -> (String, Option<String>) {
    let cell = cell.trim();
    for (open, close) in [('[', ']'), ('(', ')')] {
        if let (true, Some(pos)) = (cell.ends_with(close), cell.rfind(open)) {
            let name = cell[..pos].trim();
            let unit = cell[pos + 1..cell.len() - 1].trim();
            if !name.is_empty() {
                return (name.to_string(), Some(unit.to_string()));
            }
        }
    }
    (cell.to_string(), None)
}

/// Finds one channel among `names` by a selector: a name (case-insensitive, with any unit
/// suffix on either side ignored) or a 1-based channel number. A name that several channels
/// carry is an error that lists them ([`RecordingError::AmbiguousChannel`]).
pub fn find_channel<'a>(
    names: impl Iterator<Item = &'a str> + Clone,
    selector: &str,
) -> Result<usize, RecordingError> {
    find_channel_with_units(names.map(|n| (n, "")), selector)
}

/// [`find_channel`] among `(name, unit)` pairs: where several channels carry the name, a unit
/// in the selector (`acc [m/s^2]`) chooses among them; if it still names more than one (or
/// none is given), the selector is ambiguous and the error lists the candidates.
///
/// ```
/// use modalkit::recording::find_channel_with_units;
/// let chans = [("time", "s"), ("acc", "g"), ("acc", "m/s^2"), ("acc", "g")];
/// assert_eq!(find_channel_with_units(chans.iter().copied(), "acc[m/s^2]").unwrap(), 2);
/// let err = find_channel_with_units(chans.iter().copied(), "acc [g]").unwrap_err();
/// assert!(err.to_string().contains("channel 2 (acc [g]), channel 4 (acc [g])"), "{err}");
/// assert_eq!(find_channel_with_units(chans.iter().copied(), "3").unwrap(), 2);
/// ```
pub fn find_channel_with_units<'a>(
    channels: impl Iterator<Item = (&'a str, &'a str)> + Clone,
    selector: &str,
) -> Result<usize, RecordingError> {
    let sel = selector.trim();
    if sel.is_empty() {
        return Err(RecordingError::EmptySelection);
    }
    let names = channels.clone().map(|(n, _)| n);
    let available = || names.clone().collect::<Vec<_>>().join(", ");
    let count = names.clone().count();
    if let Ok(number) = sel.parse::<usize>() {
        // A channel literally named "2" wins over channel number 2 only if it exists.
        let literal: Vec<usize> = names
            .clone()
            .enumerate()
            .filter(|(_, n)| *n == sel)
            .map(|(i, _)| i)
            .collect();
        if literal.len() == 1 {
            return Ok(literal[0]);
        }
        if number >= 1 && number <= count {
            return Ok(number - 1);
        }
        return Err(RecordingError::ChannelOutOfRange {
            number,
            count,
            available: available(),
        });
    }
    let (wanted, wanted_unit) = split_name_unit(sel);
    let mut matches: Vec<(usize, &str, &str)> = channels
        .clone()
        .enumerate()
        .filter(|(_, (n, _))| split_name_unit(n).0.eq_ignore_ascii_case(&wanted))
        .map(|(i, (n, u))| (i, n, u))
        .collect();
    if matches.len() > 1
        && let Some(unit) = &wanted_unit
    {
        let unit_of = |n: &str, u: &str| {
            if u.is_empty() {
                split_name_unit(n).1.unwrap_or_default()
            } else {
                u.to_string()
            }
        };
        let same: Vec<_> = matches
            .iter()
            .copied()
            .filter(|(_, n, u)| unit_of(n, u) == *unit)
            .collect();
        if !same.is_empty() {
            matches = same;
        }
    }
    match matches.as_slice() {
        [] => Err(RecordingError::UnknownChannel {
            selector: sel.to_string(),
            available: available(),
        }),
        [(i, _, _)] => Ok(*i),
        many => Err(RecordingError::AmbiguousChannel {
            selector: sel.to_string(),
            matches: many
                .iter()
                .map(|(i, n, u)| {
                    if u.is_empty() {
                        format!("channel {} ({n})", i + 1)
                    } else {
                        format!("channel {} ({n} [{u}])", i + 1)
                    }
                })
                .collect::<Vec<_>>()
                .join(", "),
        }),
    }
}

/// Resolves a comma-separated selector list (or `all`) to channel indices, in the order given.
pub fn select_channels<'a>(
    names: impl Iterator<Item = &'a str> + Clone,
    list: &str,
) -> Result<Vec<usize>, RecordingError> {
    select_channels_with_units(names.map(|n| (n, "")), list)
}

/// [`select_channels`] among `(name, unit)` pairs (see [`find_channel_with_units`]).
pub fn select_channels_with_units<'a>(
    channels: impl Iterator<Item = (&'a str, &'a str)> + Clone,
    list: &str,
) -> Result<Vec<usize>, RecordingError> {
    if list.trim().eq_ignore_ascii_case("all") {
        return Ok((0..channels.count()).collect());
    }
    let out = list
        .split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|s| find_channel_with_units(channels.clone(), s))
        .collect::<Result<Vec<_>, _>>()?;
    if out.is_empty() {
        return Err(RecordingError::EmptySelection);
    }
    Ok(out)
}

/// Channel names that more than one channel carries (case-insensitive, unit suffix ignored),
/// each once, in order of first appearance: selecting them by name is ambiguous.
///
/// ```
/// use modalkit::recording::duplicate_names;
/// assert_eq!(duplicate_names(["acc", "force", "ACC [g]"].into_iter()), vec!["acc".to_string()]);
/// assert!(duplicate_names(["a", "b"].into_iter()).is_empty());
/// ```
pub fn duplicate_names<'a>(names: impl Iterator<Item = &'a str>) -> Vec<String> {
    let keys: Vec<(String, &str)> = names
        .map(|n| (split_name_unit(n).0.to_lowercase(), n))
        .collect();
    let mut out: Vec<String> = Vec::new();
    for (i, (k, n)) in keys.iter().enumerate() {
        let first = keys.iter().position(|(k2, _)| k2 == k) == Some(i);
        if first && keys.iter().filter(|(k2, _)| k2 == k).count() > 1 {
            out.push(split_name_unit(n).0);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn selects_lists_and_all() {
        let names = ["time_like", "a", "B"];
        assert_eq!(
            select_channels(names.iter().copied(), "b,1").unwrap(),
            vec![2, 0]
        );
        assert_eq!(
            select_channels(names.iter().copied(), "all").unwrap(),
            vec![0, 1, 2]
        );
        assert_eq!(
            select_channels(names.iter().copied(), " , ").unwrap_err(),
            RecordingError::EmptySelection
        );
        let err = find_channel(names.iter().copied(), "4").unwrap_err();
        assert!(err.to_string().contains("there are 3 channels"));
    }

    #[test]
    fn rejects_ragged_channels_and_bad_rate() {
        let chans = vec![
            Channel::new("a", "", vec![0.0; 3]),
            Channel::new("b", "", vec![0.0; 2]),
        ];
        assert!(matches!(
            Recording::new(10.0, chans, Source::default()),
            Err(RecordingError::LengthMismatch { .. })
        ));
        assert!(matches!(
            Recording::new(0.0, vec![], Source::default()),
            Err(RecordingError::BadSampleRate(_))
        ));
    }
}
