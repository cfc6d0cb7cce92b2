//! One scene line, parsed in one streaming pass: the wanted fields (objects,
//! category, id) are found by their dotted paths, everything else is skipped
//! without being built, and each element of the objects array is a label, a
//! `{label, score}` object or a `vision_msgs/Detection2D` object.
//!
//! [`super::SceneReader`] documents the format; this module owns its parsing
//! and error texts, not the line handling around it.

use std::fmt;

use serde::de::{self, DeserializeSeed, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};

use super::{InputFormat, ReadOptions};

/// What a line gave: the objects (labels, their scores), the category, the id.
#[derive(Debug, Default)]
pub(super) struct Parsed {
    pub labels: Vec<String>,
    pub scores: Vec<Option<f64>>,
    pub below_min_score: usize,
    pub category: Option<String>,
    pub id: Option<serde_json::Value>,
}

/// Which wanted field a leaf of the path tree is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Slot {
    Objects,
    /// The top-level `detections` array read when `objects` is absent
    /// ([`InputFormat::Auto`] with the default objects field only).
    Detections,
    Category,
    Id,
}

/// The wanted fields of one object level: each key is a leaf or a deeper level.
#[derive(Debug, Clone, Default)]
struct Level {
    keys: Vec<(String, Node)>,
}

#[derive(Debug, Clone)]
enum Node {
    Leaf(Slot),
    Level(Level),
}

/// How every line of a reader is parsed: the path tree and the element rules.
#[derive(Debug, Clone)]
pub(super) struct Plan {
    root: Level,
    objects: String,
    format: InputFormat,
    min_score: Option<f64>,
}

impl Plan {
    /// The plan of `opts`, which have passed [`ReadOptions::check`].
    pub fn new(opts: &ReadOptions) -> Plan {
        let mut root = Level::default();
        root.insert(&opts.objects_field, Slot::Objects);
        if let Some(c) = &opts.category_field {
            root.insert(c, Slot::Category);
        }
        if let Some(i) = &opts.id_field {
            root.insert(i, Slot::Id);
        }
        let auto_detections = opts.format == InputFormat::Auto
            && opts.objects_field == super::DEFAULT_OBJECTS_FIELD
            && !root.keys.iter().any(|(k, _)| k == super::VISION_MSGS_FIELD);
        if auto_detections {
            root.keys.push((super::VISION_MSGS_FIELD.to_owned(), Node::Leaf(Slot::Detections)));
        }
        Plan {
            root,
            objects: opts.objects_field.clone(),
            format: opts.format,
            min_score: opts.min_score,
        }
    }

    /// Parses one line's text; the error is the problem, without position.
    pub fn parse(&self, text: &str) -> Result<Parsed, serde_json::Error> {
        let mut de = serde_json::Deserializer::from_str(text);
        let mut found = Found::default();
        RootSeed { plan: self, found: &mut found }.deserialize(&mut de)?;
        de.end()?;
        let objects = match (found.objects, found.detections) {
            (Some(o), _) | (None, Some(o)) => o,
            (None, None) => {
                return Err(de::Error::custom(format_args!("no field \"{}\"", self.objects)))
            }
        };
        Ok(Parsed {
            labels: objects.labels,
            scores: objects.scores,
            below_min_score: objects.below,
            category: found.category.flatten(),
            id: found.id,
        })
    }
}

impl Level {
    /// Adds the dotted `path` (checked: no empty segment, no prefix clash).
    fn insert(&mut self, path: &str, slot: Slot) {
        let (head, rest) = match path.split_once('.') {
            Some((h, r)) => (h, Some(r)),
            None => (path, None),
        };
        let pos = self.keys.iter().position(|(k, _)| k == head);
        match (rest, pos) {
            (None, _) => self.keys.push((head.to_owned(), Node::Leaf(slot))),
            (Some(r), Some(i)) => {
                if let Node::Level(l) = &mut self.keys[i].1 {
                    l.insert(r, slot);
                }
            }
            (Some(r), None) => {
                let mut l = Level::default();
                l.insert(r, slot);
                self.keys.push((head.to_owned(), Node::Level(l)));
            }
        }
    }
}

/// The objects array as read.
#[derive(Debug, Default)]
struct Objects {
    labels: Vec<String>,
    scores: Vec<Option<f64>>,
    below: usize,
}

/// What has been found so far on a line; a slot found twice is an error.
#[derive(Debug, Default)]
struct Found {
    objects: Option<Objects>,
    detections: Option<Objects>,
    category: Option<Option<String>>,
    id: Option<serde_json::Value>,
}

/// The line itself: a JSON object, the root level of the path tree.
struct RootSeed<'a> {
    plan: &'a Plan,
    found: &'a mut Found,
}

impl<'de> DeserializeSeed<'de> for RootSeed<'_> {
    type Value = ();

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        let RootSeed { plan, found } = self;
        d.deserialize_map(LevelSeed { plan, found, level: &plan.root, path: String::new() })
    }
}

/// One object level: its wanted keys are read, the others skipped.
struct LevelSeed<'a> {
    plan: &'a Plan,
    found: &'a mut Found,
    level: &'a Level,
    /// The dotted path of this level, empty at the root.
    path: String,
}

impl LevelSeed<'_> {
    fn child_path(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_owned()
        } else {
            format!("{}.{key}", self.path)
        }
    }
}

impl<'de> DeserializeSeed<'de> for LevelSeed<'_> {
    type Value = ();

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for LevelSeed<'_> {
    type Value = ();

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        if self.path.is_empty() {
            write!(f, "a JSON object with an array of objects under \"{}\"", self.plan.objects)
        } else {
            write!(f, "an object or null under \"{}\"", self.path)
        }
    }

    /// A `null` on the way down a path: the fields below it are absent.
    fn visit_unit<E: de::Error>(self) -> Result<(), E> {
        if self.path.is_empty() {
            return Err(E::invalid_type(de::Unexpected::Unit, &self));
        }
        Ok(())
    }

    fn visit_map<A: MapAccess<'de>>(mut self, mut map: A) -> Result<(), A::Error> {
        while let Some(key) = map.next_key_seed(KeySeed(self.level))? {
            let Some((key, node)) = key else {
                map.next_value::<IgnoredAny>()?;
                continue;
            };
            let path = self.child_path(key);
            match node {
                Node::Level(level) => map.next_value_seed(LevelSeed {
                    plan: self.plan,
                    found: &mut *self.found,
                    level,
                    path,
                })?,
                Node::Leaf(slot) => self.read_leaf(&mut map, *slot, &path)?,
            }
        }
        let f = &self.found;
        if self.path.is_empty() && f.objects.is_none() && f.detections.is_none() {
            return Err(de::Error::custom(format_args!("no field \"{}\"", self.plan.objects)));
        }
        Ok(())
    }
}

impl LevelSeed<'_> {
    fn read_leaf<'de, A: MapAccess<'de>>(
        &mut self,
        map: &mut A,
        slot: Slot,
        path: &str,
    ) -> Result<(), A::Error> {
        let twice = || de::Error::custom(format_args!("field \"{path}\" appears twice"));
        let plan = self.plan;
        let objects = |map: &mut A, format| {
            map.next_value_seed(ObjectsSeed { field: path, format, min_score: plan.min_score })
        };
        let f = &mut *self.found;
        match slot {
            Slot::Objects if f.objects.is_some() => return Err(twice()),
            Slot::Objects => f.objects = Some(objects(map, plan.format)?),
            Slot::Detections if f.detections.is_some() => return Err(twice()),
            Slot::Detections => f.detections = Some(objects(map, InputFormat::VisionMsgs)?),
            Slot::Category if f.category.is_some() => return Err(twice()),
            Slot::Category => f.category = Some(map.next_value_seed(CategorySeed(path))?),
            Slot::Id if f.id.is_some() => return Err(twice()),
            Slot::Id => f.id = Some(map.next_value()?),
        }
        Ok(())
    }
}

/// Compares a key with a level's wanted keys without allocating.
struct KeySeed<'a>(&'a Level);

impl<'de, 'a> DeserializeSeed<'de> for KeySeed<'a> {
    type Value = Option<(&'a str, &'a Node)>;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_str(self)
    }
}

impl<'a> Visitor<'_> for KeySeed<'a> {
    type Value = Option<(&'a str, &'a Node)>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a field name")
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
        Ok(self.0.keys.iter().find(|(k, _)| k == v).map(|(k, n)| (k.as_str(), n)))
    }
}

/// Reads the objects array.
struct ObjectsSeed<'a> {
    field: &'a str,
    format: InputFormat,
    min_score: Option<f64>,
}

impl<'de> DeserializeSeed<'de> for ObjectsSeed<'_> {
    type Value = Objects;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Objects, D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de> Visitor<'de> for ObjectsSeed<'_> {
    type Value = Objects;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "an array of {} under \"{}\"", self.format.elements(), self.field)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Objects, A::Error> {
        let mut out = Objects::default();
        let cap = seq.size_hint().unwrap_or(0).min(1024);
        out.labels.reserve(cap);
        out.scores.reserve(cap);
        let mut index = 0;
        while let Some((label, score)) =
            seq.next_element_seed(ElementSeed { field: self.field, index, format: self.format })?
        {
            index += 1;
            if let (Some(min), Some(s)) = (self.min_score, score) {
                if s < min {
                    out.below += 1;
                    continue;
                }
            }
            out.labels.push(label);
            out.scores.push(score);
        }
        Ok(out)
    }
}

/// Reads one element: its `expecting` names the element, so a bad one gives
/// "expected a label as element 3 (0-based) of \"objects\"".
struct ElementSeed<'a> {
    field: &'a str,
    index: usize,
    format: InputFormat,
}

impl<'de> DeserializeSeed<'de> for ElementSeed<'_> {
    type Value = (String, Option<f64>);

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for ElementSeed<'_> {
    type Value = (String, Option<f64>);

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        let what = self.format.element();
        write!(f, "{what} as element {} (0-based) of \"{}\"", self.index, self.field)
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
        self.visit_string(v.to_owned())
    }

    fn visit_string<E: de::Error>(self, v: String) -> Result<Self::Value, E> {
        if self.format == InputFormat::VisionMsgs {
            return Err(E::invalid_type(de::Unexpected::Str(&v), &self));
        }
        Ok((v, None))
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let mut d = Detection::default();
        while let Some(key) = map.next_key::<String>()? {
            match key.as_str() {
                "label" | "class_id" | "name" if self.format != InputFormat::VisionMsgs => {
                    d.set_label(map.next_value_seed(LabelValue)?, &key)?
                }
                "score" if self.format != InputFormat::VisionMsgs => {
                    d.set_score(map.next_value()?)?
                }
                "results" if self.format != InputFormat::Labels => {
                    if d.results.is_some() {
                        return Err(de::Error::custom("field \"results\" appears twice"));
                    }
                    d.results = Some(map.next_value_seed(ResultsSeed)?);
                }
                _ => {
                    map.next_value::<IgnoredAny>()?;
                }
            }
        }
        d.finish(&self)
    }
}

/// A `{label, score}` element or a Detection2D's fields, as read.
#[derive(Default)]
struct Detection {
    label: Option<String>,
    score: Option<Option<f64>>,
    /// The best hypothesis of `results`, `None` inside when it was empty.
    results: Option<Option<(String, Option<f64>)>>,
}

impl Detection {
    fn set_label<E: de::Error>(&mut self, label: String, key: &str) -> Result<(), E> {
        if self.label.is_some() {
            return Err(E::custom(format_args!("more than one label field (\"{key}\")")));
        }
        self.label = Some(label);
        Ok(())
    }

    fn set_score<E: de::Error>(&mut self, score: Option<f64>) -> Result<(), E> {
        if self.score.is_some() {
            return Err(E::custom("field \"score\" appears twice"));
        }
        self.score = Some(score);
        Ok(())
    }

    fn finish<E: de::Error>(self, at: &ElementSeed<'_>) -> Result<(String, Option<f64>), E> {
        let where_ = || format!("element {} (0-based) of \"{}\"", at.index, at.field);
        match (self.label, self.results) {
            (Some(_), Some(_)) => {
                Err(E::custom(format_args!("{} has both a label and \"results\"", where_())))
            }
            (Some(l), None) => Ok((l, self.score.flatten())),
            (None, Some(Some(best))) => Ok(best),
            (None, Some(None)) => {
                Err(E::custom(format_args!("{} has an empty \"results\": no class", where_())))
            }
            (None, None) => Err(E::custom(format_args!(
                "{} has no label (\"label\", \"class_id\" or \"results\")",
                where_()
            ))),
        }
    }
}

/// A label value: a string, or an integer class id written as its decimal.
struct LabelValue;

impl<'de> DeserializeSeed<'de> for LabelValue {
    type Value = String;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<String, D::Error> {
        d.deserialize_any(self)
    }
}

impl Visitor<'_> for LabelValue {
    type Value = String;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a string or an integer class id")
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<String, E> {
        Ok(v.to_owned())
    }

    fn visit_string<E: de::Error>(self, v: String) -> Result<String, E> {
        Ok(v)
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<String, E> {
        Ok(v.to_string())
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<String, E> {
        Ok(v.to_string())
    }
}

/// A Detection2D's `results`: the hypothesis of highest score (the first
/// one among equals; a hypothesis without a score ranks below any score).
struct ResultsSeed;

impl<'de> DeserializeSeed<'de> for ResultsSeed {
    type Value = Option<(String, Option<f64>)>;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de> Visitor<'de> for ResultsSeed {
    type Value = Option<(String, Option<f64>)>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("an array of hypotheses under \"results\"")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut best: Option<(String, Option<f64>)> = None;
        while let Some(h) = seq.next_element_seed(HypothesisSeed)? {
            let rank = |s: Option<f64>| s.unwrap_or(f64::NEG_INFINITY);
            if best.as_ref().is_none_or(|b| rank(h.1) > rank(b.1)) {
                best = Some(h);
            }
        }
        Ok(best)
    }
}

/// One hypothesis: `{hypothesis: {class_id, score}, pose}` (vision_msgs 4,
/// ROS 2 Humble on), or `{class_id | id, score}` (earlier releases).
#[derive(Clone, Copy)]
struct HypothesisSeed;

impl<'de> DeserializeSeed<'de> for HypothesisSeed {
    type Value = (String, Option<f64>);

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_map(self)
    }
}

impl<'de> Visitor<'de> for HypothesisSeed {
    type Value = (String, Option<f64>);

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a hypothesis object with \"class_id\" and \"score\"")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let mut d = Detection::default();
        let mut nested = None;
        while let Some(key) = map.next_key::<String>()? {
            match key.as_str() {
                "class_id" | "id" | "label" => {
                    d.set_label(map.next_value_seed(LabelValue)?, &key)?
                }
                "score" => d.set_score(map.next_value()?)?,
                "hypothesis" if nested.is_none() => nested = Some(map.next_value_seed(self)?),
                _ => {
                    map.next_value::<IgnoredAny>()?;
                }
            }
        }
        match (nested, d.label) {
            (Some(h), _) => Ok(h),
            (None, Some(l)) => Ok((l, d.score.flatten())),
            (None, None) => Err(de::Error::custom("a hypothesis without \"class_id\"")),
        }
    }
}

/// Reads the category field: a string, `""` or `null` (both `None`).
struct CategorySeed<'a>(&'a str);

impl<'de> DeserializeSeed<'de> for CategorySeed<'_> {
    type Value = Option<String>;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl Visitor<'_> for CategorySeed<'_> {
    type Value = Option<String>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "a string or null under \"{}\"", self.0)
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
        Ok((!v.is_empty()).then(|| v.to_owned()))
    }

    fn visit_unit<E: de::Error>(self) -> Result<Self::Value, E> {
        Ok(None)
    }

    fn visit_none<E: de::Error>(self) -> Result<Self::Value, E> {
        Ok(None)
    }
}
