//! The typed values of flags and their clap parsers: a closed set of names
//! ([`one_of`]), a count with a least value ([`at_least`]), a shard
//! ([`Shard`]), and the refusal of `--model` where a network is meant
//! ([`NotHere`]). A bad value is a clap error: it names the flag and exits 2.

use std::ffi::OsStr;
use std::fmt;
use std::str::FromStr;

use cinet::dataset::Split;
use cinet::features::Design;
use cinet::reasoning::FoldInMethod;
use cinet_nn::CellKind;
use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};

/// A parser of one name out of a closed set, each name standing for a
/// value. Surrounding space and case are ignored; `--help` and the error
/// for a bad name list the names.
#[derive(Clone)]
pub struct OneOf<T> {
    names: Vec<(&'static str, T)>,
}

/// The parser of the names `names` stands for.
pub fn one_of<T>(names: impl IntoIterator<Item = (&'static str, T)>) -> OneOf<T> {
    OneOf { names: names.into_iter().collect() }
}

impl<T: Clone + Send + Sync + 'static> TypedValueParser for OneOf<T> {
    type Value = T;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &OsStr,
    ) -> Result<T, clap::Error> {
        let given = value.to_string_lossy();
        let found = self.names.iter().find(|(n, _)| n.eq_ignore_ascii_case(given.trim()));
        if let Some((_, v)) = found {
            return Ok(v.clone());
        }
        // Not a name: clap's own error, which names the flag and lists the names.
        let names = PossibleValuesParser::new(self.names.iter().map(|(n, _)| *n));
        match names.parse_ref(cmd, arg, value) {
            Err(e) => Err(e),
            Ok(_) => Err(clap::Error::new(clap::error::ErrorKind::InvalidValue).with_cmd(cmd)),
        }
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        Some(Box::new(self.names.iter().map(|(n, _)| PossibleValue::new(*n))))
    }
}

/// `--format`: `auto`, `labels` or `vision-msgs`.
pub fn input_format() -> OneOf<cinet_lda::scenes::InputFormat> {
    use cinet_lda::scenes::InputFormat;
    one_of([InputFormat::Auto, InputFormat::Labels, InputFormat::VisionMsgs].map(|f| (f.name(), f)))
}

/// `--cell`: `rnn`, `gru` or `lstm`.
pub fn cell() -> OneOf<CellKind> {
    one_of(CellKind::ALL.map(|c| (c.name(), c)))
}

/// `--input`: an input design, `pc`, `po`, `both`, `pc-masked` or `stats`.
pub fn design() -> OneOf<Design> {
    one_of(Design::ALL.map(|d| (d.name(), d)))
}

/// `--sampler`: `exact` or `interleaved`.
pub fn sampler() -> OneOf<cinet_lda::Sampler> {
    one_of(cinet_lda::Sampler::ALL.map(|s| (s.name(), s)))
}

/// `--fold-in`: `fixed-point` or `gibbs`.
pub fn fold_in() -> OneOf<FoldInMethod> {
    one_of([FoldInMethod::FixedPoint, FoldInMethod::Gibbs].map(|m| (m.name(), m)))
}

/// The names of the dataset splits.
const SPLITS: [(&str, Split); 3] =
    [("train", Split::Train), ("validation", Split::Validation), ("test", Split::Test)];

/// `--split`: `train`, `validation` or `test`.
pub fn split() -> OneOf<Split> {
    one_of(SPLITS)
}

/// The name `--split` gives `split`.
pub fn split_name(split: Split) -> &'static str {
    SPLITS.iter().find(|(_, s)| *s == split).map_or("?", |(n, _)| n)
}

/// The parser of a whole number that is at least `min`.
pub fn at_least(min: usize) -> impl TypedValueParser<Value = usize> {
    move |s: &str| -> Result<usize, BadValue> {
        let n: usize =
            s.trim().parse().map_err(|_| BadValue(format!("want a whole number >= {min}")))?;
        if n < min {
            return Err(BadValue(format!("must be at least {min}")));
        }
        Ok(n)
    }
}

/// The parser of a share: a number in [0, 1].
pub fn share(s: &str) -> Result<f64, BadValue> {
    match s.trim().parse::<f64>() {
        Ok(x) if (0.0..=1.0).contains(&x) => Ok(x),
        _ => Err(BadValue("want a number from 0 to 1".to_string())),
    }
}

/// `--shard I/N`: shard I of N, 0 <= I < N; the worlds w with w mod N = I.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// I.
    pub index: usize,
    /// N.
    pub count: usize,
}

impl Shard {
    /// The whole: shard 0 of 1.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };
}

impl FromStr for Shard {
    type Err = BadValue;

    fn from_str(s: &str) -> Result<Shard, BadValue> {
        let want = || BadValue("want I/N with 0 <= I < N, e.g. 0/4".to_string());
        let (i, n) = s.split_once('/').ok_or_else(want)?;
        let (index, count) = match (i.trim().parse(), n.trim().parse()) {
            (Ok(i), Ok(n)) if i < n => (i, n),
            _ => return Err(want()),
        };
        Ok(Shard { index, count })
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// The value of a flag that is refused whatever it is given: `--model` on
/// the commands that take a network. No value exists, so a parsed field of
/// this type is always `None`.
#[derive(Debug, Clone, Copy)]
pub enum NotHere {}

/// The parser of `--model` where a network is meant: always an error.
pub fn net_not_model(_: &str) -> Result<NotHere, BadValue> {
    Err(BadValue(
        "--model names a context or LDA model (`missing`, `outlier`); give a network file \
         with --net (and a context model to continue from with `run --resume`)"
            .into(),
    ))
}

/// Why a flag's value was refused: clap prints it after the flag's name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BadValue(pub String);

impl fmt::Display for BadValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadValue {}
